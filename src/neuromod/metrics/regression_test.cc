#include "neuromod/metrics/regression.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "neuromod/core/error.h"
#include "neuromod/core/rng.h"

namespace neuromod::metrics {
namespace {
namespace regression_test {

// Leave-one-out by refitting: simple regression on the other n − 1 points (slope = cov / var).
double BruteForceLoo1D(const std::vector<double>& x, const std::vector<double>& y) {
  const size_t n = x.size();
  double y_mean = 0.0;
  for (double v : y) y_mean += v / static_cast<double>(n);
  double press = 0.0, total = 0.0;
  for (size_t k = 0; k < n; ++k) {
    double mx = 0.0, my = 0.0;
    for (size_t i = 0; i < n; ++i) {
      if (i != k) mx += x[i], my += y[i];
    }
    mx /= static_cast<double>(n - 1);
    my /= static_cast<double>(n - 1);
    double sxy = 0.0, sxx = 0.0;
    for (size_t i = 0; i < n; ++i) {
      if (i == k) continue;
      sxy += (x[i] - mx) * (y[i] - my);
      sxx += (x[i] - mx) * (x[i] - mx);
    }
    const double e = y[k] - (my + sxy / sxx * (x[k] - mx));
    press += e * e;
    total += (y[k] - y_mean) * (y[k] - y_mean);
  }
  return 1.0 - press / total;
}

TEST(RegressionTest, HandComputedFourPoints) {
  // x = 0, 1, 2, 3; y = 0, 1, 2, 4. Leaving out each point and refitting the line on the other
  // three predicts y = −2/3, 8/7, 18/7 and 3 (e.g. without x = 0: slope 3/2 through (2, 7/3));
  // residuals 2/3, −1/7, −4/7, 1 → PRESS 790/441; Σ(y − ȳ)² = 35/4 with ȳ = 7/4;
  // R² = 1 − (790/441) / (35/4) = 2455/3087.
  const std::vector<std::vector<double>> x = {{0}, {1}, {2}, {3}};
  const std::vector<double> y = {0, 1, 2, 4};
  EXPECT_NEAR(LeaveOneOutR2(x, y), 2455.0 / 3087.0, 1e-12);
}

TEST(RegressionTest, EqualsRefittingOnRandomData) {
  Rng rng(7);
  std::vector<double> xs, ys;
  std::vector<std::vector<double>> x;
  for (int i = 0; i < 25; ++i) {
    xs.push_back(rng.Uniform());
    ys.push_back(2.0 * xs.back() + 0.3 * rng.Normal());
    x.push_back({xs.back()});
  }
  EXPECT_NEAR(LeaveOneOutR2(x, ys), BruteForceLoo1D(xs, ys), 1e-10);
}

TEST(RegressionTest, PerfectAndUnrelatedFeatures) {
  Rng rng(3);
  std::vector<std::vector<double>> x, noise;
  std::vector<double> y;
  for (int i = 0; i < 40; ++i) {
    const double a = rng.Normal(), b = rng.Normal();
    x.push_back({a, b, rng.Normal()});
    y.push_back(1.0 + 3.0 * a - 2.0 * b);
    noise.push_back({rng.Normal(), rng.Normal(), rng.Normal(), rng.Normal(), rng.Normal()});
  }
  EXPECT_NEAR(LeaveOneOutR2(x, y), 1.0, 1e-9);
  // Five random features over 40 samples: in-sample R² would be ≈ 0.13; out of sample ≤ ~0.
  EXPECT_LT(LeaveOneOutR2(noise, y), 0.15);
}

TEST(RegressionTest, UndefinedCasesAreNaN) {
  const std::vector<double> y = {1, 2, 3, 4, 5};
  EXPECT_TRUE(std::isnan(LeaveOneOutR2({{1}, {1}, {1}, {1}, {1}}, y)));  // constant feature
  EXPECT_TRUE(std::isnan(LeaveOneOutR2({{1}, {2}, {3}, {4}, {5}}, {2, 2, 2, 2, 2})));
  EXPECT_TRUE(std::isnan(LeaveOneOutR2({{1, 2}, {2, 4}, {3, 6}, {4, 8}, {5, 10}}, y)));
  EXPECT_TRUE(std::isnan(LeaveOneOutR2({{1}, {2}, {3}}, {1, 2, 4})));  // n < p + 2
  EXPECT_THROW(LeaveOneOutR2({{1}, {2, 3}, {3}, {4}, {5}}, y), UsageError);
  EXPECT_THROW(LeaveOneOutR2({{1}, {2}}, y), UsageError);
}

}  // namespace regression_test
}  // namespace
}  // namespace neuromod::metrics
