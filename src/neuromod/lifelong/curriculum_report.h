// `neuromod report DIR...` for curriculum runs: the thesis-style results of finished runs
// (Tables 5.1–5.3: total evaluation and forward transfer, mean ± 95% t-CI over seeds; §5.9.1:
// Welch t-tests and bootstrap CIs against a reference method), beside the thesis's own figures
// when the experiment carries them (`reference:` in its YAML), written to DIR/report.md, plus the
// figures in DIR/plots/.
//
// Forward transfer's table cell pools seeds × tasks as the thesis does (§5.5). Its significance
// test by default compares per-seed means (one FT value per run — the independent samples);
// `significance: pooled` tests the pooled seeds × tasks values instead, as the thesis did. Groups
// with fewer than 2 values get no test and no interval. `per_task` adds the per-task forward
// transfer (Tables 5.19–5.23).
#ifndef NEUROMOD_LIFELONG_CURRICULUM_REPORT_H_
#define NEUROMOD_LIFELONG_CURRICULUM_REPORT_H_

#include <string>
#include <vector>

#include "neuromod/core/config.h"
#include "neuromod/lifelong/curriculum_summary.h"
#include "neuromod/lifelong/run_log.h"

namespace neuromod::lifelong {

struct CurriculumReportOptions {
  std::string against;  // reference method of the significance tests ("" = experiment's)
  bool plots = true;
  int bootstrap_resamples = 10000;
  uint64_t bootstrap_seed = 0;
  // Which forward transfer the table shows: "training" (summary key forward_transfer, the
  // thesis's training-curve AUCs) or "evaluation" (forward_transfer_evaluation).
  std::string forward_transfer = "training";
  // Forward transfer's significance samples: "per-seed" (one mean per run) or "pooled".
  std::string significance = "per-seed";
  // Append the per-task forward-transfer table (thesis Tables 5.19–5.23,
  // per_task_forward_transfer.h) after the significance tests.
  bool per_task = false;
};

// Everything read from one method's seed directories.
struct MethodRuns {
  std::string method;
  bool single_task_expert = false;
  bool reports_forward_transfer = true;
  std::vector<uint64_t> seeds;
  std::vector<CurriculumSummary> summaries;
  std::vector<std::vector<EvalRow>> eval;
  std::vector<std::vector<TrainRow>> train;
  std::vector<Json> analysis;              // analysis.json per seed (empty object if absent)
  std::vector<Json> action_probabilities;  // action_probabilities.json per seed (or empty)
};

struct CurriculumReport {
  std::string markdown;
  std::vector<std::string> task_names;
  std::vector<MethodRuns> methods;  // in the experiment's method order
  std::vector<std::string> plots;   // PNG files written
};

// Reads the runs under `dirs`, writes <first dir>/report.md (and plots), returns the report.
// Throws UsageError if a directory holds no finished run.
CurriculumReport BuildCurriculumReport(const std::vector<std::string>& dirs,
                                       const CurriculumReportOptions& options);

}  // namespace neuromod::lifelong

#endif  // NEUROMOD_LIFELONG_CURRICULUM_REPORT_H_
