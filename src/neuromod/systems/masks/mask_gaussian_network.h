// The mask agents' Gaussian actor-critic for Box action spaces (thesis §5.4.3, §5.5.3, Table
// 5.17; reference dlpbc/mask-lrl 584f785 `deep_rl/network/network_heads.py`
// `GaussianActorCriticNet_SS` over `FCBody_SS`, `train_continualworld.py`; branch
// `maskri_d_for_cw10` 1941e08 for the binary variant).
//
// The network of rl/gaussian/gaussian_actor_critic.h with every layer — actor and critic bodies
// and the mean, value and log-std heads — a bias-free MaskedLinear over a frozen signed-constant
// backbone with per-task scores (and, for LC/BLC, per-layer β). The reference's Continual World
// runs use the continuous mask S·1[S ≥ 0] everywhere (Mask RI_C, LC, BLC: `discrete_mask=False`);
// its `maskri_d_for_cw10` branch switches every layer to the binary mask (Mask RI_D). The log std
// is the clamped output of the masked head (there is no state-independent variant for masks).
#ifndef NEUROMOD_SYSTEMS_MASKS_MASK_GAUSSIAN_NETWORK_H_
#define NEUROMOD_SYSTEMS_MASKS_MASK_GAUSSIAN_NETWORK_H_

#include <ATen/core/Generator.h>

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "neuromod/core/config.h"
#include "neuromod/nn/masked_linear.h"
#include "neuromod/rl/gaussian/gaussian_actor_critic.h"

namespace neuromod::systems::masks {

class MaskGaussianActorCriticImpl : public rl::GaussianActorCriticImpl {
 public:
  // `net.log_std()` must be kHead. Layers draw from `generator` in the order actor body, critic
  // body, mean, value, log std.
  MaskGaussianActorCriticImpl(const rl::GaussianNetOptions& net, const nn::MaskedLayerOptions& mask,
                              at::Generator generator);
  rl::GaussianOutput Forward(const torch::Tensor& encoded_obs) override;
  void SetTask(int task_index, bool new_task) override;
  void EndTask() override;
  // The current task's scores and β of every layer.
  std::vector<torch::Tensor> TrainableParameters() override;

  const std::vector<std::pair<std::string, nn::MaskedLinear>>& layers() const { return layers_; }
  int task() const { return task_; }

 private:
  rl::GaussianNetOptions net_;
  std::vector<std::pair<std::string, nn::MaskedLinear>> layers_;
  size_t body_layers_ = 0;  // per body
  int task_ = 0;
};
TORCH_MODULE(MaskGaussianActorCritic);

// MaskAgent::Analysis's figures for this network (per layer: softmax(β) per task, fraction of
// nonzero mask entries, bytes per task, pairwise Hamming distances of the masks' supports) over
// the tasks with `seen[t]`.
Json MaskGaussianAnalysis(const MaskGaussianActorCriticImpl& net, const std::vector<uint8_t>& seen);

}  // namespace neuromod::systems::masks

#endif  // NEUROMOD_SYSTEMS_MASKS_MASK_GAUSSIAN_NETWORK_H_
