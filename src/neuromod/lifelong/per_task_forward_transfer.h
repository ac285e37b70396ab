// Per-task forward transfer of curriculum runs (thesis §5.9.6, Tables 5.19–5.23): for every
// learner that reports forward transfer (not the single-task experts, not Mask_RI, whose tasks
// are learned independently), one row with task i's forward transfer against the single-task
// expert of the same seed, mean ± 95% t-interval over the seeds, and the average over tasks in
// the last column. `neuromod report --per-task` appends it to the curriculum report.
//
// The thesis's cells are means over seeds only; the interval here is the t-interval of the same
// seeds (a single seed prints the mean alone). "Avg" is each seed's mean over its tasks with a
// defined value (summary.json's forward_transfer.mean), then mean ± t-interval over seeds — the
// thesis's last column is the same mean.
#ifndef NEUROMOD_LIFELONG_PER_TASK_FORWARD_TRANSFER_H_
#define NEUROMOD_LIFELONG_PER_TASK_FORWARD_TRANSFER_H_

#include <string>
#include <vector>

#include "neuromod/lifelong/curriculum_report.h"

namespace neuromod::lifelong {

// The Markdown section (a caption line, the table, the task legend). `training` selects the
// training-curve forward transfer (the thesis's) or the evaluation-window one. Methods without a
// forward transfer for any task get no row; if no method has one, the section says so.
std::string PerTaskForwardTransferSection(const std::vector<MethodRuns>& methods,
                                          const std::vector<std::string>& task_names,
                                          bool training);

}  // namespace neuromod::lifelong

#endif  // NEUROMOD_LIFELONG_PER_TASK_FORWARD_TRANSFER_H_
