#include "neuromod/rl/distributions.h"

#include <cmath>
#include <numbers>

#include "neuromod/core/error.h"
#include "neuromod/nn/libtorch.h"

namespace neuromod::rl {
namespace {
const double kHalfLogTwoPi = 0.5 * std::log(2.0 * std::numbers::pi);
}  // namespace

ActionDistribution ActionDistribution::Categorical(torch::Tensor logits) {
  ActionDistribution d;
  d.kind = DistributionKind::kCategorical;
  d.logits = std::move(logits);
  return d;
}

ActionDistribution ActionDistribution::Gaussian(torch::Tensor mean, torch::Tensor log_std) {
  NEUROMOD_CHECK(log_std.dim() == 1 && mean.size(-1) == log_std.size(0),
                 "Gaussian: log_std must be [A] with A the last dimension of the mean");
  ActionDistribution d;
  d.kind = DistributionKind::kDiagonalGaussian;
  d.mean = std::move(mean);
  d.log_std = std::move(log_std);
  return d;
}

torch::Tensor ActionDistribution::LogProb(const torch::Tensor& actions) const {
  if (kind == DistributionKind::kCategorical) {
    const torch::Tensor log_p = torch::log_softmax(logits, -1);
    return log_p.gather(-1, actions.to(torch::kLong).unsqueeze(-1)).squeeze(-1);
  }
  const torch::Tensor var = torch::exp(2.0 * log_std);
  const torch::Tensor per_dim = -(actions - mean).pow(2) / (2.0 * var) - log_std - kHalfLogTwoPi;
  return per_dim.sum(-1);
}

torch::Tensor ActionDistribution::Entropy() const {
  if (kind == DistributionKind::kCategorical) {
    const torch::Tensor log_p = torch::log_softmax(logits, -1);
    return -(log_p.exp() * log_p).sum(-1);
  }
  const torch::Tensor per_dim = (0.5 + kHalfLogTwoPi + log_std).expand_as(mean);
  return per_dim.sum(-1);
}

ActionDistribution ActionDistribution::Detached() const {
  ActionDistribution d = *this;
  if (d.logits.defined()) d.logits = d.logits.detach();
  if (d.mean.defined()) d.mean = d.mean.detach();
  if (d.log_std.defined()) d.log_std = d.log_std.detach();
  return d;
}

torch::Tensor KlDivergence(const ActionDistribution& p, const ActionDistribution& q) {
  NEUROMOD_CHECK(p.kind == q.kind, "KL between different distribution kinds");
  if (p.kind == DistributionKind::kCategorical) {
    const torch::Tensor log_p = torch::log_softmax(p.logits, -1);
    const torch::Tensor log_q = torch::log_softmax(q.logits, -1);
    return (log_p.exp() * (log_p - log_q)).sum(-1);
  }
  // torch.distributions' Normal–Normal KL: ½ (r + t − 1 − log r), r = (σ_p/σ_q)², t = ((μ_p −
  // μ_q)/σ_q)²; equal to log(σ_q/σ_p) + (σ_p² + (μ_p − μ_q)²)/(2σ_q²) − ½.
  const torch::Tensor var_ratio = torch::exp(2.0 * (p.log_std - q.log_std));
  const torch::Tensor t = ((p.mean - q.mean) / torch::exp(q.log_std)).pow(2);
  return 0.5 * (var_ratio + t - 1.0 - 2.0 * (p.log_std - q.log_std));
}

torch::Tensor WeightedTimeMean(const torch::Tensor& x, const torch::Tensor& mask) {
  NEUROMOD_CHECK(mask.dim() == 2 && (x.dim() == 2 || x.dim() == 3) && x.size(0) == mask.size(0) &&
                     x.size(1) == mask.size(1),
                 "WeightedTimeMean: x must be [T, B] or [T, B, A] and mask [T, B]");
  const torch::Tensor m = x.dim() == 3 ? mask.unsqueeze(2) : mask;
  return ((x * m).sum(0) / m.sum(0)).mean();
}

}  // namespace neuromod::rl
