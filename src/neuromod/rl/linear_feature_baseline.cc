#include "neuromod/rl/linear_feature_baseline.h"

#include <cmath>

#include "neuromod/core/error.h"

namespace neuromod::rl {

void DiscountedReturns(const float* rewards, const float* mask, int64_t steps, int64_t batch,
                       double gamma, float* returns) {
  const auto g = static_cast<float>(gamma);
  for (int64_t b = 0; b < batch; ++b) {
    float running = 0.0f;
    for (int64_t t = steps - 1; t >= 0; --t) {
      const int64_t i = t * batch + b;
      running = g * running + rewards[i] * mask[i];
      returns[i] = running;
    }
  }
}

LinearFeatureBaseline::LinearFeatureBaseline(int64_t obs_dim,
                                             const LinearFeatureBaselineOptions& options)
    : obs_dim_(obs_dim), options_(options) {
  NEUROMOD_CHECK(obs_dim > 0, "LinearFeatureBaseline: obs_dim must be positive");
  NEUROMOD_CHECK(options.max_attempts >= 1, "LinearFeatureBaseline: max_attempts must be >= 1");
  coefficients_.assign(static_cast<size_t>(feature_size()), 0.0);
  features_.resize(static_cast<size_t>(feature_size()));
}

void LinearFeatureBaseline::Features(const float* obs_row, float mask, float cumulative_mask,
                                     double* out) const {
  // The reference computes the features in float32: o = obs·m, o², al = cumsum(m)·m / 100 and
  // its powers.
  for (int64_t k = 0; k < obs_dim_; ++k) {
    const float o = obs_row[k] * mask;
    out[k] = o;
    out[obs_dim_ + k] = o * o;
  }
  const float al = cumulative_mask * mask / static_cast<float>(options_.time_scale);
  out[2 * obs_dim_] = al;
  out[2 * obs_dim_ + 1] = al * al;
  out[2 * obs_dim_ + 2] = al * al * al;
  out[2 * obs_dim_ + 3] = mask;
}

void LinearFeatureBaseline::Fit(const float* obs, const float* returns, const float* mask,
                                int64_t steps, int64_t batch) {
  const int64_t n = feature_size();
  std::vector<double> gram(static_cast<size_t>(n * n), 0.0), rhs(static_cast<size_t>(n), 0.0);
  double* f = features_.data();
  for (int64_t b = 0; b < batch; ++b) {
    float cumulative = 0.0f;
    for (int64_t t = 0; t < steps; ++t) {
      const int64_t i = t * batch + b;
      cumulative += mask[i];
      if (mask[i] == 0.0f) continue;  // padding: all features are zero
      Features(obs + i * obs_dim_, mask[i], cumulative, f);
      const double r = returns[i];
      for (int64_t p = 0; p < n; ++p) {
        rhs[static_cast<size_t>(p)] += f[p] * r;
        double* row = gram.data() + p * n;
        for (int64_t q = p; q < n; ++q) row[q] += f[p] * f[q];
      }
    }
  }
  for (int64_t p = 0; p < n; ++p) {
    for (int64_t q = 0; q < p; ++q) gram[static_cast<size_t>(p * n + q)] = gram[q * n + p];
  }
  double reg = options_.reg_coeff;
  for (int attempt = 0; attempt < options_.max_attempts; ++attempt) {
    gram_ = gram;
    rhs_ = rhs;
    for (int64_t p = 0; p < n; ++p) gram_[static_cast<size_t>(p * n + p)] += reg;
    if (CholeskySolve(gram_, rhs_, n)) {
      coefficients_ = rhs_;
      return;
    }
    reg += options_.reg_increment;
  }
  throw RuntimeFailure(internal::Concat(
      "LinearFeatureBaseline: the regularised normal equations are singular even with λ = ", reg,
      " (the reference's error for a rank-deficient design matrix)"));
}

void LinearFeatureBaseline::Predict(const float* obs, const float* mask, int64_t steps,
                                    int64_t batch, float* values) const {
  std::vector<double> f(static_cast<size_t>(feature_size()));
  for (int64_t b = 0; b < batch; ++b) {
    float cumulative = 0.0f;
    for (int64_t t = 0; t < steps; ++t) {
      const int64_t i = t * batch + b;
      cumulative += mask[i];
      Features(obs + i * obs_dim_, mask[i], cumulative, f.data());
      double v = 0.0;
      for (int64_t p = 0; p < feature_size(); ++p)
        v += f[static_cast<size_t>(p)] * coefficients_[p];
      values[i] = static_cast<float>(v);
    }
  }
}

bool CholeskySolve(std::vector<double>& a, std::vector<double>& b, int64_t n) {
  for (int64_t j = 0; j < n; ++j) {
    double d = a[static_cast<size_t>(j * n + j)];
    for (int64_t k = 0; k < j; ++k) d -= a[j * n + k] * a[j * n + k];
    if (!(d > 0.0) || !std::isfinite(d)) return false;
    const double l = std::sqrt(d);
    a[static_cast<size_t>(j * n + j)] = l;
    for (int64_t i = j + 1; i < n; ++i) {
      double s = a[static_cast<size_t>(i * n + j)];
      for (int64_t k = 0; k < j; ++k) s -= a[i * n + k] * a[j * n + k];
      a[static_cast<size_t>(i * n + j)] = s / l;
    }
  }
  for (int64_t i = 0; i < n; ++i) {  // L y = b
    double s = b[static_cast<size_t>(i)];
    for (int64_t k = 0; k < i; ++k) s -= a[i * n + k] * b[k];
    b[static_cast<size_t>(i)] = s / a[i * n + i];
  }
  for (int64_t i = n - 1; i >= 0; --i) {  // Lᵀ x = y
    double s = b[static_cast<size_t>(i)];
    for (int64_t k = i + 1; k < n; ++k) s -= a[k * n + i] * b[k];
    b[static_cast<size_t>(i)] = s / a[i * n + i];
  }
  return true;
}

}  // namespace neuromod::rl
