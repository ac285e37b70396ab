// Plain actor-critic networks for PPO and EWC (thesis §5.9.3, Table 5.16; reference
// `CategoricalActorCriticNet_CL` over `FCBody_CL`).
//
// A shared ReLU trunk (obs + one-hot label) → 200 → 200 → 200, then a linear policy head
// 200 → A (categorical logits) and a linear value head 200 → 1. Every Linear is initialised
// orthogonally (QR of a Gaussian drawn from the agent's generator, PyTorch's `orthogonal_`) with
// zero bias; the heads' weights are then scaled by 1e-3 (`layer_init(..., 1e-3)`). The multi-head
// variant (EWC_MH) has one policy and one value head per task, head i for task i.
//
// PPO trains it on the hand-differentiated path (nn/fused_mlp.h: ManualForward/ManualBackward
// over the same parameters) unless `manual_gradients(false)`; `Forward` + autograd is the
// reference the fast path is tested against (rl/networks_test.cc).
#ifndef NEUROMOD_RL_NETWORKS_H_
#define NEUROMOD_RL_NETWORKS_H_

#include <ATen/core/Generator.h>
#include <torch/nn/modules/linear.h>

#include <memory>
#include <vector>

#include "neuromod/nn/fused_mlp.h"
#include "neuromod/rl/actor_critic.h"

namespace neuromod::rl {

// PyTorch's nn.init.orthogonal_ with an explicit generator: Q of the QR decomposition of a
// Gaussian (transposed when rows < cols), column signs fixed by sign(diag R), times `gain`.
void OrthogonalInit(torch::Tensor& weight, double gain, at::Generator generator);

// A Linear layer with OrthogonalInit weights of `gain` and zero bias (the PPO reference's
// layer_init).
torch::nn::Linear OrthogonalLinear(int64_t in, int64_t out, double gain, at::Generator& gen);

struct ActorCriticNetOptions {
  ActorCriticNetOptions(int64_t input_dim, int64_t num_actions)
      : input_dim_(input_dim), num_actions_(num_actions) {}
  TORCH_ARG(int64_t, input_dim);
  TORCH_ARG(int64_t, num_actions);
  TORCH_ARG(std::vector<int64_t>, hidden_sizes) = std::vector<int64_t>{200, 200, 200};
  TORCH_ARG(int, num_heads) = 1;  // > 1: one policy and one value head per task
  TORCH_ARG(double, head_init_scale) = 1e-3;
  // Hand-differentiated forward/backward for PPO (false: LibTorch autograd, the reference).
  TORCH_ARG(bool, manual_gradients) = true;
};

class CategoricalActorCriticNetImpl : public ActorCriticImpl {
 public:
  CategoricalActorCriticNetImpl(const ActorCriticNetOptions& options, at::Generator generator);
  ActorCriticOutput Forward(const torch::Tensor& encoded_obs) override;
  // Multi-head: selects head `task_index` (clamped callers pass a valid head). Single head: no-op.
  void SetTask(int task_index, bool new_task) override;
  int head() const { return head_; }
  const ActorCriticNetOptions& options() const { return options_; }

  bool has_manual_gradients() const override { return options_.manual_gradients(); }
  int64_t manual_num_actions() const override { return options_.num_actions(); }
  void ManualForward(const float* encoded, int64_t batch, float* logits, float* value) override;
  void ManualBackward(const float* grad_logits, const float* grad_value) override;
  void SetTeam(SpinTeam* team) override { fused_->SetTeam(team); }

 private:
  ActorCriticNetOptions options_;
  std::vector<torch::nn::Linear> trunk_;
  std::vector<torch::nn::Linear> actor_heads_;
  std::vector<torch::nn::Linear> value_heads_;
  int head_ = 0;
  std::vector<nn::FusedLayer*> FusedHeads() const;  // the selected head's actor and value
  // The fast path over the same parameters: trunk layers, then actor and value head per task.
  std::vector<std::unique_ptr<nn::DenseFusedLayer>> fused_layers_;
  std::unique_ptr<nn::FusedMlp> fused_;
};
TORCH_MODULE(CategoricalActorCriticNet);

}  // namespace neuromod::rl

#endif  // NEUROMOD_RL_NETWORKS_H_
