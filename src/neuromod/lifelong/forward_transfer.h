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
  double mean = 0.0;             // mean over tasks with a defined FT_i (NaN if none)
  std::vector<double> per_task;  // NaN where there is no expert curve
};

// metrics::ComputeForwardTransfer (Continual World's normalised FT, see lifelong_metrics.h) on a
// run's evaluation rows, with task i's expert curve = the single-task expert's evaluations of
// task i during its window (the expert runs on the same global x-axis).
ForwardTransfer ComputeForwardTransfer(const std::vector<EvalRow>& rows,
                                       const std::vector<EvalRow>& expert, size_t num_tasks);

// The thesis's wording (§5.5): the same formula on the training curves — task i's per-iteration
// mean training return during its window, against the single-task expert's on task i
// (metrics::ComputeTrainingForwardTransfer). It reproduces Tables 5.1 and 5.6 (see
// docs/fidelity.md), so it is the default.
ForwardTransfer ComputeTrainingForwardTransfer(const std::vector<TrainRow>& rows,
                                               const std::vector<TrainRow>& expert,
                                               size_t num_tasks);
// For every DIR/<method>/seed<k>/summary.json of a learner whose single-task expert run of the
// same seed exists (the method whose summaries say single_task_expert, e.g. DIR/ste/seed<k>),
// writes "forward_transfer" (training curves) and "forward_transfer_evaluation" (evaluation
// windows), each {"mean", "per_task"}, into the summary.
void AttachForwardTransfer(const std::string& out_dir, size_t num_tasks);

}  // namespace neuromod::lifelong

#endif  // NEUROMOD_LIFELONG_FORWARD_TRANSFER_H_
