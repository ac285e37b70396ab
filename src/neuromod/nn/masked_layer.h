// The multitask mask state one masked layer holds (thesis §5.4.1–5.4.2, reference
// `MultitaskMaskLinear`): a frozen backbone, one score tensor per task and, for Mask LC/BLC,
// a per-layer β ∈ R^{T×T} of linear-combination coefficients.
//
// Backbone ("signed Kaiming constant", §5.9.3): W = sign(W0)·√2/√fan_in with W0 ~ U(±1/√fan_in);
// scores S_t ~ U(±1/√fan_in); generator draws in the order W0, S_0 .. S_{T-1}. For a new task
// t > 0 under LC/BLC, S_eff = Σ_{j≤t} softmax(β[t, 0..t])_j S_j with S_{j<t} detached, so only S_t
// and β[t, ·] learn; task 0 and tasks already learned use their own scores. `EndTask` writes S_eff
// into S_t (consolidation) and marks the task learned. Previous scores never change.
// MaskedLinear and MaskedConv2d add the forward pass over `EffectiveWeight()`.
#ifndef NEUROMOD_NN_MASKED_LAYER_H_
#define NEUROMOD_NN_MASKED_LAYER_H_

#include <ATen/core/Generator.h>
#include <torch/arg.h>
#include <torch/nn/module.h>

#include <cstdint>
#include <vector>

#include "neuromod/nn/mask_ops.h"

namespace neuromod::nn {

struct MaskedLayerOptions {
  TORCH_ARG(int, num_tasks) = 1;
  TORCH_ARG(MaskType, mask_type) = MaskType::kBinary;
  TORCH_ARG(MaskCombination, combination) = MaskCombination::kRandom;
  // Thesis Eq. 5.1 (S > 0) instead of the reference's S >= 0.
  TORCH_ARG(bool, strict_threshold) = false;
};

class MaskedLayer : public torch::nn::Module {
 public:
  // `weight_shape` is the backbone's shape ({out, in} or {out, in, kh, kw}); the generator is
  // drawn from in the order W0, S_0 .. S_{T-1}.
  MaskedLayer(std::vector<int64_t> weight_shape, int64_t fan_in, const MaskedLayerOptions& options,
              at::Generator generator);

  // Selects the scores used by the forward pass. `new_task` (first training of the task)
  // initialises β[task, 0..task] for LC/BLC. Also re-reads the learned-task count from its
  // buffer, which module load may have replaced.
  void SetTask(int task, bool new_task);
  // End of training on the current task: consolidation (LC/BLC, new task t > 0) and bookkeeping.
  void EndTask();

  // True if the current task's scores are a linear combination (LC/BLC, t > 0, not yet learned).
  bool UsesCombination() const;
  // The current task's (combined) scores, differentiable w.r.t. S_t and β.
  torch::Tensor EffectiveScores();
  // S_0 .. S_{t−1} of the current task t, detached and stacked as [t, numel] (rebuilt when they
  // change). Defined only while UsesCombination().
  const torch::Tensor& PreviousScores();
  // W ⊙ g(S_eff). Without grad mode it is cached until the scores, β or the task change.
  torch::Tensor EffectiveWeight();

  // g(S_task) of the stored scores (no gradient).
  torch::Tensor Mask(int task) const;
  // softmax(β[task, 0..task]) for LC/BLC tasks t > 0; {1} otherwise.
  std::vector<double> Coefficients(int task) const;
  // Parameters training on the current task updates: S_task, and β when combining.
  std::vector<torch::Tensor> CurrentTrainableParameters() const;

  int64_t mask_bytes_per_task() const {
    return MaskStorageBytes(weight_.numel(), options_.mask_type());
  }
  int64_t fan_in() const { return fan_in_; }
  int task() const { return task_; }
  int num_tasks_learned() const { return num_tasks_learned_; }
  const MaskedLayerOptions& options() const { return options_; }
  const torch::Tensor& weight() const { return weight_; }
  const std::vector<torch::Tensor>& scores() const { return scores_; }
  const torch::Tensor& beta() const { return beta_; }

 private:
  void RefreshPrevious();
  void SyncTasksLearned();

  MaskedLayerOptions options_;
  int64_t fan_in_;
  torch::Tensor weight_;               // frozen backbone (requires_grad = false)
  std::vector<torch::Tensor> scores_;  // S_0 .. S_{T-1}
  torch::Tensor beta_;                 // [T, T] (LC/BLC only)
  int task_ = 0;
  int num_tasks_learned_ = 0;
  torch::Tensor tasks_learned_;  // [1] int64 buffer mirroring num_tasks_learned_ (checkpointed)
  // Detached S_0 .. S_{t-1} stacked as [t, numel] for the combination (rebuilt if they change).
  torch::Tensor previous_;
  std::vector<int64_t> previous_versions_;
  int previous_task_ = -1;
  // No-grad cache of the effective weight.
  torch::Tensor cached_weight_;
  int cached_task_ = -1;
  int64_t cached_score_version_ = -1;
  int64_t cached_beta_version_ = -1;
  bool cached_combination_ = false;
};

}  // namespace neuromod::nn

#endif  // NEUROMOD_NN_MASKED_LAYER_H_
