// `neuromod report DIR...`: the thesis-style results of finished curriculum runs (Tables 5.1–5.3:
// total evaluation and forward transfer, mean ± 95% CI; §5.9.1: Welch t-tests and bootstrap CIs
// against a reference method), written to DIR/report.md, plus the figures in DIR/plots/.
#ifndef NEUROMOD_REPORT_REPORT_COMMAND_H_
#define NEUROMOD_REPORT_REPORT_COMMAND_H_

#include <map>
#include <string>
#include <vector>

#include "neuromod/core/config.h"
#include "neuromod/lifelong/run_log.h"

namespace neuromod::report {

struct ReportOptions {
  std::string against;  // reference method of the significance tests ("" = experiment's)
  bool plots = true;
  int bootstrap_resamples = 10000;
  uint64_t bootstrap_seed = 0;
  // Which forward transfer the table shows: "training" (summary key forward_transfer, the
  // thesis's training-curve AUCs) or "evaluation" (forward_transfer_evaluation).
  std::string forward_transfer = "training";
};

// Everything read from one method's seed directories.
struct MethodRuns {
  std::string method;
  std::vector<uint64_t> seeds;
  std::vector<Json> summaries;
  std::vector<std::vector<lifelong::EvalRow>> eval;
  std::vector<std::vector<lifelong::TrainRow>> train;
  std::vector<Json> analysis;              // analysis.json per seed (empty object if absent)
  std::vector<Json> action_probabilities;  // action_probabilities.json per seed (or empty)
};

struct RunReport {
  std::string markdown;
  std::vector<std::string> task_names;
  std::vector<MethodRuns> methods;  // in the experiment's method order
  std::vector<std::string> plots;   // PNG files written
};

// Reads the runs under `dirs`, writes <first dir>/report.md (and plots), returns the report.
// Throws UsageError if a directory holds no finished run.
RunReport BuildRunReport(const std::vector<std::string>& dirs, const ReportOptions& options);

}  // namespace neuromod::report

#endif  // NEUROMOD_REPORT_REPORT_COMMAND_H_
