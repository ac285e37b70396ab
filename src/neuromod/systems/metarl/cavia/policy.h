// The SPN / NPN meta-RL policies of thesis Ch. 4 as a LibTorch module (see mlp_layout.h for the
// architecture and the reference it follows). The module owns the parameters (initialised as the
// reference's `weight_init`: Xavier-uniform weights and zero biases from the caller's generator,
// layer by layer; log-std 0) and gives the differentiable forward pass used by the autograd
// reference path and the representation analysis; training itself runs on the flat parameter
// vector through the hand-differentiated engine (mlp_engine.h), which reads the same layout.
//
// `Forward` accepts explicit flat parameters θ [P] (e.g. CAVIA's θ with an adapted context, or
// MAML's adapted θ'): the layers then read views of θ, so gradients flow to θ. The context is
// concatenated after the observation at layer 1 only; it is one vector for every row or one per
// row.
#ifndef NEUROMOD_SYSTEMS_METARL_CAVIA_POLICY_H_
#define NEUROMOD_SYSTEMS_METARL_CAVIA_POLICY_H_

#include <ATen/core/Generator.h>
#include <torch/nn/module.h>
#include <torch/nn/pimpl.h>

#include <vector>

#include "neuromod/rl/distributions.h"
#include "neuromod/systems/metarl/engine/mlp_layout.h"

namespace neuromod::metarl {

// One hidden layer's activities for a batch of rows ([rows, features] each). Plain layers fill
// `a` (pre-activation) and `y`; NM layers also `h_m` (ReLU(W_g x + b_g), the thesis's g) and `g`
// (the gate, the thesis's h^m).
struct LayerActivities {
  torch::Tensor a, h_m, g, y;
};

struct PolicyForward {
  rl::ActionDistribution distribution;
  std::vector<LayerActivities> layers;  // filled by ForwardWithActivities
};

class MetaPolicyImpl : public torch::nn::Module {
 public:
  MetaPolicyImpl(const MlpSpec& spec, at::Generator generator);

  const MlpLayout& layout() const { return layout_; }
  int64_t num_parameters() const { return layout_.size(); }

  // obs [rows, obs_dim] float; context [context_dim] or [rows, context_dim] (ignored when the
  // network has no context). Uses the module's own parameters.
  rl::ActionDistribution Forward(const torch::Tensor& obs, const torch::Tensor& context);
  // The same with the parameters read from the flat vector `theta` [P].
  rl::ActionDistribution Forward(const torch::Tensor& obs, const torch::Tensor& context,
                                 const torch::Tensor& theta);
  PolicyForward ForwardWithActivities(const torch::Tensor& obs, const torch::Tensor& context,
                                      const torch::Tensor& theta);

  // The parameters as one flat [P] vector in layout order (a detached copy), and back.
  torch::Tensor FlatParameters() const;
  void SetFlatParameters(const torch::Tensor& theta);
  void CopyParametersTo(float* theta) const;
  void CopyParametersFrom(const float* theta);

 private:
  // The module's parameter tensors in layout order.
  std::vector<torch::Tensor> OwnTensors() const;
  // Views of theta in layout order.
  std::vector<torch::Tensor> Views(const torch::Tensor& theta) const;
  PolicyForward Run(const torch::Tensor& obs, const torch::Tensor& context,
                    const std::vector<torch::Tensor>& p, bool keep_activities) const;

  MlpLayout layout_;
  std::vector<torch::Tensor> ordered_;  // registered parameters in layout order
};
TORCH_MODULE(MetaPolicy);

}  // namespace neuromod::metarl

#endif  // NEUROMOD_SYSTEMS_METARL_CAVIA_POLICY_H_
