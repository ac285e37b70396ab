// The "curriculum" experiment kind: resolves and validates a curriculum, runs every method × seed
// (`threads` runs side by side on the core thread pool), attaches forward transfer against the
// single-task experts, and reports through lifelong/curriculum_report.h.
#include <atomic>

#include "neuromod/env/registry.h"
#include "neuromod/experiment/experiment.h"
#include "neuromod/experiment/run_jobs.h"
#include "neuromod/lifelong/agent.h"
#include "neuromod/lifelong/curriculum.h"
#include "neuromod/lifelong/curriculum_report.h"
#include "neuromod/lifelong/curriculum_run.h"
#include "neuromod/lifelong/forward_transfer.h"

namespace neuromod::lifelong {
namespace {

// Every method's config must pass its own validation, and every task must be a whole number of
// that method's iterations (the forward-transfer windows and the plots assume equal windows).
void ValidateMethods(const CurriculumOptions& options) {
  for (const auto& m : options.methods) {
    const auto& type = MethodRegistry::Global().Get(m, "method");
    const Json config = MethodConfig(options, m);
    try {
      if (type.validate) type.validate(config, "agent.");
    } catch (const ConfigError& e) {
      throw ConfigError(std::string(e.what()) + " (method " + m +
                        "; its config is the method's defaults, then 'agent', then "
                        "'method_overrides." +
                        m + "')");
    }
    if (!type.rollout_length) continue;
    const int64_t per_iteration = type.rollout_length(config) * options.num_workers;
    if (options.steps_per_task % per_iteration != 0) {
      throw ConfigError(
          "config key 'steps_per_task': value " + std::to_string(options.steps_per_task) +
          " is not a multiple of " + std::to_string(per_iteration) +
          ", the environment steps of one " + m +
          " iteration (ppo.rollout_length × num_workers); tasks must be whole "
          "numbers of iterations, e.g. " +
          std::to_string(std::max<int64_t>(1, options.steps_per_task / per_iteration) *
                         per_iteration));
    }
  }
}

std::vector<std::string> CurriculumMethods(const Json& resolved) {
  return resolved.at("methods").get<std::vector<std::string>>();
}

experiment::ReportResult ReportCurriculum(const std::vector<std::string>& dirs,
                                          const experiment::ReportRequest& request) {
  CurriculumReportOptions options;
  options.against = request.against;
  options.plots = request.plots;
  if (request.options.contains("forward_transfer")) {
    options.forward_transfer = request.options["forward_transfer"].get<std::string>();
  }
  if (request.options.contains("significance")) {
    options.significance = request.options["significance"].get<std::string>();
  }
  if (request.options.contains("per_task")) {
    options.per_task = request.options["per_task"].get<bool>();
  }
  if (request.options.contains("bootstrap_resamples")) {
    options.bootstrap_resamples = request.options["bootstrap_resamples"].get<int>();
  }
  if (request.options.contains("bootstrap_seed")) {
    options.bootstrap_seed = request.options["bootstrap_seed"].get<uint64_t>();
  }
  const CurriculumReport report = BuildCurriculumReport(dirs, options);
  return {report.markdown, report.plots};
}

}  // namespace

Json ResolveCurriculum(const Json& config) {
  Json tree = config;
  const std::string root = experiment::ConfigRootOf(tree);
  if (tree.is_object()) tree.erase("_config_root");
  const CurriculumOptions options = CurriculumSchema().Parse(tree);
  const auto tasks = ParseTasks(options.tasks, root, options.label_dim);
  if (options.analysis_task >= static_cast<int>(tasks.size())) {
    throw ConfigError("config key 'analysis_task': value " + std::to_string(options.analysis_task) +
                      " is not allowed; expected -1 (off) or a task index in [0, " +
                      std::to_string(tasks.size() - 1) + "]");
  }
  // A curriculum's tasks share one observation and action space (one network learns them all):
  // checked here, before anything is written, not when the first run starts.
  const auto first = env::MakeEnvironment(tasks[0].env, tasks[0].env_config);
  for (size_t i = 1; i < tasks.size(); ++i) {
    const auto e = env::MakeEnvironment(tasks[i].env, tasks[i].env_config);
    if (!(e->observation_space() == first->observation_space()) ||
        !(e->action_space() == first->action_space())) {
      throw ConfigError("config key 'tasks[" + std::to_string(i) + "]': task '" + tasks[i].name +
                        "' has a different observation or action space from task '" +
                        tasks[0].name + "'; a curriculum's tasks must share them");
    }
  }
  ValidateMethods(options);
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

experiment::RunResults RunCurriculum(const Json& resolved_in,
                                     const experiment::RunRequest& request) {
  Json resolved = resolved_in;
  resolved.erase("resolved_methods");
  const std::string root = experiment::ConfigRootOf(resolved);
  resolved.erase("_config_root");
  CurriculumOptions options = CurriculumSchema().Parse(resolved);
  if (!request.methods.empty()) options.methods = request.methods;
  const auto tasks = ParseTasks(options.tasks, root, options.label_dim);

  // Single-task experts first, so forward transfer can be computed as soon as others finish.
  std::vector<std::string> ordered;
  for (bool experts : {true, false}) {
    for (const auto& m : options.methods) {
      if (IsSingleTaskExpert(m) == experts) ordered.push_back(m);
    }
  }
  const auto jobs = experiment::PlanRunJobs(request.out_dir, ordered, request.seeds);

  std::atomic<int64_t> steps_done{0};
  experiment::JobProgress progress;
  progress.label = options.experiment;
  progress.total = static_cast<int64_t>(jobs.size()) * options.steps_per_task *
                   static_cast<int64_t>(tasks.size());
  progress.done = &steps_done;
  progress.quiet = request.quiet || request.eval_only;
  experiment::RunResults results = experiment::RunJobsSideBySide(
      jobs, request.threads, progress, [&](const experiment::RunJob& job) {
        RunSpec spec;
        spec.options = &options;
        spec.tasks = &tasks;
        spec.method = job.method;
        spec.method_config = MethodConfig(options, job.method);
        spec.seed = job.seed;
        spec.dir = job.dir;
        spec.resume = request.existing == experiment::ExistingDirectory::kResume;
        spec.eval_only = request.eval_only;
        spec.steps_done = &steps_done;
        // spec.threads stays 1: a run can split its PPO passes over a team (nn/fused_mlp.h, same
        // bits for any team size), but on CT8 a team of 2 measured 33.2 s wall against 32.8 s
        // for one thread (quiet 2-core machine, BENCHMARKS.md) and doubled the CPU used, so
        // spare `--threads` are not given to the runs.
        const RunOutcome outcome = ExecuteRun(spec);
        return experiment::JobResult{outcome.status, outcome.error};
      });
  if (!request.eval_only) AttachForwardTransfer(request.out_dir, tasks.size());
  return results;
}

NEUROMOD_REGISTER_EXPERIMENT_KIND((experiment::ExperimentKind{
    "curriculum",
    "lifelong curriculum of tasks learned in sequence (Chapter 5)",
    {{"--steps-per-task", "steps_per_task"}},
    ResolveCurriculum,
    CurriculumMethods,
    RunCurriculum,
    ReportCurriculum,
    {},
    /*supports_eval_only=*/true,
    // The agents' networks: trunk sizes, mask kind and threshold (per resolved method), the
    // observation + label inputs (tasks, label_dim).
    {"label_dim", "tasks", "resolved_methods.*.ppo.hidden_sizes", "resolved_methods.*.mask_type",
     "resolved_methods.*.strict_threshold"}}));

}  // namespace neuromod::lifelong
