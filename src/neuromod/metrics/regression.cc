#include "neuromod/metrics/regression.h"

#include <cmath>
#include <limits>

#include "neuromod/core/error.h"

namespace neuromod::metrics {

double LeaveOneOutR2(const std::vector<std::vector<double>>& x, const std::vector<double>& y) {
  const size_t n = y.size();
  if (x.size() != n) throw UsageError("LeaveOneOutR2: x and y have different numbers of samples");
  const size_t p = n == 0 ? 0 : x[0].size() + 1;  // with the intercept
  for (const auto& row : x) {
    if (row.size() + 1 != p) throw UsageError("LeaveOneOutR2: rows of x differ in length");
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (n < p + 2) return nan;
  // Standardise each feature (conditioning; the fit and the hat matrix are unchanged).
  std::vector<std::vector<double>> a(n, std::vector<double>(p, 1.0));
  for (size_t j = 1; j < p; ++j) {
    double mean = 0.0, ss = 0.0;
    for (size_t i = 0; i < n; ++i) mean += x[i][j - 1];
    mean /= static_cast<double>(n);
    for (size_t i = 0; i < n; ++i) ss += (x[i][j - 1] - mean) * (x[i][j - 1] - mean);
    const double scale = std::sqrt(ss / static_cast<double>(n));
    if (!(scale > 0.0) || !std::isfinite(scale)) return nan;
    for (size_t i = 0; i < n; ++i) a[i][j] = (x[i][j - 1] - mean) / scale;
  }
  // M = AᵀA and its inverse by Gauss–Jordan elimination with partial pivoting.
  std::vector<std::vector<double>> m(p, std::vector<double>(2 * p, 0.0));
  for (size_t r = 0; r < p; ++r) {
    for (size_t c = 0; c < p; ++c) {
      for (size_t i = 0; i < n; ++i) m[r][c] += a[i][r] * a[i][c];
    }
    m[r][p + r] = 1.0;
  }
  for (size_t c = 0; c < p; ++c) {
    size_t pivot = c;
    for (size_t r = c + 1; r < p; ++r) {
      if (std::abs(m[r][c]) > std::abs(m[pivot][c])) pivot = r;
    }
    if (std::abs(m[pivot][c]) < 1e-12 * static_cast<double>(n)) return nan;
    std::swap(m[c], m[pivot]);
    const double d = m[c][c];
    for (auto& v : m[c]) v /= d;
    for (size_t r = 0; r < p; ++r) {
      if (r == c || m[r][c] == 0.0) continue;
      const double f = m[r][c];
      for (size_t k = 0; k < 2 * p; ++k) m[r][k] -= f * m[c][k];
    }
  }
  // b = M⁻¹Aᵀy; residuals; leverages h_ii = a_iᵀ M⁻¹ a_i.
  std::vector<double> aty(p, 0.0);
  for (size_t i = 0; i < n; ++i) {
    for (size_t j = 0; j < p; ++j) aty[j] += a[i][j] * y[i];
  }
  std::vector<double> b(p, 0.0);
  for (size_t r = 0; r < p; ++r) {
    for (size_t c = 0; c < p; ++c) b[r] += m[r][p + c] * aty[c];
  }
  double y_mean = 0.0;
  for (double v : y) y_mean += v;
  y_mean /= static_cast<double>(n);
  double press = 0.0, total = 0.0;
  for (size_t i = 0; i < n; ++i) {
    double fit = 0.0, h = 0.0;
    for (size_t r = 0; r < p; ++r) {
      fit += a[i][r] * b[r];
      double row = 0.0;
      for (size_t c = 0; c < p; ++c) row += m[r][p + c] * a[i][c];
      h += a[i][r] * row;
    }
    if (!(1.0 - h > 1e-12)) return nan;
    const double loo = (y[i] - fit) / (1.0 - h);
    press += loo * loo;
    total += (y[i] - y_mean) * (y[i] - y_mean);
  }
  if (!(total > 0.0)) return nan;
  return 1.0 - press / total;
}

}  // namespace neuromod::metrics
