// The mask agents' actor-critic (thesis §5.4, Table 5.16; reference
// `CategoricalActorCriticNet_SS` over `FCBody_SS`): the same trunk and heads as the PPO network,
// but every layer — heads included — is a bias-free MaskedLinear over a frozen signed-constant
// backbone, with its own per-task scores and (LC/BLC) its own β. `SetTask` selects every layer's
// scores; `EndTask` consolidates them (S_t ← S_eff) and marks the task learned.
#ifndef NEUROMOD_SYSTEMS_MASKS_MASK_NETWORK_H_
#define NEUROMOD_SYSTEMS_MASKS_MASK_NETWORK_H_

#include <ATen/core/Generator.h>

#include <memory>
#include <string>
#include <vector>

#include "neuromod/nn/fused_masked_mlp.h"
#include "neuromod/nn/masked_linear.h"
#include "neuromod/rl/actor_critic.h"

namespace neuromod::systems::masks {

struct MaskNetOptions {
  MaskNetOptions(int64_t input_dim, int64_t num_actions)
      : input_dim_(input_dim), num_actions_(num_actions) {}
  TORCH_ARG(int64_t, input_dim);
  TORCH_ARG(int64_t, num_actions);
  TORCH_ARG(std::vector<int64_t>, hidden_sizes) = std::vector<int64_t>{200, 200, 200};
  TORCH_ARG(nn::MaskedLayerOptions, mask) = {};
};

class MaskActorCriticNetImpl : public rl::ActorCriticImpl {
 public:
  // Layers are built (and draw from `generator`) in the order trunk_0.., actor, value.
  MaskActorCriticNetImpl(const MaskNetOptions& options, at::Generator generator);
  rl::ActorCriticOutput Forward(const torch::Tensor& encoded_obs) override;
  void SetTask(int task_index, bool new_task) override;
  void EndTask() override;
  // The current task's scores and the β of every layer.
  std::vector<torch::Tensor> TrainableParameters() override;
  // Hand-differentiated forward/backward (nn::FusedMaskedMlp), same maths as Forward + autograd.
  bool has_manual_gradients() const override { return true; }
  int64_t manual_num_actions() const override { return options_.num_actions(); }
  void ManualForward(const float* encoded, int64_t batch, float* logits, float* value) override;
  void ManualBackward(const float* grad_logits, const float* grad_value) override;
  void SetTeam(SpinTeam* team) override { fused_->SetTeam(team); }

  // Every masked layer with its name (trunk_0.., actor, value).
  const std::vector<std::pair<std::string, nn::MaskedLinear>>& layers() const { return layers_; }
  int64_t mask_bytes_per_task() const;
  int task() const { return task_; }
  int num_tasks_learned() const;
  const MaskNetOptions& options() const { return options_; }

 private:
  MaskNetOptions options_;
  std::vector<std::pair<std::string, nn::MaskedLinear>> layers_;
  std::unique_ptr<nn::FusedMaskedMlp> fused_;
  int task_ = 0;
};
TORCH_MODULE(MaskActorCriticNet);

}  // namespace neuromod::systems::masks

#endif  // NEUROMOD_SYSTEMS_MASKS_MASK_NETWORK_H_
