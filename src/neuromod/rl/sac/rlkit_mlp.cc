#include "neuromod/rl/sac/rlkit_mlp.h"

#include <cmath>

#include "neuromod/core/error.h"
#include "neuromod/nn/libtorch.h"

namespace neuromod::rl::sac {

void FaninInit(torch::Tensor& weight, at::Generator& generator) {
  const double bound = 1.0 / std::sqrt(static_cast<double>(weight.size(0)));
  UniformInit(weight, bound, generator);
}

void UniformInit(torch::Tensor& tensor, double bound, at::Generator& generator) {
  torch::NoGradGuard no_grad;
  tensor.uniform_(-bound, bound, generator);
}

torch::nn::Linear MakeHiddenLinear(int64_t in, int64_t out, at::Generator& generator,
                                   double bias_value) {
  torch::nn::Linear layer(torch::nn::LinearOptions(in, out));
  FaninInit(layer->weight, generator);
  torch::NoGradGuard no_grad;
  layer->bias.fill_(bias_value);
  return layer;
}

torch::nn::Linear MakeLastLinear(int64_t in, int64_t out, double init_w, at::Generator& generator) {
  torch::nn::Linear layer(torch::nn::LinearOptions(in, out));
  UniformInit(layer->weight, init_w, generator);
  UniformInit(layer->bias, init_w, generator);
  return layer;
}

RlkitMlpImpl::RlkitMlpImpl(const RlkitMlpOptions& options, at::Generator generator)
    : options_(options) {
  int64_t in = options.input_size();
  for (size_t i = 0; i < options.hidden_sizes().size(); ++i) {
    const int64_t out = options.hidden_sizes()[i];
    hidden_.push_back(register_module("fc" + std::to_string(i),
                                      MakeHiddenLinear(in, out, generator, options.bias_value())));
    in = out;
  }
  last_ = register_module("last_fc",
                          MakeLastLinear(in, options.output_size(), options.init_w(), generator));
}

torch::Tensor RlkitMlpImpl::forward(const torch::Tensor& input) {
  torch::Tensor h = input;
  for (auto& layer : hidden_) h = torch::relu(layer(h));
  return last_(h);
}

void SoftUpdate(torch::nn::Module& source, torch::nn::Module& target, double tau) {
  torch::NoGradGuard no_grad;
  auto src = source.parameters();
  auto dst = target.parameters();
  if (src.size() != dst.size()) throw UsageError("SoftUpdate: parameter lists differ");
  for (size_t i = 0; i < src.size(); ++i) {
    // rlkit: target.data * (1 - tau) + param.data * tau, in that order.
    dst[i].copy_(dst[i] * (1.0 - tau) + src[i] * tau);
  }
}

void HardUpdate(torch::nn::Module& source, torch::nn::Module& target) {
  torch::NoGradGuard no_grad;
  auto src = source.parameters();
  auto dst = target.parameters();
  if (src.size() != dst.size()) throw UsageError("HardUpdate: parameter lists differ");
  for (size_t i = 0; i < src.size(); ++i) dst[i].copy_(src[i]);
}

}  // namespace neuromod::rl::sac
