// The "penna-compare" experiment kind (thesis §3.5.1, Figs. 3.4 and 3.5; penna_compare.h): runs
// the seeds × methods one after the other and reports them together. Built-in experiment:
// penna-compare-ct-d2 (configs/experiments/).
#include <filesystem>

#include "neuromod/core/progress.h"
#include "neuromod/evolution/communicator.h"
#include "neuromod/experiment/experiment.h"
#include "neuromod/experiment/interrupt.h"
#include "neuromod/experiment/run_jobs.h"
#include "neuromod/systems/penna/penna_compare.h"

namespace neuromod::systems::penna {
namespace {

experiment::RunResults RunCompare(const Json& resolved, const experiment::RunRequest& request) {
  const PennaCompare c = ParsePennaCompare(resolved);
  evolution::Communicator& comm = evolution::WorldCommunicator();
  const int64_t ready = 1;
  comm.AllGather(std::span<const int64_t>(&ready, 1));
  const int64_t total = static_cast<int64_t>(request.seeds.size() * request.methods.size());
  Progress progress(c.experiment, total, request.quiet || comm.rank() != 0);
  experiment::RunResults results;
  int64_t done = 0;
  for (const uint64_t seed : request.seeds) {
    for (const auto& method : request.methods) {
      const experiment::RunJob job{method, seed,
                                   experiment::RunDirectoryOf(request.out_dir, method, seed)};
      // --resume keeps the method runs that finished (compare.json written) and reruns the
      // others from the start.
      if (!experiment::StopRequested() &&
          request.existing == experiment::ExistingDirectory::kResume &&
          std::filesystem::exists(job.dir + "/compare.json")) {
        results.runs.push_back({method, seed, experiment::RunStatus::kCompleted, ""});
        progress.Update(++done, method + " seed " + std::to_string(seed) + " kept");
        continue;
      }
      const bool started = !experiment::StopRequested();
      results.runs.push_back(experiment::RunOneJob(job, [&](const experiment::RunJob& j) {
        if (request.existing == experiment::ExistingDirectory::kResume) {
          std::filesystem::remove_all(j.dir);
        }
        progress.Update(done, j.method + " seed " + std::to_string(j.seed));
        const experiment::RunOutcomeLine line =
            RunCompareMethod(c, j.method, j.seed, j.dir, request.threads, request.quiet);
        return experiment::JobResult{line.status, line.message};
      }));
      if (started) progress.Update(++done, method + " seed " + std::to_string(seed) + " done");
    }
  }
  progress.Finish(std::to_string(results.runs.size()) + " runs");
  return results;
}

}  // namespace

NEUROMOD_REGISTER_EXPERIMENT_KIND((experiment::ExperimentKind{
    "penna-compare",
    "PENN-A against MAML, CAVIA and RL² on the same CT-graph trials (Chapter 3, Figs. 3.4-3.5)",
    {},
    [](const Json& config) {
      return ResolvePennaCompare(config, experiment::ConfigRootOf(config));
    },
    [](const Json& resolved) { return resolved.at("methods").get<std::vector<std::string>>(); },
    RunCompare,
    ReportPennaCompare,
    [] {
      return std::vector<experiment::ExperimentKind::CatalogEntry>{
          {"method", "penna", "PENN-A (the penna kind's run)"},
          {"method", "maml", "MAML meta-trained by systems/metarl, adapted within each trial"},
          {"method", "cavia", "CAVIA meta-trained by systems/metarl, adapted within each trial"},
          {"method", "rl2", "RL²: GRU over whole trials, recurrent PPO, observation only"},
          {"method", "rl2-extra", "RL² with previous reward, done and action as extra input"}};
    }}));

NEUROMOD_REGISTER_EXPERIMENT((experiment::ExperimentType{
    "penna-compare-ct-d2",
    "Chapter 3 Figs. 3.4/3.5: PENN-A vs MAML, CAVIA, RL² (± extra input) on CT-graph depth 2",
    "experiments/penna-compare-ct-d2.yaml"}));

}  // namespace neuromod::systems::penna
