#include "neuromod/metrics/statistics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "neuromod/core/error.h"

namespace neuromod::metrics {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

void RequireNonEmpty(std::span<const double> values, const char* what) {
  if (values.empty()) throw UsageError(std::string(what) + ": the sample is empty");
}

void RequireLevel(double level, const char* what) {
  if (!(level > 0.0 && level < 1.0)) {
    throw UsageError(internal::Concat(what, ": confidence level ", level, " is outside (0, 1)"));
  }
}

// Continued fraction of I_x(a, b) (without its prefactor), evaluated by the modified Lentz
// method. Converges quickly for x < (a + 1) / (a + b + 2).
double BetaContinuedFraction(double a, double b, double x) {
  constexpr double kTiny = 1e-300;
  constexpr double kEps = 1e-16;
  constexpr int kMaxTerms = 10000;
  // The fraction is 1 / (1 + d1 / (1 + d2 / (1 + ...))): numerators 1, d1, d2, ..., all
  // denominators 1.
  double f = kTiny;
  double c = f;
  double d = 0.0;
  for (int j = 0; j <= 2 * kMaxTerms; ++j) {
    double numerator;
    if (j == 0) {
      numerator = 1.0;
    } else if (j % 2 == 1) {
      const double m = (j - 1) / 2;
      numerator = -(a + m) * (a + b + m) * x / ((a + 2 * m) * (a + 2 * m + 1));
    } else {
      const double m = j / 2;
      numerator = m * (b - m) * x / ((a + 2 * m - 1) * (a + 2 * m));
    }
    d = 1.0 + numerator * d;
    if (std::fabs(d) < kTiny) d = kTiny;
    c = 1.0 + numerator / c;
    if (std::fabs(c) < kTiny) c = kTiny;
    d = 1.0 / d;
    const double delta = c * d;
    f *= delta;
    if (std::fabs(delta - 1.0) < kEps) return f;
  }
  throw RuntimeFailure(internal::Concat(
      "incomplete beta continued fraction did not converge (a=", a, ", b=", b, ", x=", x, ")"));
}

// I_x(a, b) given both x and y = 1 − x (passed separately so that callers can avoid the
// cancellation in 1 − x).
double IncompleteBetaXY(double a, double b, double x, double y) {
  if (std::isnan(x) || std::isnan(y)) return kNaN;
  if (x <= 0.0) return 0.0;
  if (y <= 0.0) return 1.0;
  const double log_prefactor =
      a * std::log(x) + b * std::log(y) - (std::lgamma(a) + std::lgamma(b) - std::lgamma(a + b));
  if (x < (a + 1.0) / (a + b + 2.0)) {
    return std::exp(log_prefactor) * BetaContinuedFraction(a, b, x) / a;
  }
  return 1.0 - std::exp(log_prefactor) * BetaContinuedFraction(b, a, y) / b;
}

// P(T > |t|) · 2 for Student's t with df degrees of freedom: I_{df/(df+t²)}(df/2, 1/2).
double TwoSidedTail(double t, double df) {
  if (std::isinf(t)) return 0.0;
  const double t2 = t * t;
  const double denom = df + t2;
  return IncompleteBetaXY(0.5 * df, 0.5, df / denom, t2 / denom);
}

}  // namespace

double Mean(std::span<const double> values) {
  RequireNonEmpty(values, "Mean");
  double sum = 0.0;
  for (double v : values) sum += v;
  return sum / static_cast<double>(values.size());
}

double SampleStd(std::span<const double> values) {
  RequireNonEmpty(values, "SampleStd");
  if (values.size() == 1) return kNaN;
  const double mean = Mean(values);
  double ss = 0.0;
  for (double v : values) ss += (v - mean) * (v - mean);
  return std::sqrt(ss / static_cast<double>(values.size() - 1));
}

double RegularizedIncompleteBeta(double a, double b, double x) {
  if (!(a > 0.0) || !(b > 0.0)) {
    throw UsageError(
        internal::Concat("RegularizedIncompleteBeta: a=", a, " and b=", b, " must be positive"));
  }
  if (!(x >= 0.0 && x <= 1.0)) {
    throw UsageError(internal::Concat("RegularizedIncompleteBeta: x=", x, " is outside [0, 1]"));
  }
  return IncompleteBetaXY(a, b, x, 1.0 - x);
}

double StudentTCdf(double t, double df) {
  if (!(df > 0.0)) throw UsageError(internal::Concat("StudentTCdf: df=", df, " must be positive"));
  if (std::isnan(t)) return kNaN;
  const double half_tail = 0.5 * TwoSidedTail(t, df);
  return t >= 0.0 ? 1.0 - half_tail : half_tail;
}

double StudentTQuantile(double p, double df) {
  if (!(df > 0.0)) {
    throw UsageError(internal::Concat("StudentTQuantile: df=", df, " must be positive"));
  }
  if (!(p > 0.0 && p < 1.0)) {
    throw UsageError(internal::Concat("StudentTQuantile: p=", p, " is outside (0, 1)"));
  }
  if (p == 0.5) return 0.0;
  if (p < 0.5) return -StudentTQuantile(1.0 - p, df);
  // Find t > 0 with upper tail P(T > t) = 1 − p; the tail decreases monotonically in t.
  const double target = 1.0 - p;
  auto upper_tail = [df](double t) { return 0.5 * TwoSidedTail(t, df); };
  double lo = 0.0;
  double hi = 1.0;
  while (upper_tail(hi) > target) {
    lo = hi;
    hi *= 2.0;
    if (hi > 1e300) throw RuntimeFailure("StudentTQuantile: could not bracket the quantile");
  }
  // Bisection, stopped when the bracket cannot shrink any further in double precision.
  for (int i = 0; i < 2000; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (mid <= lo || mid >= hi) break;
    if (upper_tail(mid) > target) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  return 0.5 * (lo + hi);
}

MeanInterval MeanConfidenceInterval(std::span<const double> values, double level) {
  RequireNonEmpty(values, "MeanConfidenceInterval");
  RequireLevel(level, "MeanConfidenceInterval");
  MeanInterval result;
  result.mean = Mean(values);
  if (values.size() == 1) {
    result.half_width = kNaN;
    return result;
  }
  const double n = static_cast<double>(values.size());
  const double t = StudentTQuantile(0.5 * (1.0 + level), n - 1.0);
  result.half_width = t * SampleStd(values) / std::sqrt(n);
  return result;
}

CurveBand PointwiseMeanCI(const std::vector<std::vector<double>>& curves, double level) {
  if (curves.empty()) throw UsageError("PointwiseMeanCI: no curves");
  const size_t length = curves.front().size();
  for (size_t k = 0; k < curves.size(); ++k) {
    if (curves[k].size() != length) {
      throw UsageError(internal::Concat("PointwiseMeanCI: curve ", k, " has ", curves[k].size(),
                                        " points, curve 0 has ", length));
    }
  }
  CurveBand band;
  std::vector<double> column(curves.size());
  for (size_t i = 0; i < length; ++i) {
    for (size_t k = 0; k < curves.size(); ++k) column[k] = curves[k][i];
    const MeanInterval ci = MeanConfidenceInterval(column, level);
    const double hw = std::isnan(ci.half_width) ? 0.0 : ci.half_width;
    band.mean.push_back(ci.mean);
    band.lo.push_back(ci.mean - hw);
    band.hi.push_back(ci.mean + hw);
  }
  return band;
}

WelchResult WelchTTest(std::span<const double> sample1, std::span<const double> sample2) {
  if (sample1.size() < 2 || sample2.size() < 2) {
    throw UsageError(internal::Concat("WelchTTest: each sample needs at least 2 values (got ",
                                      sample1.size(), " and ", sample2.size(), ")"));
  }
  const double n1 = static_cast<double>(sample1.size());
  const double n2 = static_cast<double>(sample2.size());
  const double m1 = Mean(sample1);
  const double m2 = Mean(sample2);
  const double s1 = SampleStd(sample1);
  const double s2 = SampleStd(sample2);
  const double v1 = s1 * s1 / n1;
  const double v2 = s2 * s2 / n2;
  WelchResult result;
  const double se2 = v1 + v2;
  if (se2 == 0.0) {
    result.df = kNaN;
    if (m1 == m2) {
      result.t = 0.0;
      result.p_value = 1.0;
    } else {
      result.t = m1 > m2 ? std::numeric_limits<double>::infinity()
                         : -std::numeric_limits<double>::infinity();
      result.p_value = 0.0;
    }
    return result;
  }
  result.t = (m1 - m2) / std::sqrt(se2);
  result.df = se2 * se2 / (v1 * v1 / (n1 - 1.0) + v2 * v2 / (n2 - 1.0));
  const double p = TwoSidedTail(result.t, result.df);
  result.p_value = std::isnan(p) ? p : std::min(1.0, p);
  return result;
}

double SortedQuantile(std::span<const double> sorted, double q) {
  RequireNonEmpty(sorted, "SortedQuantile");
  if (!(q >= 0.0 && q <= 1.0)) {
    throw UsageError(internal::Concat("SortedQuantile: q=", q, " is outside [0, 1]"));
  }
  const double h = q * static_cast<double>(sorted.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(h));
  if (lo + 1 >= sorted.size()) return sorted.back();
  return sorted[lo] + (h - static_cast<double>(lo)) * (sorted[lo + 1] - sorted[lo]);
}

BootstrapInterval BootstrapMeanDifference(std::span<const double> sample1,
                                          std::span<const double> sample2, Rng& rng,
                                          const BootstrapOptions& options) {
  RequireNonEmpty(sample1, "BootstrapMeanDifference (sample 1)");
  RequireNonEmpty(sample2, "BootstrapMeanDifference (sample 2)");
  RequireLevel(options.level, "BootstrapMeanDifference");
  if (options.resamples < 1) {
    throw UsageError(internal::Concat("BootstrapMeanDifference: resamples=", options.resamples,
                                      " must be at least 1"));
  }
  auto resampled_mean = [&rng](std::span<const double> sample) {
    double sum = 0.0;
    for (size_t i = 0; i < sample.size(); ++i) sum += sample[rng.Below(sample.size())];
    return sum / static_cast<double>(sample.size());
  };
  std::vector<double> differences(static_cast<size_t>(options.resamples));
  for (double& difference : differences) {
    const double mean1 = resampled_mean(sample1);
    const double mean2 = resampled_mean(sample2);
    difference = mean1 - mean2;
  }
  std::sort(differences.begin(), differences.end());
  BootstrapInterval result;
  result.estimate = Mean(sample1) - Mean(sample2);
  result.lo = SortedQuantile(differences, 0.5 * (1.0 - options.level));
  result.hi = SortedQuantile(differences, 0.5 * (1.0 + options.level));
  return result;
}

}  // namespace neuromod::metrics
