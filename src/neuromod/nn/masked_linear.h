// Bias-free linear layer over a frozen signed-constant backbone modulated by per-task masks
// (thesis §5.3.2, §5.4; reference `MultitaskMaskLinear`): y = x · (W ⊙ g(S_eff))ᵀ, fan_in = in.
// Task selection, LC/BLC combination and consolidation live in MaskedLayer.
#ifndef NEUROMOD_NN_MASKED_LINEAR_H_
#define NEUROMOD_NN_MASKED_LINEAR_H_

#include <torch/nn/pimpl.h>

#include "neuromod/nn/masked_layer.h"

namespace neuromod::nn {

struct MaskedLinearOptions {
  MaskedLinearOptions(int64_t in_features, int64_t out_features)
      : in_features_(in_features), out_features_(out_features) {}
  TORCH_ARG(int64_t, in_features);
  TORCH_ARG(int64_t, out_features);
  TORCH_ARG(MaskedLayerOptions, mask) = {};
};

class MaskedLinearImpl : public MaskedLayer {
 public:
  MaskedLinearImpl(const MaskedLinearOptions& options, at::Generator generator);
  // x: [B, in] → [B, out].
  torch::Tensor forward(const torch::Tensor& x);
  const MaskedLinearOptions& linear_options() const { return linear_options_; }

 private:
  MaskedLinearOptions linear_options_;
};
TORCH_MODULE(MaskedLinear);

}  // namespace neuromod::nn

#endif  // NEUROMOD_NN_MASKED_LINEAR_H_
