#include "neuromod/nn/nm_linear.h"

#include <torch/nn/functional.h>

#include <cmath>

#include "neuromod/core/error.h"
#include "neuromod/nn/libtorch.h"

namespace neuromod::nn {

NMLinearActivities NMLinearForward(const torch::Tensor& x, const NMLinearParameters& p, NMGate gate,
                                   HardGateGradient hard_gradient) {
  namespace F = torch::nn::functional;
  NMLinearActivities out;
  out.a = F::linear(x, p.std_weight, p.std_bias);
  out.h_m = torch::relu(F::linear(x, p.in_nm_weight, p.in_nm_bias));
  const torch::Tensor soft = torch::tanh(F::linear(out.h_m, p.out_nm_weight, p.out_nm_bias));
  if (gate == NMGate::kSoft) {
    out.g = soft;
  } else {
    // sign() has an exactly zero derivative, and where() passes the gradient of the kept
    // entries through to it: W_g, W_m and their biases get zero gradients, as in the reference
    // (`sign_ = torch.sign(sign_); sign_[sign_ == 0.] = 1.`).
    const torch::Tensor sign = torch::sign(soft);
    const torch::Tensor hard = torch::where(sign == 0, torch::ones_like(sign), sign);
    out.g = hard_gradient == HardGateGradient::kZero ? hard : soft + (hard - soft).detach();
  }
  out.y = torch::relu(out.a * out.g);
  return out;
}

void XavierUniformInit(torch::Tensor& weight, at::Generator generator) {
  torch::NoGradGuard no_grad;
  NEUROMOD_CHECK(weight.dim() == 2, "Xavier init expects a [out, in] weight");
  const double fan_out = static_cast<double>(weight.size(0));
  const double fan_in = static_cast<double>(weight.size(1));
  const double bound = std::sqrt(6.0 / (fan_in + fan_out));
  weight.uniform_(-bound, bound, generator);
}

NMLinearImpl::NMLinearImpl(const NMLinearOptions& options, at::Generator generator)
    : options_(options) {
  reset();
  ResetParameters(generator);
}

void NMLinearImpl::reset() {
  const auto& o = options_;
  NEUROMOD_CHECK(o.in_features() > 0 && o.out_features() > 0 && o.nm_features() > 0,
                 "NMLinear sizes must be positive (in ", o.in_features(), ", out ",
                 o.out_features(), ", nm ", o.nm_features(), ")");
  std_layer = register_module(
      "std", torch::nn::Linear(torch::nn::LinearOptions(o.in_features(), o.out_features())));
  in_nm = register_module(
      "in_nm", torch::nn::Linear(torch::nn::LinearOptions(o.in_features(), o.nm_features())));
  out_nm = register_module(
      "out_nm", torch::nn::Linear(torch::nn::LinearOptions(o.nm_features(), o.out_features())));
}

void NMLinearImpl::ResetParameters(at::Generator generator) {
  torch::NoGradGuard no_grad;
  for (auto* layer : {&std_layer, &in_nm, &out_nm}) {
    XavierUniformInit((*layer)->weight, generator);
    (*layer)->bias.zero_();
  }
}

NMLinearActivities NMLinearImpl::ForwardActivities(const torch::Tensor& x) {
  return NMLinearForward(x, parameters_struct(), options_.gate(), options_.hard_gradient());
}

NMLinearParameters NMLinearImpl::parameters_struct() const {
  return {std_layer->weight, std_layer->bias, in_nm->weight,
          in_nm->bias,       out_nm->weight,  out_nm->bias};
}

}  // namespace neuromod::nn
