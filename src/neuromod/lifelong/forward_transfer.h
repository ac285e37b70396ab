// Forward transfer of a curriculum run against the single-task experts of the same seed
// (thesis §5.5, Continual World's normalised FT; reference notes §2.8), attached to each run's
// summary.json once the `ste` runs exist in the same run directory.
#ifndef NEUROMOD_LIFELONG_FORWARD_TRANSFER_H_
#define NEUROMOD_LIFELONG_FORWARD_TRANSFER_H_

#include <cstddef>
#include <string>
#include <vector>

#include "neuromod/lifelong/run_log.h"

namespace neuromod::lifelong {

struct ForwardTransfer {
  double mean = 0.0;              // mean over tasks with a defined FT_i (NaN if none)
  std::vector<double> per_task;   // NaN where undefined (no expert curve, or AUC_i^b = 1)
};

// Task i's window = the evaluation rows taken while task i was being trained (row.task == i).
// AUC_i = mean of task i's return over its window in `rows`; AUC_i^b the same over `expert`
// (the single-task expert's curve, on the same global x-axis). FT_i = (AUC_i − AUC_i^b) /
// (1 − AUC_i^b), Continual World's normalised forward transfer, for returns in [0, 1].
ForwardTransfer ComputeForwardTransfer(const std::vector<EvalRow>& rows,
                                       const std::vector<EvalRow>& expert, size_t num_tasks);

// For every DIR/<method>/seed<k>/summary.json (method ≠ ste) whose DIR/ste/seed<k>/eval.csv
// exists, writes "forward_transfer": {"mean", "per_task"} into the summary.
void AttachForwardTransfer(const std::string& out_dir, size_t num_tasks);

}  // namespace neuromod::lifelong

#endif  // NEUROMOD_LIFELONG_FORWARD_TRANSFER_H_
