#include "neuromod/metrics/lifelong_metrics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <vector>

#include "neuromod/core/error.h"

namespace neuromod::metrics {
namespace {
namespace lifelong_metrics_test {

// Three tasks, two evaluation points per task window (rows 0-1: task 0, 2-3: task 1, 4-5: task 2).
EvalMatrix Example() {
  return {
      {0.0, 0.0, 0.0},  // row sum 0
      {1.0, 0.0, 0.0},  // 1
      {1.0, 0.5, 0.0},  // 1.5
      {0.8, 1.0, 0.0},  // 1.8
      {0.6, 1.0, 0.5},  // 2.1
      {0.6, 0.9, 1.0},  // 2.5
  };
}

TEST(LifelongMetricsTest, PointsPerTaskFollowsTheProtocol) {
  EXPECT_EQ(PointsPerTask(200, 10), 20);  // CT-graph: 102,400 steps / 512 per iteration
  EXPECT_EQ(PointsPerTask(500, 20), 25);  // MG10
  EXPECT_THROW(PointsPerTask(200, 0), UsageError);
  EXPECT_THROW(PointsPerTask(205, 10), UsageError);
}

TEST(LifelongMetricsTest, TrainingWindows) {
  const RowRange w = TrainingWindow(3, 20);
  EXPECT_EQ(w.begin, 60);
  EXPECT_EQ(w.end, 80);
  EXPECT_THROW(TrainingWindow(0, 0), UsageError);
}

TEST(LifelongMetricsTest, TotalEvaluationIsTheSumOfRowSums) {
  const std::vector<double> curve = EvaluationCurve(Example());
  const std::vector<double> expected = {0.0, 1.0, 1.5, 1.8, 2.1, 2.5};
  ASSERT_EQ(curve.size(), expected.size());
  for (size_t i = 0; i < curve.size(); ++i) EXPECT_DOUBLE_EQ(curve[i], expected[i]);
  EXPECT_DOUBLE_EQ(TotalEvaluation(Example()), 8.9);
}

TEST(LifelongMetricsTest, TotalEvaluationMaximumMatchesThesis) {
  EXPECT_DOUBLE_EQ(TotalEvaluationMaximum(8, 20), 720.0);    // CT8
  EXPECT_DOUBLE_EQ(TotalEvaluationMaximum(12, 20), 1560.0);  // CT12
  EXPECT_DOUBLE_EQ(TotalEvaluationMaximum(3, 2), 12.0);
  // A perfect learner (solves each task from its window's first point, never forgets) attains it.
  const int n = 8;
  const int p = 20;
  EvalMatrix perfect(n * p, std::vector<double>(n, 0.0));
  for (int r = 0; r < n * p; ++r) {
    for (int t = 0; t <= r / p; ++t) perfect[r][t] = 1.0;
  }
  EXPECT_DOUBLE_EQ(TotalEvaluation(perfect), 720.0);
}

TEST(LifelongMetricsTest, TaskTrainingCurveIsTheColumnOverItsWindow) {
  const std::vector<double> curve = TaskTrainingCurve(Example(), 1, 2);
  ASSERT_EQ(curve.size(), 2u);
  EXPECT_DOUBLE_EQ(curve[0], 0.5);
  EXPECT_DOUBLE_EQ(curve[1], 1.0);
  EXPECT_THROW(TaskTrainingCurve(Example(), 3, 2), UsageError);
  EXPECT_THROW(TaskTrainingCurve(Example(), 2, 3), UsageError);  // needs rows 6..8
}

TEST(LifelongMetricsTest, ForwardTransferHandComputed) {
  // AUC_0 = (0 + 1)/2 = 0.5, expert {0, 0.5} -> 0.25: FT_0 = 0.25 / 0.75 = 1/3.
  // AUC_1 = (0.5 + 1)/2 = 0.75, expert {1, 1} -> 1 (perfect): FT_1 = 0.75 - 1 = -0.25.
  // Task 2 has no expert.
  const std::vector<std::optional<std::vector<double>>> experts = {
      std::vector<double>{0.0, 0.5}, std::vector<double>{1.0, 1.0}, std::nullopt};
  const ForwardTransferResult ft = ComputeForwardTransfer(Example(), 2, experts);
  ASSERT_EQ(ft.per_task.size(), 3u);
  ASSERT_TRUE(ft.per_task[0].has_value());
  EXPECT_DOUBLE_EQ(*ft.per_task[0], 1.0 / 3.0);
  ASSERT_TRUE(ft.per_task[1].has_value());
  EXPECT_DOUBLE_EQ(*ft.per_task[1], -0.25);
  EXPECT_FALSE(ft.per_task[2].has_value());
  ASSERT_TRUE(ft.mean.has_value());
  EXPECT_DOUBLE_EQ(*ft.mean, (1.0 / 3.0 - 0.25) / 2.0);
  EXPECT_DOUBLE_EQ(ft.auc[2], 0.75);
  EXPECT_DOUBLE_EQ(*ft.auc_expert[0], 0.25);
}

TEST(LifelongMetricsTest, TrainingCurveForwardTransferHandComputed) {
  const double nan = std::nan("");
  // Task 0: AUC = mean(0.2, 0.6) = 0.4 (the NaN iteration had no finished episode);
  // expert mean(0.0, 0.4, 0.2) = 0.2 → FT = (0.4 − 0.2) / 0.8 = 0.25.
  // Task 1: AUC 0.5, expert 1.0 (perfect) → raw difference −0.5. Task 2: no expert.
  const std::vector<std::vector<double>> curves = {{nan, 0.2, 0.6}, {0.5, 0.5}, {1.0}};
  const std::vector<std::optional<std::vector<double>>> experts = {
      std::vector<double>{0.0, 0.4, 0.2}, std::vector<double>{1.0, 1.0}, std::nullopt};
  const ForwardTransferResult ft = ComputeTrainingForwardTransfer(curves, experts);
  ASSERT_EQ(ft.per_task.size(), 3u);
  EXPECT_NEAR(*ft.per_task[0], 0.25, 1e-12);
  EXPECT_NEAR(*ft.per_task[1], -0.5, 1e-12);
  EXPECT_FALSE(ft.per_task[2].has_value());
  EXPECT_NEAR(*ft.mean, -0.125, 1e-12);
  // A curve without any finished episode has no FT; max_return rescales.
  const auto none = ComputeTrainingForwardTransfer({{nan, nan}}, {std::vector<double>{0.5}});
  EXPECT_FALSE(none.per_task[0].has_value());
  EXPECT_FALSE(none.mean.has_value());
  const auto scaled = ComputeTrainingForwardTransfer({{4.0}}, {std::vector<double>{2.0}}, 10.0);
  EXPECT_NEAR(*scaled.per_task[0], 0.25, 1e-12);  // (0.4 − 0.2) / 0.8
  EXPECT_THROW(ComputeTrainingForwardTransfer({{1.0}}, {}), UsageError);
}

TEST(LifelongMetricsTest, ForwardTransferFormula) {
  EXPECT_DOUBLE_EQ(ForwardTransfer(0.8, 0.6), 0.5);
  EXPECT_DOUBLE_EQ(ForwardTransfer(0.3, 0.6), -0.75);
  EXPECT_DOUBLE_EQ(ForwardTransfer(0.6, 0.6), 0.0);
  EXPECT_DOUBLE_EQ(ForwardTransfer(1.0, 1.0), 0.0);  // perfect expert, perfect learner
  EXPECT_DOUBLE_EQ(ForwardTransfer(0.4, 1.0), -0.6);
}

TEST(LifelongMetricsTest, ForwardTransferNormalisesByMaxReturn) {
  EvalMatrix scaled = Example();
  for (auto& row : scaled) {
    for (double& v : row) v *= 10.0;
  }
  const std::vector<std::optional<std::vector<double>>> experts = {
      std::vector<double>{0.0, 5.0}, std::nullopt, std::vector<double>{10.0, 5.0}};
  const ForwardTransferResult ft = ComputeForwardTransfer(scaled, 2, experts, 10.0);
  EXPECT_DOUBLE_EQ(*ft.per_task[0], 1.0 / 3.0);
  EXPECT_DOUBLE_EQ(*ft.per_task[2], 0.0);  // 0.75 against 0.75
  EXPECT_DOUBLE_EQ(*ft.mean, 1.0 / 6.0);
}

TEST(LifelongMetricsTest, ForwardTransferIsUndefinedOnUnnormalisedReturns) {
  // Half-Cheetah-like returns: task 0 negative (−40 against the expert's −30), task 1 above
  // max_return (80 against 60): 1 − AUC^b is no headroom, so neither task has an FT; task 2,
  // within [0, 1], keeps (0.6 − 0.2) / 0.8 = 0.5, and the mean is over it alone.
  const std::vector<std::vector<double>> curves = {{-40.0, -40.0}, {80.0}, {0.6}};
  const std::vector<std::optional<std::vector<double>>> experts = {
      std::vector<double>{-30.0}, std::vector<double>{60.0}, std::vector<double>{0.2}};
  const ForwardTransferResult ft = ComputeTrainingForwardTransfer(curves, experts);
  EXPECT_FALSE(ft.per_task[0].has_value());
  EXPECT_FALSE(ft.per_task[1].has_value());
  EXPECT_NEAR(*ft.per_task[2], 0.5, 1e-12);
  EXPECT_NEAR(*ft.mean, 0.5, 1e-12);
  EXPECT_NEAR(ft.auc[0], -40.0, 1e-12);  // the window means are still reported
  // Only an expert outside [0, 1] is enough; the evaluation-matrix form behaves the same.
  EXPECT_FALSE(
      ComputeTrainingForwardTransfer({{0.5}}, {std::vector<double>{-0.1}}).mean.has_value());
  const EvalMatrix negative = {{-1.0}, {-2.0}};
  EXPECT_FALSE(ComputeForwardTransfer(negative, 2, {std::vector<double>{-1.5}}).mean.has_value());
}

TEST(LifelongMetricsTest, ForwardTransferWithoutExperts) {
  const ForwardTransferResult ft =
      ComputeForwardTransfer(Example(), 2, {std::nullopt, std::nullopt, std::nullopt});
  EXPECT_FALSE(ft.mean.has_value());
  EXPECT_THROW(ComputeForwardTransfer(Example(), 2, {std::nullopt}), UsageError);
}

TEST(LifelongMetricsTest, ForgettingAndFinalPerformance) {
  // Task 0: 1.0 at the end of its window (row 1) -> 0.6 at the end: 0.4.
  // Task 1: 1.0 (row 3) -> 0.9: 0.1 (up to rounding of 1.0 - 0.9). Task 2: 0.
  const std::vector<double> f = Forgetting(Example(), 2);
  ASSERT_EQ(f.size(), 3u);
  EXPECT_DOUBLE_EQ(f[0], 0.4);
  EXPECT_NEAR(f[1], 0.1, 1e-15);
  EXPECT_DOUBLE_EQ(f[2], 0.0);
  const std::vector<double> last = FinalPerformance(Example());
  EXPECT_EQ(last, (std::vector<double>{0.6, 0.9, 1.0}));
}

TEST(LifelongMetricsTest, RejectsRaggedMatrix) {
  EvalMatrix ragged = Example();
  ragged[3].pop_back();
  EXPECT_THROW(TotalEvaluation(ragged), UsageError);
  EXPECT_THROW(TotalEvaluation(EvalMatrix{}), UsageError);
}

}  // namespace lifelong_metrics_test
}  // namespace
}  // namespace neuromod::metrics
