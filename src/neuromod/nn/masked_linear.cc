#include "neuromod/nn/masked_linear.h"

#include "neuromod/nn/libtorch.h"

namespace neuromod::nn {

MaskedLinearImpl::MaskedLinearImpl(const MaskedLinearOptions& options, at::Generator generator)
    : MaskedLayer({options.out_features(), options.in_features()}, options.in_features(),
                  options.mask(), std::move(generator)),
      linear_options_(options) {}

torch::Tensor MaskedLinearImpl::forward(const torch::Tensor& x) {
  return torch::mm(x, EffectiveWeight().t());
}

}  // namespace neuromod::nn
