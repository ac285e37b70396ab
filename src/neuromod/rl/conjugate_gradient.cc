#include "neuromod/rl/conjugate_gradient.h"

#include <algorithm>
#include <vector>

#include "neuromod/core/error.h"

namespace neuromod::rl {

double Dot(std::span<const float> x, std::span<const float> y) {
  NEUROMOD_CHECK(x.size() == y.size(), "Dot: sizes differ");
  double s = 0.0;
  for (size_t i = 0; i < x.size(); ++i) s += static_cast<double>(x[i]) * y[i];
  return s;
}

ConjugateGradientResult ConjugateGradient(const LinearOperator& a, std::span<const float> b,
                                          std::span<float> x,
                                          const ConjugateGradientOptions& options,
                                          std::span<float> ax) {
  NEUROMOD_CHECK(x.size() == b.size(), "ConjugateGradient: x and b differ in size");
  NEUROMOD_CHECK(ax.empty() || ax.size() == b.size(), "ConjugateGradient: ax and b differ in size");
  const bool track = !ax.empty();
  const size_t n = b.size();
  std::vector<float> p(b.begin(), b.end()), r(b.begin(), b.end()), z(n);
  std::fill(x.begin(), x.end(), 0.0f);
  std::fill(ax.begin(), ax.end(), 0.0f);
  double rdotr = Dot(r, r);
  ConjugateGradientResult result;
  for (int it = 0; it < options.iterations; ++it) {
    a(p, z);
    ++result.iterations;
    const double curvature = Dot(p, z);
    if (curvature == 0.0) break;
    const auto v = static_cast<float>(rdotr / curvature);
    for (size_t i = 0; i < n; ++i) {
      x[i] += v * p[i];
      r[i] -= v * z[i];
    }
    if (track) {
      for (size_t i = 0; i < n; ++i) ax[i] += v * z[i];
    }
    const double new_rdotr = Dot(r, r);
    const auto mu = static_cast<float>(new_rdotr / rdotr);
    for (size_t i = 0; i < n; ++i) p[i] = r[i] + mu * p[i];
    rdotr = new_rdotr;
    if (rdotr < options.residual_tolerance) break;
  }
  result.residual_squared = rdotr;
  return result;
}

}  // namespace neuromod::rl
