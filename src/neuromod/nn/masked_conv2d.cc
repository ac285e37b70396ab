#include "neuromod/nn/masked_conv2d.h"

#include "neuromod/nn/libtorch.h"

namespace neuromod::nn {

MaskedConv2dImpl::MaskedConv2dImpl(const MaskedConv2dOptions& options, at::Generator generator)
    : MaskedLayer({options.out_channels(), options.in_channels(), options.kernel_size(),
                   options.kernel_size()},
                  options.in_channels() * options.kernel_size() * options.kernel_size(),
                  options.mask(), std::move(generator)),
      conv_options_(options) {}

torch::Tensor MaskedConv2dImpl::forward(const torch::Tensor& x) {
  return torch::conv2d(x, EffectiveWeight(), {}, conv_options_.stride(), conv_options_.padding());
}

}  // namespace neuromod::nn
