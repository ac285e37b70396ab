// Lifelong-learning metrics computed from an evaluation matrix (thesis §5.5, Tables 5.1–5.6;
// dlpbc/mask-lrl 584f785 `deep_rl/utils/trainer_ll.py`, awarelab/continual_world 73f63bb
// `continualworld/results_processing/tables.py`; docs/reference/mask_lrl.md §7–8).
//
// The evaluation matrix has one row per evaluation point of the lifelong run and one column per
// task of the curriculum; each entry is the mean greedy return of that task at that point. The
// mask-lrl protocol evaluates every task every `eval_interval` training iterations; a task is
// trained for `iterations_per_task` iterations, so each task's training window holds
// P = iterations_per_task / eval_interval consecutive rows (CT-graph: 200 / 10 = 20) and the
// matrix has num_tasks · P rows. Row r belongs to the window of task floor(r / P).
//
// Total evaluation (the "Total Eval" column): the area under the lifelong evaluation curve, i.e.
// the sum over rows of the row sum. Its attainable maximum for returns in [0, 1] is reached by a
// learner that solves a task from the first point of its window on and never forgets, while the
// tasks not yet trained score 0 (the CT-graph tasks are mutually exclusive goals, so an untrained
// task cannot be solved by a policy for another one): window k contributes P · (k + 1), giving
// P · N(N + 1)/2 — CT8: 20 · 36 = 720, CT12: 20 · 78 = 1560, the maxima the best methods of
// Tables 5.1 (717.3) and 5.2 (1557.3) approach. (The sum could only exceed that by solving tasks
// before training on them.)
//
// Forward transfer (Continual World's formulation, Wołczyk et al. 2021, used by the thesis):
//   AUC_i   = mean of column i over the rows of task i's own training window,
//   AUC_i^b = mean of the single-task expert's evaluation curve on task i (its P points),
//   FT_i    = (AUC_i − AUC_i^b) / (1 − AUC_i^b),   FT = mean_i FT_i.
// Returns are divided by `max_return` first, so the formula sees values in [0, 1].
// Forgetting (Continual World): F_i = p_i(end of task i's window) − p_i(end of the run), where p
// is the (normalised) evaluation value; the last task's forgetting is 0 by construction.
#ifndef NEUROMOD_METRICS_LIFELONG_METRICS_H_
#define NEUROMOD_METRICS_LIFELONG_METRICS_H_

#include <optional>
#include <span>
#include <vector>

namespace neuromod::metrics {

// Rows = evaluation points in time order, columns = tasks; all rows have the same length.
using EvalMatrix = std::vector<std::vector<double>>;

// Half-open row range [begin, end) of the evaluation matrix.
struct RowRange {
  int begin = 0;
  int end = 0;
};

// Number of evaluation rows in one task's training window: iterations_per_task / eval_interval
// (UsageError unless both are positive and the interval divides the iterations).
int PointsPerTask(int iterations_per_task, int eval_interval);

// Rows of task `task`'s training window: [task · P, (task + 1) · P).
RowRange TrainingWindow(int task, int points_per_task);

// Sum over all rows of the row sums (AUC of the lifelong evaluation curve). Throws UsageError if
// the matrix is empty or ragged.
double TotalEvaluation(const EvalMatrix& eval);

// The per-row sums (the lifelong evaluation curve, "ICR" in mask-lrl).
std::vector<double> EvaluationCurve(const EvalMatrix& eval);

// max_return · P · N(N + 1) / 2: the total evaluation of a learner that solves each task from the
// start of its window on and never forgets (see the header comment). CT8: (8, 20) → 720.
double TotalEvaluationMaximum(int num_tasks, int points_per_task, double max_return = 1.0);

// Column `task` over the rows of its training window (its "training curve" in the lifelong run).
// Throws UsageError if the matrix has fewer rows than the window needs.
std::vector<double> TaskTrainingCurve(const EvalMatrix& eval, int task, int points_per_task);

// FT_i from the two window means (already normalised to [0, 1]). When the expert is perfect
// (1 − AUC^b ≤ 1e-9) the normalisation is undefined; FT_i is then defined as the raw difference
// AUC_i − AUC^b: 0 if the lifelong learner is perfect too, negative (down to −1) if it is worse.
double ForwardTransfer(double auc, double auc_expert);

struct ForwardTransferResult {
  // Per task: FT_i, or nullopt where no expert curve is available.
  std::vector<std::optional<double>> per_task;
  // Mean over the tasks that have a value; nullopt if none has.
  std::optional<double> mean;
  // The window means used (normalised): AUC_i for every task, AUC_i^b where available.
  std::vector<double> auc;
  std::vector<std::optional<double>> auc_expert;
};

// FT is defined for returns in [0, max_return] (the thesis's success rates and CT-graph/MiniGrid
// returns): where a task's AUC_i or AUC_i^b lies outside [0, 1] after the division (unbounded
// returns such as Half-Cheetah's, negative with the control cost), 1 − AUC^b is no headroom and
// FT_i is nullopt, as are the means over no task.
//
// Forward transfer of every task. `expert_curves[i]` is the single-task expert's evaluation curve
// on task i (its own evaluation points, normally P of them; their mean is AUC_i^b), or nullopt.
// expert_curves.size() must equal the number of columns.
ForwardTransferResult ComputeForwardTransfer(
    const EvalMatrix& eval, int points_per_task,
    const std::vector<std::optional<std::vector<double>>>& expert_curves, double max_return = 1.0);

// Forward transfer from training curves — the thesis's wording (§5.5: "the normalized difference
// between the AUC of the training plot for the lifelong learning agent and the AUC for the
// reference single task expert"). `curves[i]` / `expert_curves[i]`: task i's per-iteration mean
// training returns during its window, NaN where no episode ended in an iteration (skipped).
// AUC_i is the mean of the finite values / max_return; FT_i = ForwardTransfer(AUC_i, AUC_i^b);
// nullopt where either curve has no finite value or the expert curve is missing.
ForwardTransferResult ComputeTrainingForwardTransfer(
    const std::vector<std::vector<double>>& curves,
    const std::vector<std::optional<std::vector<double>>>& expert_curves, double max_return = 1.0);

// Forgetting per task: (eval[end of window i − 1][i] − eval[last row][i]) / max_return.
std::vector<double> Forgetting(const EvalMatrix& eval, int points_per_task,
                               double max_return = 1.0);

// The last row: each task's performance at the end of the run.
std::vector<double> FinalPerformance(const EvalMatrix& eval);

}  // namespace neuromod::metrics

#endif  // NEUROMOD_METRICS_LIFELONG_METRICS_H_
