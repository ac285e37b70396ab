// The "pearl" experiment kind and its built-in experiments (pearl_experiment.h).
#include "neuromod/systems/metarl/pearl_experiment.h"

#include <atomic>

#include "neuromod/core/error.h"
#include "neuromod/core/parallel.h"
#include "neuromod/core/progress.h"
#include "neuromod/experiment/interrupt.h"
#include "neuromod/systems/metarl/pearl_run.h"

namespace neuromod::metarl {

experiment::RunResults RunPearlExperiment(const Json& resolved_in,
                                          const experiment::RunRequest& request) {
  if (request.eval_only) {
    throw UsageError(
        "--eval-only does not apply to pearl experiments: the meta-test after "
        "training (meta_test.csv) is their evaluation");
  }
  Json resolved = resolved_in;
  resolved.erase("resolved_methods");
  resolved.erase("_config_root");
  PearlExperimentOptions options = PearlExperimentSchema().Parse(resolved);
  const std::vector<std::string> policies =
      request.methods.empty() ? options.methods : request.methods;
  struct Job {
    std::string policy;
    uint64_t seed;
  };
  std::vector<Job> jobs;
  for (const auto& p : policies) {
    for (auto s : request.seeds) jobs.push_back({p, s});
  }
  experiment::RunResults results;
  results.runs.resize(jobs.size());
  std::atomic<int64_t> iterations_done{0};
  const int threads = std::max(1, std::min<int>(request.threads, static_cast<int>(jobs.size())));
  ThreadPool pool(threads);
  Progress progress(options.experiment, static_cast<int64_t>(jobs.size()) * options.iterations,
                    request.quiet);
  ThreadPool::ForOptions for_options;
  for_options.on_tick = [&] { progress.Update(iterations_done.load(), "iterations"); };
  pool.ParallelFor(
      static_cast<int64_t>(jobs.size()),
      [&](int64_t i, int) {
        const Job& job = jobs[static_cast<size_t>(i)];
        auto& line = results.runs[static_cast<size_t>(i)];
        line.method = job.policy;
        line.seed = job.seed;
        if (experiment::StopRequested()) {
          line.status = experiment::RunStatus::kInterrupted;
          line.message = "not started before the stop";
          return;
        }
        PearlRunSpec spec;
        spec.experiment = &options;
        spec.policy = job.policy;
        spec.seed = job.seed;
        spec.dir = request.out_dir + "/" + job.policy + "/seed" + std::to_string(job.seed);
        spec.resume = request.existing == experiment::ExistingDirectory::kResume;
        spec.iterations_done = &iterations_done;
        try {
          const PearlRunOutcome outcome = ExecutePearlRun(spec);
          line.status = outcome.status;
          line.message = outcome.message;
        } catch (const std::exception& e) {
          line.status = experiment::RunStatus::kFailed;
          line.message = e.what();
        }
      },
      for_options);
  progress.Finish(std::to_string(jobs.size()) + " runs");
  return results;
}

namespace {

std::vector<std::string> PearlMethods(const Json& resolved) {
  return resolved.at("methods").get<std::vector<std::string>>();
}

std::vector<experiment::ExperimentKind::CatalogEntry> PearlCatalog() {
  return {{"policy", "spn", "PEARL's standard tanh-Gaussian actor, [300]x3 (pearl experiments)"},
          {"policy", "npn",
           "PEARL's neuromodulated actor: 3 soft-gated NM layers of 300 (pearl experiments)"}};
}

}  // namespace

NEUROMOD_REGISTER_EXPERIMENT_KIND((experiment::ExperimentKind{
    "pearl",
    "PEARL meta-RL with a standard or neuromodulated actor (Chapter 4, Fig. 4.3)",
    {{"--iterations", "iterations"}},
    ResolvePearlExperiment,
    PearlMethods,
    RunPearlExperiment,
    ReportPearlExperiment,
    PearlCatalog}));

NEUROMOD_REGISTER_EXPERIMENT((experiment::ExperimentType{
    "pearl-point-robot", "Chapter 4 PEARL on the 2D point robot, spn vs npn (Fig. 4.3a, Table 4.3)",
    "experiments/pearl-point-robot.yaml"}));
NEUROMOD_REGISTER_EXPERIMENT((experiment::ExperimentType{
    "pearl-cheetah-dir",
    "Chapter 4 PEARL on Half-Cheetah direction, spn vs npn (Fig. 4.3b, Table 4.3)",
    "experiments/pearl-cheetah-dir.yaml"}));
NEUROMOD_REGISTER_EXPERIMENT((experiment::ExperimentType{
    "pearl-cheetah-vel",
    "Chapter 4 PEARL on Half-Cheetah velocity, spn vs npn (Fig. 4.3c, Table 4.3)",
    "experiments/pearl-cheetah-vel.yaml"}));

}  // namespace neuromod::metarl
