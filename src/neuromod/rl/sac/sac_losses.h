// The soft actor-critic losses with a state-value network, as PEARL's `_take_step` computes them
// (thesis §4.3.3, Eqs. 4.4-4.5; katerakelly/oyster 44e20fd, `rlkit/torch/sac/sac.py`):
//   Q target     y = s r + (1 − done) γ V̄(s')                       (s: reward scale)
//   twin-Q loss  mean((Q1 − y)²) + mean((Q2 − y)²)
//   V target     min(Q1, Q2)(s, ã) − log π(ã|s)                      (ã ~ π, fresh sample)
//   V loss       mean((V − V target)²)
//   policy loss  mean(log π(ã|s) − min(Q1, Q2)(s, ã)) + w_μ mean(μ²) + w_σ mean(log σ²)
// Targets are detached where the reference detaches them; the functions are pure tensor maps.
#ifndef NEUROMOD_RL_SAC_SAC_LOSSES_H_
#define NEUROMOD_RL_SAC_SAC_LOSSES_H_

#include <torch/types.h>

namespace neuromod::rl::sac {

// y = reward_scale · r + (1 − terminal) · discount · target_v, without gradient.
torch::Tensor QTarget(const torch::Tensor& rewards, const torch::Tensor& terminals,
                      const torch::Tensor& target_v, double reward_scale, double discount);
torch::Tensor TwinQLoss(const torch::Tensor& q1, const torch::Tensor& q2,
                        const torch::Tensor& q_target);
// min(q1, q2) − log π, detached (it is a regression target).
torch::Tensor VTarget(const torch::Tensor& min_q_new, const torch::Tensor& log_pi);
torch::Tensor VLoss(const torch::Tensor& v, const torch::Tensor& v_target);

struct PolicyLossTerms {
  torch::Tensor total;
  torch::Tensor entropy_term;  // mean(log π − min Q)
  torch::Tensor mean_reg;
  torch::Tensor std_reg;
};
PolicyLossTerms PolicyLoss(const torch::Tensor& log_pi, const torch::Tensor& min_q_new,
                           const torch::Tensor& mean, const torch::Tensor& log_std,
                           double mean_reg_weight = 1e-3, double std_reg_weight = 1e-3);

}  // namespace neuromod::rl::sac

#endif  // NEUROMOD_RL_SAC_SAC_LOSSES_H_
