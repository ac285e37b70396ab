// The "pearl" experiment kind (thesis §4.6.1, Figs. 4.3a–c; Table 4.3): PEARL meta-trained with
// the standard (`spn`) or the neuromodulated (`npn`) actor on point-robot, cheetah-dir or
// cheetah-vel, every policy × seed one run directory DIR/<policy>/seed<k>/ (docs/cli.md):
//   config.yaml    the run's PEARL options in full;
//   train.csv      per iteration: env steps so far and the last gradient step's losses and
//                  posterior statistics;
//   eval.csv       every `eval_every` iterations: oyster's test metric, the mean over the test
//                  tasks of the last trajectory's return (PearlAlgorithm::EvaluateTasks);
//   meta_test.csv  after training: sim_policy's meta-test, the return of every trajectory on
//                  every test task (task, trajectory, return);
//   timing.csv     per iteration: seconds collecting, training and evaluating (not compared on
//                  resume: wall time is not reproducible);
//   summary.json   RunSummary + final_test_return + meta_test [{trajectory, mean_return}];
//   checkpoint/    RunCheckpoint: networks, Adam moments, generators, replay and encoder
//                  buffers, counters and the CSV rows; written every `checkpoint_every`
//                  iterations and on a stop, so --resume continues bit for bit.
#ifndef NEUROMOD_SYSTEMS_METARL_PEARL_PEARL_EXPERIMENT_H_
#define NEUROMOD_SYSTEMS_METARL_PEARL_PEARL_EXPERIMENT_H_

#include <cstdint>
#include <string>
#include <vector>

#include "neuromod/core/config.h"
#include "neuromod/experiment/experiment.h"
#include "neuromod/systems/metarl/pearl/pearl_options.h"

namespace neuromod::metarl {

struct PearlExperimentOptions {
  std::string kind = "pearl";
  std::string experiment = "pearl";
  std::string preset = "point-robot";  // Table 4.3 column: point-robot, cheetah-dir, cheetah-vel
  std::vector<std::string> methods = {"spn", "npn"};
  std::string against = "spn";  // reference policy of the report's tests
  int64_t iterations = 500;     // training iterations (`--iterations`)
  int64_t eval_every = 1;       // oyster evaluates after every iteration
  int64_t checkpoint_every = 1;
  int64_t meta_test_trajectories = 10;  // sim_policy's --num_trajs (the reference script: 200)
  Json pearl = Json::object();          // PEARL options over the preset (pearl_options.h)
  Json reference = Json();              // optional: the thesis's figures, printed by the report
};

const Schema<PearlExperimentOptions>& PearlExperimentSchema();

// The PEARL options of one policy: the preset, then the `pearl` section, then policy and
// iteration count from the experiment.
PearlOptions PearlRunOptions(const PearlExperimentOptions& experiment, const std::string& policy);

// Validates the experiment tree (every key; the environment built once) and returns it fully
// resolved: `pearl` written out in full (without policy and num_iterations, which the methods
// and `iterations` set) and `resolved_methods` with each policy's complete PEARL options.
Json ResolvePearlExperiment(const Json& config);

// Runs every policy × seed of the request (`threads` runs side by side).
experiment::RunResults RunPearlExperiment(const Json& resolved,
                                          const experiment::RunRequest& request);

// The report of finished runs (pearl_report.cc); writes DIRS[0]/report.md and plots.
experiment::ReportResult ReportPearlExperiment(const std::vector<std::string>& dirs,
                                               const experiment::ReportRequest& request);

}  // namespace neuromod::metarl

#endif  // NEUROMOD_SYSTEMS_METARL_PEARL_PEARL_EXPERIMENT_H_
