// Summary statistics and significance tests for results over seeds.
//
// Thesis §5.5: every table reports mean ± 95% confidence interval over seeds (3 seeds for total
// evaluation; seeds × tasks samples for forward transfer), the half-width taken from Student's
// t-distribution with n − 1 degrees of freedom. Thesis §5.9.1: each method is compared with a
// reference method (Mask_LC) by a two-sided Welch t-test and by a percentile bootstrap confidence
// interval of the difference of means µ1 − µ2 with 10,000 resamples, at the 5% level.
//
// The t-distribution is computed from the regularised incomplete beta function (continued fraction
// evaluated by the modified Lentz method); quantiles are found by safeguarded root finding.
#ifndef NEUROMOD_METRICS_STATISTICS_H_
#define NEUROMOD_METRICS_STATISTICS_H_

#include <cstdint>
#include <span>
#include <vector>

#include "neuromod/core/rng.h"

namespace neuromod::metrics {

// Arithmetic mean. Throws UsageError on an empty sample.
double Mean(std::span<const double> values);

// Sample standard deviation (divisor n − 1). Returns NaN for n = 1 (undefined); throws UsageError
// on an empty sample.
double SampleStd(std::span<const double> values);

// Regularised incomplete beta function I_x(a, b) for a, b > 0 and x in [0, 1].
double RegularizedIncompleteBeta(double a, double b, double x);

// Cumulative distribution function of Student's t with `df` > 0 degrees of freedom (df need not
// be an integer; Welch's df usually is not).
double StudentTCdf(double t, double df);

// Quantile of Student's t: the t with StudentTCdf(t, df) = p, for p in (0, 1) and df > 0.
// E.g. StudentTQuantile(0.975, 2) = 4.302653.
double StudentTQuantile(double p, double df);

// Mean and half-width of its confidence interval: the interval is mean ± half_width.
struct MeanInterval {
  double mean = 0.0;
  double half_width = 0.0;
};

// Mean and two-sided t confidence interval at `level` (default 95%):
// half_width = t_{(1+level)/2, n−1} · s / √n. For n = 1 the half-width is NaN (no spread can be
// estimated from one sample); the table formatter prints such an entry without the "±" part.
// Throws UsageError on an empty sample or a level outside (0, 1).
MeanInterval MeanConfidenceInterval(std::span<const double> values, double level = 0.95);
inline MeanInterval MeanCI95(std::span<const double> values) {
  return MeanConfidenceInterval(values, 0.95);
}

// Pointwise mean and confidence band of several curves of equal length (e.g. one evaluation curve
// per seed, or one training curve per task × seed, as in the thesis's figures).
struct CurveBand {
  std::vector<double> mean;
  std::vector<double> lo;  // mean − half_width (= mean where the half-width is NaN, n = 1)
  std::vector<double> hi;  // mean + half_width
};

// Throws UsageError if there is no curve or the curves differ in length.
CurveBand PointwiseMeanCI(const std::vector<std::vector<double>>& curves, double level = 0.95);

// Welch's unequal-variance t-test of H0: µ1 = µ2.
struct WelchResult {
  double t = 0.0;        // (mean1 − mean2) / sqrt(s1²/n1 + s2²/n2)
  double df = 0.0;       // Welch–Satterthwaite degrees of freedom
  double p_value = 1.0;  // two-sided
};

// Two-sided Welch t-test. Both samples need at least 2 values (UsageError otherwise). If both
// samples have zero variance the statistic is undefined: the result is p = 1 when the means are
// equal and p = 0 otherwise (t = ±inf, df = NaN). NaN values in the data give a NaN p-value.
WelchResult WelchTTest(std::span<const double> sample1, std::span<const double> sample2);

// Percentile bootstrap confidence interval of mean(sample1) − mean(sample2).
struct BootstrapInterval {
  double estimate = 0.0;  // mean(sample1) − mean(sample2) on the original samples
  double lo = 0.0;
  double hi = 0.0;
};

struct BootstrapOptions {
  int resamples = 10000;
  double level = 0.95;
};

// Each resample draws n1 values from sample1 and n2 values from sample2 with replacement
// (independently), using `rng`, and records the difference of their means. The interval is the
// (1 − level)/2 and (1 + level)/2 quantiles of the recorded differences, with linear interpolation
// between order statistics (the "type 7" definition: position q·(R − 1) in the sorted list).
// Deterministic for a given Rng state. Throws UsageError on an empty sample, resamples < 1 or a
// level outside (0, 1).
BootstrapInterval BootstrapMeanDifference(std::span<const double> sample1,
                                          std::span<const double> sample2, Rng& rng,
                                          const BootstrapOptions& options = {});

// Linearly interpolated quantile ("type 7") of already sorted values, q in [0, 1].
double SortedQuantile(std::span<const double> sorted, double q);

}  // namespace neuromod::metrics

#endif  // NEUROMOD_METRICS_STATISTICS_H_
