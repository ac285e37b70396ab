#include "neuromod/metrics/lifelong_metrics.h"

#include <cmath>

#include "neuromod/core/error.h"

namespace neuromod::metrics {
namespace {

// Throws unless the matrix is non-empty and rectangular; returns the number of columns.
int CheckMatrix(const EvalMatrix& eval) {
  if (eval.empty() || eval.front().empty()) {
    throw UsageError("evaluation matrix is empty (need at least one row and one task column)");
  }
  const size_t columns = eval.front().size();
  for (size_t r = 0; r < eval.size(); ++r) {
    if (eval[r].size() != columns) {
      throw UsageError(internal::Concat("evaluation matrix row ", r, " has ", eval[r].size(),
                                        " columns, row 0 has ", columns));
    }
  }
  return static_cast<int>(columns);
}

void CheckPoints(int points_per_task) {
  if (points_per_task < 1) {
    throw UsageError(internal::Concat("points_per_task=", points_per_task, " must be positive"));
  }
}

void CheckMaxReturn(double max_return) {
  if (!(max_return > 0.0)) {
    throw UsageError(internal::Concat("max_return=", max_return, " must be positive"));
  }
}

// Throws unless the matrix holds task `task`'s whole window.
RowRange CheckedWindow(const EvalMatrix& eval, int task, int points_per_task) {
  const RowRange window = TrainingWindow(task, points_per_task);
  if (static_cast<int>(eval.size()) < window.end) {
    throw UsageError(internal::Concat("evaluation matrix has ", eval.size(), " rows; task ", task,
                                      "'s training window needs rows ", window.begin, "..",
                                      window.end - 1, " (", points_per_task, " per task)"));
  }
  return window;
}

}  // namespace

int PointsPerTask(int iterations_per_task, int eval_interval) {
  if (iterations_per_task < 1 || eval_interval < 1 || iterations_per_task % eval_interval != 0) {
    throw UsageError(internal::Concat("iterations per task (", iterations_per_task,
                                      ") must be a positive multiple of the evaluation interval (",
                                      eval_interval, ")"));
  }
  return iterations_per_task / eval_interval;
}

RowRange TrainingWindow(int task, int points_per_task) {
  CheckPoints(points_per_task);
  if (task < 0) throw UsageError(internal::Concat("task index ", task, " is negative"));
  return {task * points_per_task, (task + 1) * points_per_task};
}

std::vector<double> EvaluationCurve(const EvalMatrix& eval) {
  CheckMatrix(eval);
  std::vector<double> curve;
  curve.reserve(eval.size());
  for (const auto& row : eval) {
    double sum = 0.0;
    for (double v : row) sum += v;
    curve.push_back(sum);
  }
  return curve;
}

double TotalEvaluation(const EvalMatrix& eval) {
  double total = 0.0;
  for (double row_sum : EvaluationCurve(eval)) total += row_sum;
  return total;
}

double TotalEvaluationMaximum(int num_tasks, int points_per_task, double max_return) {
  CheckPoints(points_per_task);
  if (num_tasks < 1) throw UsageError(internal::Concat("num_tasks=", num_tasks, " must be >= 1"));
  return max_return * points_per_task * (static_cast<double>(num_tasks) * (num_tasks + 1) / 2.0);
}

std::vector<double> TaskTrainingCurve(const EvalMatrix& eval, int task, int points_per_task) {
  const int columns = CheckMatrix(eval);
  if (task < 0 || task >= columns) {
    throw UsageError(internal::Concat("task ", task, " is out of range [0, ", columns, ")"));
  }
  const RowRange window = CheckedWindow(eval, task, points_per_task);
  std::vector<double> curve;
  for (int r = window.begin; r < window.end; ++r) curve.push_back(eval[r][task]);
  return curve;
}

double ForwardTransfer(double auc, double auc_expert) {
  const double headroom = 1.0 - auc_expert;
  if (headroom <= 1e-9) return auc - auc_expert;
  return (auc - auc_expert) / headroom;
}

namespace {
// An AUC the normalisation 1 − AUC^b applies to: returns / max_return in [0, 1].
bool Normalised(double auc) { return auc >= -1e-9 && auc <= 1.0 + 1e-9; }
}  // namespace

ForwardTransferResult ComputeForwardTransfer(
    const EvalMatrix& eval, int points_per_task,
    const std::vector<std::optional<std::vector<double>>>& expert_curves, double max_return) {
  const int columns = CheckMatrix(eval);
  CheckMaxReturn(max_return);
  if (static_cast<int>(expert_curves.size()) != columns) {
    throw UsageError(internal::Concat("got ", expert_curves.size(),
                                      " single-task expert curves for ", columns, " tasks"));
  }
  ForwardTransferResult result;
  double sum = 0.0;
  int count = 0;
  for (int task = 0; task < columns; ++task) {
    const std::vector<double> curve = TaskTrainingCurve(eval, task, points_per_task);
    double auc = 0.0;
    for (double v : curve) auc += v / max_return;
    auc /= static_cast<double>(curve.size());
    result.auc.push_back(auc);
    const auto& expert = expert_curves[task];
    if (!expert.has_value()) {
      result.auc_expert.push_back(std::nullopt);
      result.per_task.push_back(std::nullopt);
      continue;
    }
    if (expert->empty()) {
      throw UsageError(internal::Concat("single-task expert curve for task ", task, " is empty"));
    }
    double auc_b = 0.0;
    for (double v : *expert) auc_b += v / max_return;
    auc_b /= static_cast<double>(expert->size());
    result.auc_expert.push_back(auc_b);
    if (!Normalised(auc) || !Normalised(auc_b)) {
      result.per_task.push_back(std::nullopt);
      continue;
    }
    const double ft = ForwardTransfer(auc, auc_b);
    result.per_task.push_back(ft);
    sum += ft;
    ++count;
  }
  if (count > 0) result.mean = sum / count;
  return result;
}

namespace {
// Mean of the finite values / max_return; nullopt if there is none.
std::optional<double> FiniteMean(const std::vector<double>& values, double max_return) {
  double sum = 0.0;
  int count = 0;
  for (double v : values) {
    if (!std::isfinite(v)) continue;
    sum += v / max_return;
    ++count;
  }
  if (count == 0) return std::nullopt;
  return sum / count;
}
}  // namespace

ForwardTransferResult ComputeTrainingForwardTransfer(
    const std::vector<std::vector<double>>& curves,
    const std::vector<std::optional<std::vector<double>>>& expert_curves, double max_return) {
  CheckMaxReturn(max_return);
  if (expert_curves.size() != curves.size()) {
    throw UsageError(internal::Concat("got ", expert_curves.size(),
                                      " single-task expert curves for ", curves.size(), " tasks"));
  }
  ForwardTransferResult result;
  double sum = 0.0;
  int count = 0;
  for (size_t task = 0; task < curves.size(); ++task) {
    const std::optional<double> auc = FiniteMean(curves[task], max_return);
    result.auc.push_back(auc.value_or(std::nan("")));
    const std::optional<double> auc_b =
        expert_curves[task] ? FiniteMean(*expert_curves[task], max_return) : std::nullopt;
    result.auc_expert.push_back(auc_b);
    if (!auc || !auc_b || !Normalised(*auc) || !Normalised(*auc_b)) {
      result.per_task.push_back(std::nullopt);
      continue;
    }
    const double ft = ForwardTransfer(*auc, *auc_b);
    result.per_task.push_back(ft);
    sum += ft;
    ++count;
  }
  if (count > 0) result.mean = sum / count;
  return result;
}

std::vector<double> Forgetting(const EvalMatrix& eval, int points_per_task, double max_return) {
  const int columns = CheckMatrix(eval);
  CheckMaxReturn(max_return);
  std::vector<double> forgetting;
  const std::vector<double>& last = eval.back();
  for (int task = 0; task < columns; ++task) {
    const RowRange window = CheckedWindow(eval, task, points_per_task);
    forgetting.push_back((eval[window.end - 1][task] - last[task]) / max_return);
  }
  return forgetting;
}

std::vector<double> FinalPerformance(const EvalMatrix& eval) {
  CheckMatrix(eval);
  return eval.back();
}

}  // namespace neuromod::metrics
