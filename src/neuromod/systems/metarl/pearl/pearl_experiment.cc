// The "pearl" experiment kind and its built-in experiments (pearl_experiment.h).
#include "neuromod/systems/metarl/pearl/pearl_experiment.h"

#include <algorithm>
#include <atomic>

#include "neuromod/core/error.h"
#include "neuromod/experiment/run_jobs.h"
#include "neuromod/systems/metarl/pearl/pearl_run.h"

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
  const auto jobs = experiment::PlanRunJobs(request.out_dir, policies, request.seeds);
  std::atomic<int64_t> iterations_done{0};
  experiment::JobProgress progress;
  progress.label = options.experiment;
  progress.total = static_cast<int64_t>(jobs.size()) * options.iterations;
  progress.done = &iterations_done;
  progress.quiet = request.quiet;
  experiment::RunResults results = experiment::RunJobsSideBySide(
      jobs, request.threads, progress, [&](const experiment::RunJob& job) {
        PearlRunSpec spec;
        spec.experiment = &options;
        spec.policy = job.method;
        spec.seed = job.seed;
        spec.dir = job.dir;
        spec.resume = request.existing == experiment::ExistingDirectory::kResume;
        // A run alone (or with spare threads) spreads its step's networks over them.
        spec.threads =
            std::max(1, request.threads / std::max<int>(1, static_cast<int>(jobs.size())));
        spec.iterations_done = &iterations_done;
        const PearlRunOutcome outcome = ExecutePearlRun(spec);
        return experiment::JobResult{outcome.status, outcome.message};
      });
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
    {{"--iterations", "iterations"}, {"--device", "pearl.device"}},
    ResolvePearlExperiment,
    PearlMethods,
    RunPearlExperiment,
    ReportPearlExperiment,
    PearlCatalog,
    /*supports_eval_only=*/false,
    // The encoder, actor and critics' sizes and the environment that sizes their inputs.
    {"preset", "pearl.env", "pearl.latent_size", "pearl.net_size", "pearl.encoder_size",
     "pearl.nm_size", "pearl.use_information_bottleneck"}}));

NEUROMOD_REGISTER_EXPERIMENT((experiment::ExperimentType{
    "pearl-point-robot", "Chapter 4 PEARL on the 2D point robot, spn vs npn (Fig. 4.3a, Table 4.3)",
    "experiments/pearl-point-robot.yaml"}));
NEUROMOD_REGISTER_EXPERIMENT((experiment::ExperimentType{
    "pearl-point-robot-small",
    "Chapter 4 PEARL on the 2D point robot at 64-unit widths, 100 iterations (fits 2 h of CPU)",
    "experiments/pearl-point-robot-small.yaml"}));
NEUROMOD_REGISTER_EXPERIMENT((experiment::ExperimentType{
    "pearl-cheetah-dir",
    "Chapter 4 PEARL on Half-Cheetah direction, spn vs npn (Fig. 4.3b, Table 4.3)",
    "experiments/pearl-cheetah-dir.yaml"}));
NEUROMOD_REGISTER_EXPERIMENT((experiment::ExperimentType{
    "pearl-cheetah-vel",
    "Chapter 4 PEARL on Half-Cheetah velocity, spn vs npn (Fig. 4.3c, Table 4.3)",
    "experiments/pearl-cheetah-vel.yaml"}));

}  // namespace neuromod::metarl
