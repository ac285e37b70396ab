// The diagonal Gaussian policy distribution of continuous-action PPO (thesis §5.5.3, §5.9.3,
// Table 5.17; reference dlpbc/mask-lrl 584f785 `deep_rl/network/network_heads.py`,
// `GaussianActorCriticNet_SS/_CL.predict`): a = μ + σ·ε with ε ~ N(0, I), σ = exp(log σ),
//   log π(a) = Σ_k [ −(a_k − μ_k)² / (2σ_k²) − log σ_k − ½ log 2π ],
//   H(π)     = Σ_k [ ½ + ½ log 2π + log σ_k ],
// summed over the action dimensions (the reference's `log_prob.sum(-1)`, `entropy.sum(-1)`).
#ifndef NEUROMOD_RL_GAUSSIAN_DIAGONAL_GAUSSIAN_H_
#define NEUROMOD_RL_GAUSSIAN_DIAGONAL_GAUSSIAN_H_

#include <ATen/core/Generator.h>
#include <torch/types.h>

namespace neuromod::rl {

// mean, log_std, actions: [B, A] (log_std may broadcast, e.g. [1, A]) → [B]. Differentiable.
torch::Tensor GaussianLogProb(const torch::Tensor& mean, const torch::Tensor& log_std,
                              const torch::Tensor& actions);
// log_std [B, A] (or [1, A]) → [B] (or [1]). Differentiable.
torch::Tensor GaussianEntropy(const torch::Tensor& log_std);
// μ + exp(log σ)·ε, ε drawn from `generator` (no gradient), [B, A].
torch::Tensor SampleGaussian(const torch::Tensor& mean, const torch::Tensor& log_std,
                             at::Generator& generator);

}  // namespace neuromod::rl

#endif  // NEUROMOD_RL_GAUSSIAN_DIAGONAL_GAUSSIAN_H_
