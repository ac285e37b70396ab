// One PEARL run — one policy, one seed — into DIR/<policy>/seed<k>/ (files: pearl_experiment.h).
// A loss, posterior statistic, parameter or test return that is NaN/Inf stops the run with the
// last good checkpoint kept; a stop request (Ctrl-C, SIGTERM) checkpoints and returns
// interrupted; a resumed run ends with train.csv, eval.csv, meta_test.csv and the summary's
// figures byte-identical to an uninterrupted one.
#ifndef NEUROMOD_SYSTEMS_METARL_PEARL_PEARL_RUN_H_
#define NEUROMOD_SYSTEMS_METARL_PEARL_PEARL_RUN_H_

#include <atomic>
#include <cstdint>
#include <string>

#include "neuromod/experiment/experiment.h"
#include "neuromod/systems/metarl/pearl/pearl_experiment.h"

namespace neuromod::metarl {

struct PearlRunSpec {
  const PearlExperimentOptions* experiment = nullptr;
  std::string policy;  // spn or npn
  uint64_t seed = 0;
  std::string dir;  // DIR/<policy>/seed<k>
  bool resume = false;
  // Compute threads of this run's gradient steps (the fast engine's networks side by side; the
  // results do not depend on it).
  int threads = 1;
  std::atomic<int64_t>* iterations_done = nullptr;  // progress counter shared by parallel runs
  // Testing hook: return (as if killed, without a final checkpoint) after this many iterations
  // of this process; 0 = never.
  int64_t stop_after_iterations = 0;
  // Testing hook: after this many iterations, write a NaN into a policy weight (as a diverged
  // update would); 0 = never.
  int64_t poison_after_iterations = 0;
};

struct PearlRunOutcome {
  experiment::RunStatus status = experiment::RunStatus::kFailed;
  std::string message;  // what failed or why it stopped, and what was kept
};

PearlRunOutcome ExecutePearlRun(const PearlRunSpec& spec);

}  // namespace neuromod::metarl

#endif  // NEUROMOD_SYSTEMS_METARL_PEARL_PEARL_RUN_H_
