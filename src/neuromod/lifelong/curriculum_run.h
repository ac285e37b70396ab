// One curriculum run: one method, one seed, into DIR/<method>/seed<k>/ (see curriculum.h).
//
// Checkpoints (experiment/run_checkpoint.h) at task boundaries, every `checkpoint_interval`
// iterations and when a stop is requested (Ctrl-C, SIGTERM); a run resumed from any of them ends
// byte-identical (eval.csv, train.csv, summary.json figures) to an uninterrupted one with the
// same seed, and `eval_only` on the final checkpoint reproduces the final evaluation. A
// checkpoint is validated field by field against the experiment before use; a NaN/Inf in a
// loss, gradient or parameter stops the run with the last good checkpoint named.
#ifndef NEUROMOD_LIFELONG_CURRICULUM_RUN_H_
#define NEUROMOD_LIFELONG_CURRICULUM_RUN_H_

#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

#include "neuromod/experiment/experiment.h"
#include "neuromod/lifelong/curriculum.h"
#include "neuromod/lifelong/run_log.h"

namespace neuromod::lifelong {

struct RunSpec {
  const CurriculumOptions* options = nullptr;
  const std::vector<TaskSpec>* tasks = nullptr;
  std::string method;
  Json method_config;
  uint64_t seed = 0;
  std::string dir;  // DIR/<method>/seed<k>
  bool resume = false;
  bool eval_only = false;
  std::atomic<int64_t>* steps_done = nullptr;  // progress counter shared by parallel runs
  int threads = 1;  // compute threads of this run (the agent's, e.g. PPO's minibatch passes)
  // Testing hook: stop (as if killed, without a checkpoint) after this many global iterations;
  // 0 = never.
  int64_t stop_after_iterations = 0;
};

struct RunOutcome {
  experiment::RunStatus status = experiment::RunStatus::kFailed;
  std::string error;  // what failed (or why it stopped) and what was kept
  std::vector<EvalRow> eval_rows;
  Json summary;
  bool completed() const { return status == experiment::RunStatus::kCompleted; }
};

// Single-task-expert methods train a fresh agent on each task alone.
bool IsSingleTaskExpert(const std::string& method);

RunOutcome ExecuteRun(const RunSpec& spec);

}  // namespace neuromod::lifelong

#endif  // NEUROMOD_LIFELONG_CURRICULUM_RUN_H_
