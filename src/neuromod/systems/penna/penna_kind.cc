// The "penna" experiment kind (thesis Ch. 3): resolves a PENN-A experiment, runs its seeds one
// after the other (each on `--threads` worker threads, and over the MPI ranks when started by
// mpirun), and reports through penna_report.h. Built-in experiments: penna-ct-d2, penna-ct-d3,
// penna-tmaze (configs/experiments/).
#include <atomic>

#include "neuromod/core/progress.h"
#include "neuromod/evolution/communicator.h"
#include "neuromod/experiment/experiment.h"
#include "neuromod/experiment/run_jobs.h"
#include "neuromod/systems/penna/penna_report.h"
#include "neuromod/systems/penna/penna_run.h"

namespace neuromod::systems::penna {
namespace {

Json Resolve(const Json& config) {
  return ResolvePennaExperiment(config, experiment::ConfigRootOf(config));
}

std::vector<std::string> Methods(const Json& resolved) {
  return resolved.at("methods").get<std::vector<std::string>>();
}

experiment::RunResults Run(const Json& resolved, const experiment::RunRequest& request) {
  const PennaExperiment e = ParsePennaExperiment(resolved);
  evolution::Communicator& comm = evolution::WorldCommunicator();
  // Rank 0 has prepared the run directory before it gets here; the others wait for it.
  const int64_t ready = 1;
  comm.AllGather(std::span<const int64_t>(&ready, 1));
  const int64_t total = static_cast<int64_t>(request.seeds.size()) * e.generations;
  std::atomic<int64_t> done{0};
  Progress progress(e.experiment, total, request.quiet || comm.rank() != 0);
  experiment::RunResults results;
  // Seeds one after the other, each on all `--threads` (and every MPI rank), in this thread: the
  // MPI calls must come from the thread that initialised MPI.
  for (const uint64_t seed : request.seeds) {
    for (const auto& method : request.methods) {
      const experiment::RunJob job{method, seed,
                                   experiment::RunDirectoryOf(request.out_dir, method, seed)};
      results.runs.push_back(experiment::RunOneJob(job, [&](const experiment::RunJob& j) {
        PennaRunSpec spec;
        spec.experiment = &e;
        spec.seed = j.seed;
        spec.dir = j.dir;
        spec.threads = request.threads;
        spec.resume = request.existing == experiment::ExistingDirectory::kResume;
        spec.comm = &comm;
        spec.generations_done = &done;
        spec.on_generation = [&](const GenerationRow& row) {
          progress.Update(done.load(), "seed " + std::to_string(j.seed) + " generation " +
                                           std::to_string(row.generation) + " best " +
                                           std::to_string(row.best) + " mean " +
                                           std::to_string(row.mean));
        };
        const experiment::RunOutcomeLine line = ExecutePennaRun(spec);
        return experiment::JobResult{line.status, line.message};
      }));
    }
  }
  progress.Finish(std::to_string(results.runs.size()) + " runs");
  return results;
}

experiment::ReportResult Report(const std::vector<std::string>& dirs,
                                const experiment::ReportRequest& request) {
  PennaReportOptions options;
  options.plots = request.plots;
  if (request.options.contains("analysis")) {
    options.analysis = request.options["analysis"].get<bool>();
  }
  const PennaReport report = BuildPennaReport(dirs, options);
  return {report.markdown, report.plots};
}

}  // namespace

NEUROMOD_REGISTER_EXPERIMENT_KIND((experiment::ExperimentKind{
    "penna",
    "PENN-A: evolved neuromodulated Hebbian controllers on autoencoder features (Chapter 3)",
    {{"--generations", "generations"}, {"--population", "population"}},
    Resolve,
    Methods,
    Run,
    Report,
    [] {
      return std::vector<experiment::ExperimentKind::CatalogEntry>{
          {"method", "penna",
           "PENN-A: GA-evolved neuromodulated network + autoencoder trained each generation"}};
    }}));

NEUROMOD_REGISTER_EXPERIMENT((experiment::ExperimentType{
    "penna-ct-d2", "Chapter 3 PENN-A on the fully aliased depth-2 CT-graph (Fig. 3.4)",
    "experiments/penna-ct-d2.yaml"}));
NEUROMOD_REGISTER_EXPERIMENT((experiment::ExperimentType{
    "penna-ct-d3", "Chapter 3 PENN-A on the fully aliased depth-3 CT-graph (Fig. 3.6)",
    "experiments/penna-ct-d3.yaml"}));
NEUROMOD_REGISTER_EXPERIMENT((experiment::ExperimentType{
    "penna-tmaze", "Chapter 3 PENN-A in the first-person RGB double T-maze (Fig. 3.9)",
    "experiments/penna-tmaze.yaml"}));

}  // namespace neuromod::systems::penna
