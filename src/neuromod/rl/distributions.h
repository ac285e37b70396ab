// Action distributions of the policy-gradient learners, with PyTorch's `torch.distributions`
// semantics as the reference code uses them (Ch. 4: cavia / nm-metarl `metalearner.py`,
// `rl_utils/torch_utils.py`; thesis §4.3.2, Table 4.2):
//
//  - Categorical(logits): log π(a) = log softmax(z)_a; entropy −Σ p log p;
//    KL(p ‖ q) = Σ_k p_k (log p_k − log q_k).
//  - Diagonal Gaussian N(μ, σ²) with a state-independent log σ (broadcast over rows):
//    log π(a) = Σ_d [−(a_d − μ_d)² / (2σ_d²) − log σ_d − ½ log 2π] (summed over action dimensions,
//    as the reference's `log_prob(...).sum(dim=2)`), entropy Σ_d (½ + ½ log 2π + log σ_d), and
//    KL per action dimension: log(σ_q/σ_p) + (σ_p² + (μ_p − μ_q)²) / (2σ_q²) − ½.
//
// `WeightedTimeMean` is the reference's `weighted_mean(x, dim=0, weights=mask)`: a per-trajectory
// time average Σ_t x·m / Σ_t m over [T, B(, A)], then the plain mean over everything left — so a
// Gaussian KL of shape [T, B, A] ends up averaged, not summed, over action dimensions.
#ifndef NEUROMOD_RL_DISTRIBUTIONS_H_
#define NEUROMOD_RL_DISTRIBUTIONS_H_

#include <torch/types.h>

namespace neuromod::rl {

enum class DistributionKind { kCategorical, kDiagonalGaussian };

struct ActionDistribution {
  DistributionKind kind = DistributionKind::kCategorical;
  torch::Tensor logits;   // categorical: [..., K]
  torch::Tensor mean;     // Gaussian: [..., A]
  torch::Tensor log_std;  // Gaussian: [A] (already clamped), broadcast over the rows

  static ActionDistribution Categorical(torch::Tensor logits);
  static ActionDistribution Gaussian(torch::Tensor mean, torch::Tensor log_std);

  // Categorical: int64 actions [...]; Gaussian: float actions [..., A]. Returns [...].
  torch::Tensor LogProb(const torch::Tensor& actions) const;
  // [...] (Gaussian: summed over action dimensions).
  torch::Tensor Entropy() const;
  // The same distribution cut from the graph (the reference's `detach_distribution`).
  ActionDistribution Detached() const;
};

// KL(p ‖ q) elementwise: categorical [...], Gaussian [..., A] (per action dimension).
torch::Tensor KlDivergence(const ActionDistribution& p, const ActionDistribution& q);

// Σ_t x·m / Σ_t m per trajectory, then the mean over the remaining entries. x: [T, B] or
// [T, B, A]; mask: [T, B] (1 valid, 0 padding).
torch::Tensor WeightedTimeMean(const torch::Tensor& x, const torch::Tensor& mask);

}  // namespace neuromod::rl

#endif  // NEUROMOD_RL_DISTRIBUTIONS_H_
