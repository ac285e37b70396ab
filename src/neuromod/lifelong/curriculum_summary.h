// A curriculum run's summary.json as a typed struct (docs/cli.md: total_eval, forward_transfer
// {mean, per_task}, final_eval, plus the common RunSummary fields), written by the protocol and
// by the forward-transfer pass, read by the report — one definition of the file's keys.
#ifndef NEUROMOD_LIFELONG_CURRICULUM_SUMMARY_H_
#define NEUROMOD_LIFELONG_CURRICULUM_SUMMARY_H_

#include <optional>
#include <string>
#include <vector>

#include "neuromod/core/config.h"
#include "neuromod/experiment/run_summary.h"

namespace neuromod::lifelong {

// Forward transfer of one run; absent values (no expert run, undefined ratio) are nullopt.
struct ForwardTransferSummary {
  std::optional<double> mean;
  std::vector<std::optional<double>> per_task;
};

struct CurriculumSummary {
  experiment::RunSummary run;
  // AUC of the lifelong evaluation curve: Σ over evaluation points of the summed per-task mean
  // returns (thesis Tables 5.1–5.3 "Total Eval").
  double total_eval = 0.0;
  // Training-curve forward transfer (thesis §5.5, the default) and the evaluation-window
  // variant; empty until the single-task experts of the same seed exist.
  ForwardTransferSummary forward_transfer;
  std::optional<ForwardTransferSummary> forward_transfer_evaluation;
  std::vector<std::optional<double>> final_eval;  // per task, after the last task
  std::vector<std::string> task_names;

  Json ToJson() const;
  // Throws RuntimeFailure naming `file` and the bad key.
  static CurriculumSummary FromJson(const Json& j, const std::string& file);
  static CurriculumSummary Read(const std::string& path);
  void Write(const std::string& path) const;  // atomically, as JSON
};

Json ToJson(const ForwardTransferSummary& ft);
// NaN ↔ nullopt.
std::optional<double> OptionalValue(double v);

}  // namespace neuromod::lifelong

#endif  // NEUROMOD_LIFELONG_CURRICULUM_SUMMARY_H_
