// The figures every finished run reports (docs/cli.md summary.json: experiment, method, seed,
// wall_seconds, env_steps), as a typed struct that each experiment kind's summary embeds
// (lifelong::CurriculumSummary, the meta-RL and evolution summaries), with the method's metadata
// and the time split. Read back with every field checked, naming the file.
#ifndef NEUROMOD_EXPERIMENT_RUN_SUMMARY_H_
#define NEUROMOD_EXPERIMENT_RUN_SUMMARY_H_

#include <cstdint>
#include <string>

#include "neuromod/core/config.h"

namespace neuromod::experiment {

// Where a run's time went (seconds), and its throughput.
struct RunTiming {
  double seconds_env = 0.0;         // environment stepping
  double seconds_inference = 0.0;   // acting (rollouts)
  double seconds_update = 0.0;      // learning updates
  double seconds_evaluation = 0.0;  // evaluation episodes
  // Agent work at task boundaries (EWC's Fisher, mask consolidation) and checkpoint writing, of
  // the process that finished the run (not carried across a resume).
  double seconds_task_end = 0.0;
  double seconds_checkpoint = 0.0;
  double env_steps_per_second = 0.0;
};

struct RunSummary {
  std::string experiment;
  std::string method;
  uint64_t seed = 0;
  double wall_seconds = 0.0;
  int64_t env_steps = 0;
  // Method metadata, so reports need no method registry.
  bool single_task_expert = false;
  bool reports_forward_transfer = true;
  RunTiming timing;

  // Adds the common keys to `out` ("method_info" and "timing" as sub-objects).
  void WriteTo(Json& out) const;
  // Reads the common keys of a summary.json; throws RuntimeFailure naming `file` and the key.
  static RunSummary ReadFrom(const Json& summary, const std::string& file);
};

}  // namespace neuromod::experiment

#endif  // NEUROMOD_EXPERIMENT_RUN_SUMMARY_H_
