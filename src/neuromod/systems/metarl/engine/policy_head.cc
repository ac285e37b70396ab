#include "neuromod/systems/metarl/engine/policy_head.h"

#include <cmath>
#include <numbers>
#include <vector>

#include "neuromod/core/error.h"

namespace neuromod::metarl {
namespace {

const double kHalfLogTwoPi = 0.5 * std::log(2.0 * std::numbers::pi);

// log-sum-exp of one row of logits, in double.
double LogSumExp(const float* z, int64_t k) {
  double top = z[0];
  for (int64_t j = 1; j < k; ++j) top = std::max(top, static_cast<double>(z[j]));
  double s = 0.0;
  for (int64_t j = 0; j < k; ++j) s += std::exp(static_cast<double>(z[j]) - top);
  return top + std::log(s);
}

}  // namespace

PolicyHead::PolicyHead(const MlpLayout& layout)
    : gaussian_(layout.spec().head == HeadKind::kGaussian),
      out_dim_(layout.out_dim()),
      log_std_offset_(layout.log_std()),
      min_log_std_(layout.spec().min_log_std) {}

double PolicyHead::LogStd(const float* theta, int64_t d) const {
  return std::max(static_cast<double>(theta[log_std_offset_ + d]), min_log_std_);
}

bool PolicyHead::LogStdActive(const float* theta, int64_t d) const {
  return static_cast<double>(theta[log_std_offset_ + d]) >= min_log_std_;
}

void PolicyHead::LogProb(const float* out, const float* actions, int64_t rows, const float* theta,
                         double* log_prob) const {
  const int64_t k = out_dim_;
  for (int64_t r = 0; r < rows; ++r) {
    const float* o = out + r * k;
    if (!gaussian_) {
      const auto a = static_cast<int64_t>(actions[r]);
      log_prob[r] = static_cast<double>(o[a]) - LogSumExp(o, k);
      continue;
    }
    double lp = 0.0;
    for (int64_t d = 0; d < k; ++d) {
      const double ls = LogStd(theta, d), e = actions[r * k + d] - static_cast<double>(o[d]);
      lp += -e * e / (2.0 * std::exp(2.0 * ls)) - ls - kHalfLogTwoPi;
    }
    log_prob[r] = lp;
  }
}

void PolicyHead::LogProbGradient(const float* out, const float* actions, const float* coef,
                                 int64_t rows, const float* theta, float* d_out,
                                 float* grad_theta) const {
  const int64_t k = out_dim_;
  std::vector<double> grad_ls(gaussian_ ? static_cast<size_t>(k) : 0, 0.0);
  for (int64_t r = 0; r < rows; ++r) {
    const float* o = out + r * k;
    float* g = d_out + r * k;
    const double c = coef[r];
    if (!gaussian_) {
      const double lse = LogSumExp(o, k);
      const auto a = static_cast<int64_t>(actions[r]);
      for (int64_t j = 0; j < k; ++j) {
        g[j] = static_cast<float>(c * ((j == a ? 1.0 : 0.0) - std::exp(o[j] - lse)));
      }
      continue;
    }
    for (int64_t d = 0; d < k; ++d) {
      const double ls = LogStd(theta, d), var = std::exp(2.0 * ls);
      const double e = actions[r * k + d] - static_cast<double>(o[d]);
      g[d] = static_cast<float>(c * e / var);
      grad_ls[static_cast<size_t>(d)] += c * (e * e / var - 1.0);
    }
  }
  if (gaussian_ && grad_theta != nullptr) {
    for (int64_t d = 0; d < k; ++d) {
      if (LogStdActive(theta, d)) {
        grad_theta[log_std_offset_ + d] += static_cast<float>(grad_ls[static_cast<size_t>(d)]);
      }
    }
  }
}

void PolicyHead::LogProbGradientTangent(const float* out, const float* tangent_out,
                                        const float* actions, const float* coef, int64_t rows,
                                        const float* theta, const float* d_theta, float* dd_out,
                                        float* dgrad_theta) const {
  const int64_t k = out_dim_;
  std::vector<double> dls(gaussian_ ? static_cast<size_t>(k) : 0, 0.0);
  std::vector<double> tangent_ls(gaussian_ ? static_cast<size_t>(k) : 0, 0.0);
  if (gaussian_ && d_theta != nullptr) {
    for (int64_t d = 0; d < k; ++d) {
      tangent_ls[static_cast<size_t>(d)] =
          LogStdActive(theta, d) ? static_cast<double>(d_theta[log_std_offset_ + d]) : 0.0;
    }
  }
  for (int64_t r = 0; r < rows; ++r) {
    const float* o = out + r * k;
    const float* t = tangent_out + r * k;
    float* g = dd_out + r * k;
    const double c = coef[r];
    if (!gaussian_) {
      const double lse = LogSumExp(o, k);
      double pt = 0.0;
      for (int64_t j = 0; j < k; ++j) pt += std::exp(o[j] - lse) * t[j];
      for (int64_t j = 0; j < k; ++j) {
        g[j] = static_cast<float>(-c * std::exp(o[j] - lse) * (t[j] - pt));
      }
      continue;
    }
    for (int64_t d = 0; d < k; ++d) {
      const auto i = static_cast<size_t>(d);
      const double ls = LogStd(theta, d), var = std::exp(2.0 * ls);
      const double e = actions[r * k + d] - static_cast<double>(o[d]);
      g[d] = static_cast<float>(-c * (t[d] + 2.0 * e * tangent_ls[i]) / var);
      dls[i] += -2.0 * c * e * (t[d] + e * tangent_ls[i]) / var;
    }
  }
  if (gaussian_ && dgrad_theta != nullptr) {
    for (int64_t d = 0; d < k; ++d) {
      if (LogStdActive(theta, d)) {
        dgrad_theta[log_std_offset_ + d] += static_cast<float>(dls[static_cast<size_t>(d)]);
      }
    }
  }
}

double PolicyHead::Kl(const float* out_new, const float* out_old, const float* kappa, int64_t rows,
                      const float* theta_new, const float* theta_old) const {
  const int64_t k = out_dim_;
  double total = 0.0;
  for (int64_t r = 0; r < rows; ++r) {
    const float* n = out_new + r * k;
    const float* o = out_old + r * k;
    double kl = 0.0;
    if (!gaussian_) {
      const double lse_n = LogSumExp(n, k), lse_o = LogSumExp(o, k);
      for (int64_t j = 0; j < k; ++j) {
        const double ln = n[j] - lse_n, lo = o[j] - lse_o;
        kl += std::exp(ln) * (ln - lo);
      }
    } else {
      for (int64_t d = 0; d < k; ++d) {
        const double ln = LogStd(theta_new, d), lo = LogStd(theta_old, d);
        const double diff = static_cast<double>(n[d]) - o[d];
        kl += lo - ln + (std::exp(2.0 * ln) + diff * diff) / (2.0 * std::exp(2.0 * lo)) - 0.5;
      }
    }
    total += kappa[r] * kl;
  }
  return total;
}

void PolicyHead::KlGradient(const float* out_new, const float* out_old, const float* kappa,
                            int64_t rows, const float* theta_new, const float* theta_old,
                            float* d_out, float* grad_theta) const {
  const int64_t k = out_dim_;
  std::vector<double> grad_ls(gaussian_ ? static_cast<size_t>(k) : 0, 0.0);
  std::vector<double> lp(static_cast<size_t>(k));
  for (int64_t r = 0; r < rows; ++r) {
    const float* n = out_new + r * k;
    const float* o = out_old + r * k;
    float* g = d_out + r * k;
    const double w = kappa[r];
    if (!gaussian_) {
      const double lse_n = LogSumExp(n, k), lse_o = LogSumExp(o, k);
      double kl = 0.0;
      for (int64_t j = 0; j < k; ++j) {
        lp[static_cast<size_t>(j)] = (n[j] - lse_n) - (o[j] - lse_o);
        kl += std::exp(n[j] - lse_n) * lp[static_cast<size_t>(j)];
      }
      for (int64_t j = 0; j < k; ++j) {
        g[j] = static_cast<float>(w * std::exp(n[j] - lse_n) * (lp[static_cast<size_t>(j)] - kl));
      }
      continue;
    }
    for (int64_t d = 0; d < k; ++d) {
      const double var_n = std::exp(2.0 * LogStd(theta_new, d));
      const double var_o = std::exp(2.0 * LogStd(theta_old, d));
      g[d] = static_cast<float>(w * (static_cast<double>(n[d]) - o[d]) / var_o);
      grad_ls[static_cast<size_t>(d)] += w * (var_n / var_o - 1.0);
    }
  }
  if (gaussian_ && grad_theta != nullptr) {
    for (int64_t d = 0; d < k; ++d) {
      if (LogStdActive(theta_new, d)) {
        grad_theta[log_std_offset_ + d] += static_cast<float>(grad_ls[static_cast<size_t>(d)]);
      }
    }
  }
}

void PolicyHead::KlFisherProduct(const float* out, const float* tangent_out, const float* kappa,
                                 int64_t rows, const float* theta, const float* d_theta,
                                 float* d_out, float* hv_theta) const {
  const int64_t k = out_dim_;
  double kappa_sum = 0.0;
  for (int64_t r = 0; r < rows; ++r) {
    const float* o = out + r * k;
    const float* t = tangent_out + r * k;
    float* g = d_out + r * k;
    const double w = kappa[r];
    kappa_sum += w;
    if (!gaussian_) {
      const double lse = LogSumExp(o, k);
      double pt = 0.0;
      for (int64_t j = 0; j < k; ++j) pt += std::exp(o[j] - lse) * t[j];
      for (int64_t j = 0; j < k; ++j) {
        g[j] = static_cast<float>(w * std::exp(o[j] - lse) * (t[j] - pt));
      }
      continue;
    }
    for (int64_t d = 0; d < k; ++d) {
      g[d] = static_cast<float>(w * t[d] / std::exp(2.0 * LogStd(theta, d)));
    }
  }
  if (gaussian_ && hv_theta != nullptr && d_theta != nullptr) {
    for (int64_t d = 0; d < k; ++d) {
      if (LogStdActive(theta, d)) {
        hv_theta[log_std_offset_ + d] +=
            static_cast<float>(2.0 * kappa_sum * d_theta[log_std_offset_ + d]);
      }
    }
  }
}

void PolicyHead::Sample(const float* out, int64_t rows, const float* theta, Rng& rng,
                        float* actions) const {
  const int64_t k = out_dim_;
  for (int64_t r = 0; r < rows; ++r) {
    const float* o = out + r * k;
    if (gaussian_) {
      for (int64_t d = 0; d < k; ++d) {
        actions[r * k + d] = static_cast<float>(o[d] + std::exp(LogStd(theta, d)) * rng.Normal());
      }
      continue;
    }
    const double lse = LogSumExp(o, k), u = rng.Uniform();
    double cumulative = 0.0;
    int64_t choice = k - 1;
    for (int64_t j = 0; j < k; ++j) {
      cumulative += std::exp(o[j] - lse);
      if (u < cumulative) {
        choice = j;
        break;
      }
    }
    actions[r] = static_cast<float>(choice);
  }
}

void PolicyHead::Greedy(const float* out, int64_t rows, float* actions) const {
  const int64_t k = out_dim_;
  for (int64_t r = 0; r < rows; ++r) {
    const float* o = out + r * k;
    if (gaussian_) {
      for (int64_t d = 0; d < k; ++d) actions[r * k + d] = o[d];
      continue;
    }
    int64_t best = 0;
    for (int64_t j = 1; j < k; ++j) best = o[j] > o[best] ? j : best;
    actions[r] = static_cast<float>(best);
  }
}

}  // namespace neuromod::metarl
