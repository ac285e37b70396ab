#include "neuromod/rl/sac/tanh_gaussian_policy.h"

#include <cmath>

#include "neuromod/nn/libtorch.h"
#include "neuromod/rl/sac/rlkit_mlp.h"

namespace neuromod::rl::sac {

torch::Tensor TanhGaussianLogProb(const torch::Tensor& pre_tanh, const torch::Tensor& mean,
                                  const torch::Tensor& log_std) {
  // torch.distributions.Normal.log_prob: −(u − μ)²/(2σ²) − log σ − log √(2π).
  const torch::Tensor var = torch::exp(2.0 * log_std);
  const torch::Tensor normal =
      -(pre_tanh - mean).pow(2) / (2.0 * var) - log_std - 0.5 * std::log(2.0 * M_PI);
  const torch::Tensor action = torch::tanh(pre_tanh);
  const torch::Tensor correction = torch::log(1.0 - action * action + kTanhEpsilon);
  return (normal - correction).sum(1, /*keepdim=*/true);
}

namespace {
// u = μ + σ ε, a = tanh u, log π(a) (rlkit's TanhNormal.rsample + log_prob).
void Reparameterise(TanhGaussianOutput& out, const torch::Tensor& eps) {
  out.pre_tanh = out.mean + torch::exp(out.log_std) * eps;
  out.action = torch::tanh(out.pre_tanh);
  out.log_prob = TanhGaussianLogProb(out.pre_tanh, out.mean, out.log_std);
}
}  // namespace

nn::NMLinear MakeNMHiddenLayer(int64_t in, int64_t out, int64_t nm_size, at::Generator& generator,
                               double bias_value) {
  nn::NMLinear layer(nn::NMLinearOptions(in, out, nm_size).gate(nn::NMGate::kSoft), generator);
  torch::NoGradGuard no_grad;
  // NMMlp: hidden_init on std, in_nm, out_nm weights (in that order), then the biases filled.
  for (torch::nn::Linear* sub : {&layer->std_layer, &layer->in_nm, &layer->out_nm}) {
    FaninInit((*sub)->weight, generator);
  }
  for (torch::nn::Linear* sub : {&layer->std_layer, &layer->in_nm, &layer->out_nm}) {
    (*sub)->bias.fill_(bias_value);
  }
  return layer;
}

TanhGaussianPolicyImpl::TanhGaussianPolicyImpl(const TanhGaussianPolicyOptions& options,
                                               at::Generator generator)
    : options_(options) {
  int64_t in = options.input_size();
  for (size_t i = 0; i < options.hidden_sizes().size(); ++i) {
    const int64_t out = options.hidden_sizes()[i];
    const std::string name = "fc" + std::to_string(i);
    if (options.nm_size() > 0) {
      nm_hidden_.push_back(
          register_module(name, MakeNMHiddenLayer(in, out, options.nm_size(), generator)));
    } else {
      hidden_.push_back(register_module(name, MakeHiddenLinear(in, out, generator)));
    }
    in = out;
  }
  mean_ = register_module("last_fc",
                          MakeLastLinear(in, options.action_dim(), options.init_w(), generator));
  log_std_ = register_module("last_fc_log_std",
                             MakeLastLinear(in, options.action_dim(), options.init_w(), generator));
}

torch::Tensor TanhGaussianPolicyImpl::Trunk(const torch::Tensor& input) {
  torch::Tensor h = input;
  for (auto& layer : hidden_) h = torch::relu(layer(h));
  for (auto& layer : nm_hidden_) h = layer(h);  // NMLinear's output is already ReLU(a ⊙ g)
  return h;
}

TanhGaussianOutput TanhGaussianPolicyImpl::forward(const torch::Tensor& input,
                                                   at::Generator& generator, bool deterministic) {
  const torch::Tensor h = Trunk(input);
  TanhGaussianOutput out;
  out.mean = mean_(h);
  out.log_std = torch::clamp(log_std_(h), kLogStdMin, kLogStdMax);
  if (deterministic) {
    out.action = torch::tanh(out.mean);
    return out;
  }
  // ε from the (CPU) generator, moved to the network's device (a no-op on the CPU).
  const torch::Tensor eps =
      at::normal(0.0, 1.0, out.mean.sizes(), generator, out.mean.options().device(torch::kCPU));
  Reparameterise(out, eps.to(out.mean.device()));
  return out;
}

TanhGaussianOutput TanhGaussianPolicyImpl::ForwardWithNoise(const torch::Tensor& input,
                                                            const torch::Tensor& eps) {
  const torch::Tensor h = Trunk(input);
  TanhGaussianOutput out;
  out.mean = mean_(h);
  out.log_std = torch::clamp(log_std_(h), kLogStdMin, kLogStdMax);
  Reparameterise(out, eps);
  return out;
}

}  // namespace neuromod::rl::sac
