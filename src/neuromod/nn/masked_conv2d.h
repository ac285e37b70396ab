// Bias-free 2-D convolution over a frozen signed-constant backbone modulated by per-task masks
// (thesis §5.9.3 ProcGen network; mask-lrl-procgen `mask_utils.py`): fan_in = C_in · k_h · k_w,
// y = conv2d(x, W ⊙ g(S_eff)). Task selection, LC/BLC and consolidation live in MaskedLayer.
#ifndef NEUROMOD_NN_MASKED_CONV2D_H_
#define NEUROMOD_NN_MASKED_CONV2D_H_

#include <torch/nn/pimpl.h>

#include "neuromod/nn/masked_layer.h"

namespace neuromod::nn {

struct MaskedConv2dOptions {
  MaskedConv2dOptions(int64_t in_channels, int64_t out_channels, int64_t kernel_size)
      : in_channels_(in_channels), out_channels_(out_channels), kernel_size_(kernel_size) {}
  TORCH_ARG(int64_t, in_channels);
  TORCH_ARG(int64_t, out_channels);
  TORCH_ARG(int64_t, kernel_size);  // square kernels
  TORCH_ARG(int64_t, stride) = 1;
  TORCH_ARG(int64_t, padding) = 0;
  TORCH_ARG(MaskedLayerOptions, mask) = {};
};

class MaskedConv2dImpl : public MaskedLayer {
 public:
  MaskedConv2dImpl(const MaskedConv2dOptions& options, at::Generator generator);
  // x: [B, C_in, H, W] → [B, C_out, H', W'].
  torch::Tensor forward(const torch::Tensor& x);
  const MaskedConv2dOptions& conv_options() const { return conv_options_; }

 private:
  MaskedConv2dOptions conv_options_;
};
TORCH_MODULE(MaskedConv2d);

}  // namespace neuromod::nn

#endif  // NEUROMOD_NN_MASKED_CONV2D_H_
