// Runs a curriculum experiment: every method × seed, `threads` runs side by side, then the
// forward-transfer pass against the single-task experts and the report table.
#include <atomic>
#include <chrono>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <thread>

#include "neuromod/core/config_io.h"
#include "neuromod/core/files.h"
#include "neuromod/core/progress.h"
#include "neuromod/lifelong/agent.h"
#include "neuromod/lifelong/curriculum.h"
#include "neuromod/lifelong/curriculum_run.h"
#include "neuromod/lifelong/forward_transfer.h"

namespace neuromod::lifelong {
namespace {
namespace fs = std::filesystem;

std::string ConfigRootOf(const Json& resolved) {
  return resolved.contains("_config_root") ? resolved["_config_root"].get<std::string>() : ".";
}

Json ResolveCurriculum(const Json& config) {
  Json tree = config;
  std::string root = ".";
  if (tree.is_object() && tree.contains("_config_root")) {
    root = tree["_config_root"].get<std::string>();
    tree.erase("_config_root");
  }
  const CurriculumOptions options = CurriculumSchema().Parse(tree);
  const auto tasks = ParseTasks(options.tasks, root, options.label_dim);
  Json resolved = CurriculumSchema().ToJson(options);
  Json task_list = Json::array();
  for (const auto& t : tasks) {
    task_list.push_back(
        {{"name", t.name}, {"env", t.env}, {"config", t.env_config}, {"label", t.label}});
  }
  resolved["tasks"] = task_list;  // env configs written out in full
  Json methods = Json::object();
  for (const auto& m : options.methods) methods[m] = MethodConfig(options, m);
  resolved["resolved_methods"] = methods;
  return resolved;
}

}  // namespace

int RunCurriculum(const Json& resolved_in, const RunRequest& request) {
  Json resolved = resolved_in;
  resolved.erase("resolved_methods");
  resolved.erase("_config_root");
  CurriculumOptions options = CurriculumSchema().Parse(resolved);
  if (!request.methods.empty()) options.methods = request.methods;
  for (const auto& m : options.methods) MethodRegistry::Global().Get(m, "method");
  const auto tasks = ParseTasks(options.tasks, ConfigRootOf(resolved_in), options.label_dim);

  PrepareRunDirectory(request.out_dir, request.existing);
  Json written = resolved_in;
  written["methods"] = options.methods;
  Json methods = Json::object();
  for (const auto& m : options.methods) methods[m] = MethodConfig(options, m);
  written["resolved_methods"] = methods;
  written.erase("_config_root");
  if (!request.eval_only) WriteFileAtomic(request.out_dir + "/experiment.yaml", ToYaml(written));

  struct Job {
    std::string method;
    uint64_t seed;
  };
  // Single-task experts first, so forward transfer can be computed as soon as others finish.
  std::vector<Job> jobs;
  for (const auto& m : options.methods) {
    if (IsSingleTaskExpert(m)) {
      for (auto s : request.seeds) jobs.push_back({m, s});
    }
  }
  for (const auto& m : options.methods) {
    if (!IsSingleTaskExpert(m)) {
      for (auto s : request.seeds) jobs.push_back({m, s});
    }
  }

  std::atomic<int64_t> steps_done{0};
  std::atomic<size_t> next{0};
  std::mutex mutex;
  std::vector<std::string> errors;
  const int64_t total_steps = static_cast<int64_t>(jobs.size()) * options.steps_per_task *
                              static_cast<int64_t>(tasks.size());
  auto worker = [&]() {
    for (size_t i = next++; i < jobs.size(); i = next++) {
      RunSpec spec;
      spec.options = &options;
      spec.tasks = &tasks;
      spec.method = jobs[i].method;
      spec.method_config = MethodConfig(options, jobs[i].method);
      spec.seed = jobs[i].seed;
      spec.dir = request.out_dir + "/" + jobs[i].method + "/seed" + std::to_string(jobs[i].seed);
      spec.resume = request.existing == ExistingDirectory::kResume;
      spec.eval_only = request.eval_only;
      spec.steps_done = &steps_done;
      std::string error;
      try {
        const RunOutcome outcome = ExecuteRun(spec);
        error = outcome.error;
      } catch (const std::exception& e) {
        error = e.what();
      }
      if (!error.empty()) {
        std::lock_guard<std::mutex> lock(mutex);
        errors.push_back(jobs[i].method + " seed " + std::to_string(jobs[i].seed) + ": " + error);
      }
    }
  };
  const int threads = std::max(1, std::min<int>(request.threads, static_cast<int>(jobs.size())));
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t) pool.emplace_back(worker);
  {
    Progress progress(options.experiment, total_steps, request.quiet || request.eval_only);
    while (true) {
      {
        std::lock_guard<std::mutex> lock(mutex);
        if (next.load() >= jobs.size() + static_cast<size_t>(threads)) break;
      }
      progress.Update(steps_done.load(), std::to_string(std::min(next.load(), jobs.size())) + "/" +
                                             std::to_string(jobs.size()) + " runs started");
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
    for (auto& t : pool) t.join();
    progress.Finish(std::to_string(jobs.size()) + " runs");
  }
  if (!request.eval_only) AttachForwardTransfer(request.out_dir, tasks.size());
  if (!errors.empty()) {
    for (const auto& e : errors) std::cerr << "run failed: " << e << "\n";
    return 1;
  }
  return 0;
}

NEUROMOD_REGISTER_EXPERIMENT_KIND((ExperimentKind{
    "curriculum", "lifelong curriculum of tasks learned in sequence (Chapter 5)", ResolveCurriculum,
    RunCurriculum}));

}  // namespace neuromod::lifelong
