#include "neuromod/rl/sac/sac_losses.h"

#include "neuromod/nn/libtorch.h"

namespace neuromod::rl::sac {

torch::Tensor QTarget(const torch::Tensor& rewards, const torch::Tensor& terminals,
                      const torch::Tensor& target_v, double reward_scale, double discount) {
  torch::NoGradGuard no_grad;
  return rewards * reward_scale + (1.0 - terminals) * discount * target_v;
}

torch::Tensor TwinQLoss(const torch::Tensor& q1, const torch::Tensor& q2,
                        const torch::Tensor& q_target) {
  return torch::mean((q1 - q_target).pow(2)) + torch::mean((q2 - q_target).pow(2));
}

torch::Tensor VTarget(const torch::Tensor& min_q_new, const torch::Tensor& log_pi) {
  return (min_q_new - log_pi).detach();
}

torch::Tensor VLoss(const torch::Tensor& v, const torch::Tensor& v_target) {
  return torch::mse_loss(v, v_target);
}

PolicyLossTerms PolicyLoss(const torch::Tensor& log_pi, const torch::Tensor& min_q_new,
                           const torch::Tensor& mean, const torch::Tensor& log_std,
                           double mean_reg_weight, double std_reg_weight) {
  PolicyLossTerms t;
  t.entropy_term = (log_pi - min_q_new).mean();
  t.mean_reg = mean_reg_weight * mean.pow(2).mean();
  t.std_reg = std_reg_weight * log_std.pow(2).mean();
  t.total = t.entropy_term + t.mean_reg + t.std_reg;
  return t;
}

}  // namespace neuromod::rl::sac
