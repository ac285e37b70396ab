#include "neuromod/metrics/statistics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "neuromod/core/error.h"
#include "neuromod/core/rng.h"

namespace neuromod::metrics {
namespace {
namespace statistics_test {

TEST(StatisticsTest, MeanAndSampleStd) {
  const std::vector<double> v = {2, 4, 4, 4, 5, 5, 7, 9};
  EXPECT_DOUBLE_EQ(Mean(v), 5.0);
  // Sum of squared deviations is 32; 32 / 7.
  EXPECT_DOUBLE_EQ(SampleStd(v), std::sqrt(32.0 / 7.0));
  const std::vector<double> one = {3.5};
  EXPECT_DOUBLE_EQ(Mean(one), 3.5);
  EXPECT_TRUE(std::isnan(SampleStd(one)));
  EXPECT_THROW(Mean(std::vector<double>{}), UsageError);
}

TEST(StatisticsTest, IncompleteBetaClosedForms) {
  // I_x(2, 3) = sum_{j=2..4} C(4, j) x^j (1 - x)^(4 - j) = 0.3456 + 0.1536 + 0.0256 at x = 0.4.
  EXPECT_NEAR(RegularizedIncompleteBeta(2, 3, 0.4), 0.5248, 1e-14);
  // I_x(1/2, 1/2) = (2 / pi) asin(sqrt(x)).
  EXPECT_NEAR(RegularizedIncompleteBeta(0.5, 0.5, 0.3), 2.0 / M_PI * std::asin(std::sqrt(0.3)),
              1e-14);
  // I_x(a, 1) = x^a.
  EXPECT_NEAR(RegularizedIncompleteBeta(3.7, 1.0, 0.62), std::pow(0.62, 3.7), 1e-14);
  // Large parameters, near the mean (reference value from a 30-digit evaluation).
  EXPECT_NEAR(RegularizedIncompleteBeta(200, 300, 0.41), 0.677628164772178948, 1e-11);
  EXPECT_DOUBLE_EQ(RegularizedIncompleteBeta(2, 3, 0.0), 0.0);
  EXPECT_DOUBLE_EQ(RegularizedIncompleteBeta(2, 3, 1.0), 1.0);
  EXPECT_THROW(RegularizedIncompleteBeta(0, 3, 0.5), UsageError);
  EXPECT_THROW(RegularizedIncompleteBeta(1, 3, 1.5), UsageError);
}

TEST(StatisticsTest, StudentTCdf) {
  // df = 1 is the Cauchy distribution: F(t) = 1/2 + atan(t) / pi.
  EXPECT_NEAR(StudentTCdf(2.0, 1.0), 0.5 + std::atan(2.0) / M_PI, 1e-14);
  // df = 2: F(t) = 1/2 + t / (2 sqrt(2 + t^2)).
  EXPECT_NEAR(StudentTCdf(-1.3, 2.0), 0.5 - 1.3 / (2.0 * std::sqrt(2.0 + 1.69)), 1e-14);
  // df = 4: F(t) = 1/2 + (3/8) u (1 - u^2/3) with u = t / sqrt(4 + t^2); at t = -1.5, u = -1.5/2.5.
  EXPECT_NEAR(StudentTCdf(-1.5, 4.0), 0.104, 1e-14);
  EXPECT_DOUBLE_EQ(StudentTCdf(0.0, 7.0), 0.5);
  // Non-integer df (reference from a 30-digit evaluation).
  EXPECT_NEAR(StudentTCdf(2.0, 7.3), 0.958029480332948394, 1e-13);
}

TEST(StatisticsTest, StudentTQuantileTextbookValues) {
  EXPECT_NEAR(StudentTQuantile(0.975, 1), 12.706205, 5e-7);
  EXPECT_NEAR(StudentTQuantile(0.975, 2), 4.302653, 5e-7);
  EXPECT_NEAR(StudentTQuantile(0.975, 3), 3.182446, 5e-7);
  EXPECT_NEAR(StudentTQuantile(0.975, 23), 2.068658, 5e-7);
  EXPECT_NEAR(StudentTQuantile(0.995, 10), 3.169273, 5e-7);
  // Closed forms: df = 1 gives tan(pi (p - 1/2)); df = 2 gives (2p - 1) sqrt(2 / (4 p (1 - p))).
  EXPECT_NEAR(StudentTQuantile(0.975, 1), std::tan(M_PI * 0.475), 1e-9);
  EXPECT_NEAR(StudentTQuantile(0.975, 2), 0.95 * std::sqrt(2.0 / (4 * 0.975 * 0.025)), 1e-12);
  // Large df tends to the normal quantile 1.959964.
  EXPECT_NEAR(StudentTQuantile(0.975, 1e6), 1.959966357, 1e-8);
  // Fractional df, heavy tail.
  EXPECT_NEAR(StudentTQuantile(0.9, 0.5), 10.27032441, 1e-7);
  EXPECT_NEAR(StudentTQuantile(0.95, 5.5), 1.975279704, 1e-8);
  // Symmetry and the median.
  EXPECT_NEAR(StudentTQuantile(0.025, 2), -4.302653, 5e-7);
  EXPECT_DOUBLE_EQ(StudentTQuantile(0.5, 3), 0.0);
  // Round trip.
  EXPECT_NEAR(StudentTCdf(StudentTQuantile(0.8123, 3.3), 3.3), 0.8123, 1e-13);
  EXPECT_THROW(StudentTQuantile(1.0, 2), UsageError);
  EXPECT_THROW(StudentTQuantile(0.5, 0), UsageError);
}

TEST(StatisticsTest, MeanCI95UsesTWithNMinusOneDf) {
  // Values 1, 2, 3: mean 2, s = 1, half-width = t_{0.975,2} / sqrt(3) = 4.302653 / 1.732051.
  const std::vector<double> v = {1, 2, 3};
  const MeanInterval ci = MeanCI95(v);
  EXPECT_DOUBLE_EQ(ci.mean, 2.0);
  EXPECT_NEAR(ci.half_width, 2.484138, 1e-6);
  // Two values 10, 14: s = 2 sqrt(2), half-width = 12.706205 * 2 sqrt(2) / sqrt(2) = 25.41241.
  const MeanInterval ci2 = MeanCI95(std::vector<double>{10, 14});
  EXPECT_DOUBLE_EQ(ci2.mean, 12.0);
  EXPECT_NEAR(ci2.half_width, 25.412409, 1e-5);
  // 90% level: t_{0.95,2} = 2.919986.
  EXPECT_NEAR(MeanConfidenceInterval(v, 0.90).half_width, 2.919986 / std::sqrt(3.0), 1e-6);
  // One value: the spread is unknown.
  const MeanInterval single = MeanCI95(std::vector<double>{5.0});
  EXPECT_DOUBLE_EQ(single.mean, 5.0);
  EXPECT_TRUE(std::isnan(single.half_width));
  EXPECT_THROW(MeanConfidenceInterval(v, 1.0), UsageError);
}

TEST(StatisticsTest, PointwiseMeanCI) {
  // Point 0: {1, 2, 3} -> 2 ± 2.484138; point 1: {4, 4, 4} -> 4 ± 0.
  const CurveBand band = PointwiseMeanCI({{1, 4}, {2, 4}, {3, 4}});
  ASSERT_EQ(band.mean.size(), 2u);
  EXPECT_DOUBLE_EQ(band.mean[0], 2.0);
  EXPECT_NEAR(band.lo[0], 2.0 - 2.484138, 1e-6);
  EXPECT_NEAR(band.hi[0], 2.0 + 2.484138, 1e-6);
  EXPECT_DOUBLE_EQ(band.lo[1], 4.0);
  EXPECT_DOUBLE_EQ(band.hi[1], 4.0);
  // A single curve has a zero-width band.
  const CurveBand single = PointwiseMeanCI({{1.5, 2.5}});
  EXPECT_DOUBLE_EQ(single.lo[1], 2.5);
  EXPECT_DOUBLE_EQ(single.hi[1], 2.5);
  EXPECT_THROW(PointwiseMeanCI({{1, 2}, {1}}), UsageError);
  EXPECT_THROW(PointwiseMeanCI({}), UsageError);
}

TEST(StatisticsTest, WelchTestHandComputedExample) {
  // x = 1, 2, 3, 4: mean 2.5, s^2 = 5/3, s^2/n = 5/12.
  // y = 2, 4, 6, 8, 10: mean 6, s^2 = 10, s^2/n = 2.
  // t = -3.5 / sqrt(29/12) = -2.251436; df = (29/12)^2 / ((5/12)^2/3 + 2^2/4) = 5.520788.
  const std::vector<double> x = {1, 2, 3, 4};
  const std::vector<double> y = {2, 4, 6, 8, 10};
  const WelchResult r = WelchTTest(x, y);
  EXPECT_NEAR(r.t, -2.2514363231593691, 1e-12);
  EXPECT_NEAR(r.df, 5.5207877461706784, 1e-12);
  EXPECT_NEAR(r.p_value, 0.069133593192392413, 1e-12);
  // Symmetric in the order of the samples except for the sign of t.
  const WelchResult swapped = WelchTTest(y, x);
  EXPECT_NEAR(swapped.t, -r.t, 1e-12);
  EXPECT_NEAR(swapped.p_value, r.p_value, 1e-12);
}

TEST(StatisticsTest, WelchReproducesThesisTable57Magnitude) {
  // Thesis Table 5.1 (CT8): Mask_LC 699.33 ± 9.40, PPO 151.00 ± 8.61, 3 seeds each. Samples with
  // those means and standard deviations (s = hw sqrt(3) / t_{0.975,2}) give the p-value of
  // Table 5.7, 5.82e-9 (5.80e-9 from the rounded table entries).
  const double t2 = StudentTQuantile(0.975, 2);
  auto sample = [](double mean, double sd) {
    // Three values with the given mean and sample standard deviation: mean + sd * {-1, 0, 1}.
    return std::vector<double>{mean - sd, mean, mean + sd};
  };
  const auto lc = sample(699.33, 9.40 * std::sqrt(3.0) / t2);
  const auto ppo = sample(151.00, 8.61 * std::sqrt(3.0) / t2);
  const WelchResult r = WelchTTest(lc, ppo);
  EXPECT_NEAR(r.df, 3.96957, 1e-4);
  EXPECT_NEAR(r.p_value, 5.79877e-9, 1e-13);
}

TEST(StatisticsTest, WelchDegenerateCases) {
  const std::vector<double> a = {1, 1, 1};
  const std::vector<double> b = {2, 2};
  EXPECT_DOUBLE_EQ(WelchTTest(a, a).p_value, 1.0);
  EXPECT_DOUBLE_EQ(WelchTTest(a, b).p_value, 0.0);
  EXPECT_THROW(WelchTTest(a, std::vector<double>{1.0}), UsageError);
  // A NaN in the data gives a NaN p-value, not a spurious 1.
  const std::vector<double> with_nan = {1.0, std::nan(""), 2.0};
  EXPECT_TRUE(std::isnan(WelchTTest(with_nan, b).p_value));
}

TEST(StatisticsTest, SortedQuantileInterpolates) {
  const std::vector<double> s = {1, 2, 4, 8};
  EXPECT_DOUBLE_EQ(SortedQuantile(s, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(SortedQuantile(s, 1.0), 8.0);
  EXPECT_DOUBLE_EQ(SortedQuantile(s, 0.5), 3.0);    // position 1.5
  EXPECT_DOUBLE_EQ(SortedQuantile(s, 0.25), 1.75);  // position 0.75
}

TEST(StatisticsTest, BootstrapIsDeterministicForASeed) {
  const std::vector<double> x = {699, 705, 694, 710, 690, 702};
  const std::vector<double> y = {151, 147, 155, 160, 140};
  Rng rng1(42), rng2(42), rng3(43);
  const BootstrapInterval a = BootstrapMeanDifference(x, y, rng1);
  const BootstrapInterval b = BootstrapMeanDifference(x, y, rng2);
  const BootstrapInterval c = BootstrapMeanDifference(x, y, rng3);
  EXPECT_NEAR(a.estimate, 700.0 - 150.6, 1e-12);
  EXPECT_EQ(a.lo, b.lo);
  EXPECT_EQ(a.hi, b.hi);
  EXPECT_TRUE(a.lo != c.lo || a.hi != c.hi);
  // The bootstrap difference of means is bounded by the extreme resamples: min(x) - max(y) = 530
  // and max(x) - min(y) = 570; the 95% interval lies inside and contains the estimate.
  EXPECT_GE(a.lo, 530.0);
  EXPECT_LE(a.hi, 570.0);
  EXPECT_LT(a.lo, a.estimate);
  EXPECT_GT(a.hi, a.estimate);
}

TEST(StatisticsTest, BootstrapIdenticalConstantSamplesGiveZeroWidth) {
  const std::vector<double> x = {3, 3, 3};
  const std::vector<double> y = {1, 1};
  Rng rng(7);
  const BootstrapInterval r = BootstrapMeanDifference(x, y, rng, {.resamples = 100, .level = 0.9});
  EXPECT_DOUBLE_EQ(r.lo, 2.0);
  EXPECT_DOUBLE_EQ(r.hi, 2.0);
}

TEST(StatisticsTest, BootstrapSingleValueSamplesAreEnumerable) {
  // With one value per sample every resample is exactly the original difference.
  Rng rng(1);
  const BootstrapInterval r =
      BootstrapMeanDifference(std::vector<double>{5}, std::vector<double>{2}, rng);
  EXPECT_DOUBLE_EQ(r.lo, 3.0);
  EXPECT_DOUBLE_EQ(r.hi, 3.0);
}

TEST(StatisticsTest, BootstrapResampleDistributionMatchesBinomial) {
  // sample1 = {0, 1}, sample2 = {0}: each resampled mean is (number of ones drawn) / 2 with
  // probabilities 1/4, 1/2, 1/4 for 0, 0.5, 1. The 10% and 90% quantiles of 10,000 resamples are
  // therefore 0 and 1 (each tail holds about 25% of the draws), while the 40%-level interval
  // (quantiles 0.3 and 0.7, inside the middle half) is exactly [0.5, 0.5].
  const std::vector<double> x = {0, 1};
  const std::vector<double> y = {0};
  Rng rng(123);
  const BootstrapInterval wide = BootstrapMeanDifference(x, y, rng, {.level = 0.8});
  EXPECT_DOUBLE_EQ(wide.lo, 0.0);
  EXPECT_DOUBLE_EQ(wide.hi, 1.0);
  const BootstrapInterval narrow = BootstrapMeanDifference(x, y, rng, {.level = 0.4});
  EXPECT_DOUBLE_EQ(narrow.lo, 0.5);
  EXPECT_DOUBLE_EQ(narrow.hi, 0.5);
}

TEST(StatisticsTest, BootstrapCoverageSanity) {
  // Normal samples (n = 30 each) whose true difference of means is 1: the 90% percentile
  // interval should contain 1 in roughly 90% of 200 repetitions (it undercovers slightly for
  // small n; accept 80%..97%).
  Rng data_rng(2024);
  Rng boot_rng(99);
  int covered = 0;
  const int repetitions = 200;
  for (int r = 0; r < repetitions; ++r) {
    std::vector<double> x(30), y(30);
    for (double& v : x) v = 1.0 + data_rng.Normal();
    for (double& v : y) v = data_rng.Normal();
    const BootstrapInterval ci =
        BootstrapMeanDifference(x, y, boot_rng, {.resamples = 1000, .level = 0.9});
    if (ci.lo <= 1.0 && 1.0 <= ci.hi) ++covered;
    // The percentile interval's width is close to 2 * 1.645 * sqrt(2/30) = 0.85.
    EXPECT_GT(ci.hi - ci.lo, 0.5);
    EXPECT_LT(ci.hi - ci.lo, 1.3);
  }
  EXPECT_GE(covered, 160);
  EXPECT_LE(covered, 194);
}

TEST(StatisticsTest, BootstrapRejectsBadOptions) {
  Rng rng(0);
  const std::vector<double> x = {1, 2};
  EXPECT_THROW(BootstrapMeanDifference(x, std::vector<double>{}, rng), UsageError);
  EXPECT_THROW(BootstrapMeanDifference(x, x, rng, {.resamples = 0}), UsageError);
  EXPECT_THROW(BootstrapMeanDifference(x, x, rng, {.level = 0.0}), UsageError);
}

}  // namespace statistics_test
}  // namespace
}  // namespace neuromod::metrics
