// One curriculum run: one method, one seed, into DIR/<method>/seed<k>/ (see curriculum.h).
// Checkpoints at task boundaries and every `checkpoint_interval` iterations; a resumed run
// continues to the same result as an uninterrupted one (same seed and thread count).
#ifndef NEUROMOD_LIFELONG_CURRICULUM_RUN_H_
#define NEUROMOD_LIFELONG_CURRICULUM_RUN_H_

#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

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
  // Testing hook: stop (as if killed) after this many global iterations; 0 = never.
  int64_t stop_after_iterations = 0;
};

struct RunOutcome {
  bool completed = false;
  std::string error;  // non-empty: the run failed (message says what was kept)
  std::vector<EvalRow> eval_rows;
  Json summary;
};

// Single-task-expert methods train a fresh agent on each task alone.
bool IsSingleTaskExpert(const std::string& method);

RunOutcome ExecuteRun(const RunSpec& spec);

}  // namespace neuromod::lifelong

#endif  // NEUROMOD_LIFELONG_CURRICULUM_RUN_H_
