#include "neuromod/systems/metarl/cavia/policy.h"

#include <torch/nn/functional.h>

#include <cstring>

#include "neuromod/core/error.h"
#include "neuromod/nn/libtorch.h"
#include "neuromod/nn/nm_linear.h"

namespace neuromod::metarl {

MetaPolicyImpl::MetaPolicyImpl(const MlpSpec& spec, at::Generator generator) : layout_(spec) {
  torch::NoGradGuard no_grad;
  // Parameters are registered flat under their reference names ("layer1.std.weight", ...) so the
  // state dict matches the reference's; initialisation order is the layout order, weights
  // Xavier-uniform, biases zero, the log-std init_log_std.
  for (const ParameterSlot& slot : layout_.slots()) {
    torch::Tensor t = torch::zeros(slot.shape);
    if (slot.shape.size() == 2) nn::XavierUniformInit(t, generator);
    if (slot.name == "sigma") t.fill_(spec.init_log_std);
    std::string name = slot.name;
    std::replace(name.begin(), name.end(), '.', '_');  // LibTorch names may not contain dots
    ordered_.push_back(register_parameter(name, t));
  }
}

std::vector<torch::Tensor> MetaPolicyImpl::OwnTensors() const { return ordered_; }

std::vector<torch::Tensor> MetaPolicyImpl::Views(const torch::Tensor& theta) const {
  NEUROMOD_CHECK(theta.dim() == 1 && theta.size(0) == layout_.size(), "policy: theta has ",
                 theta.numel(), " values, the layout ", layout_.size());
  std::vector<torch::Tensor> views;
  for (const ParameterSlot& slot : layout_.slots()) {
    views.push_back(theta.narrow(0, slot.offset, slot.numel()).view(slot.shape));
  }
  return views;
}

PolicyForward MetaPolicyImpl::Run(const torch::Tensor& obs, const torch::Tensor& context,
                                  const std::vector<torch::Tensor>& p, bool keep_activities) const {
  namespace F = torch::nn::functional;
  const MlpSpec& s = layout_.spec();
  NEUROMOD_CHECK(obs.dim() == 2 && obs.size(1) == s.obs_dim, "policy: obs must be [rows, ",
                 s.obs_dim, "]");
  torch::Tensor x = obs;
  if (s.context_dim > 0) {
    NEUROMOD_CHECK(context.defined() && context.size(-1) == s.context_dim,
                   "policy: the context must have ", s.context_dim, " values");
    const torch::Tensor c =
        context.dim() == 1 ? context.unsqueeze(0).expand({obs.size(0), s.context_dim}) : context;
    x = torch::cat({obs, c}, 1);
  }
  PolicyForward out;
  size_t k = 0;
  for (size_t l = 0; l < layout_.hidden().size(); ++l) {
    LayerActivities act;
    if (s.neuromodulated()) {
      const nn::NMLinearParameters np{p[k], p[k + 1], p[k + 2], p[k + 3], p[k + 4], p[k + 5]};
      k += 6;
      const auto nm = nn::NMLinearForward(x, np, s.gate, s.hard_gradient);
      act = {nm.a, nm.h_m, nm.g, nm.y};
    } else {
      act.a = F::linear(x, p[k], p[k + 1]);
      act.y = torch::relu(act.a);
      k += 2;
    }
    x = act.y;
    if (keep_activities) out.layers.push_back(act);
  }
  const torch::Tensor head = F::linear(x, p[k], p[k + 1]);
  if (s.head == HeadKind::kGaussian) {
    out.distribution =
        rl::ActionDistribution::Gaussian(head, torch::clamp_min(p[k + 2], s.min_log_std));
  } else {
    out.distribution = rl::ActionDistribution::Categorical(head);
  }
  return out;
}

rl::ActionDistribution MetaPolicyImpl::Forward(const torch::Tensor& obs,
                                               const torch::Tensor& context) {
  return Run(obs, context, OwnTensors(), false).distribution;
}

rl::ActionDistribution MetaPolicyImpl::Forward(const torch::Tensor& obs,
                                               const torch::Tensor& context,
                                               const torch::Tensor& theta) {
  return Run(obs, context, Views(theta), false).distribution;
}

PolicyForward MetaPolicyImpl::ForwardWithActivities(const torch::Tensor& obs,
                                                    const torch::Tensor& context,
                                                    const torch::Tensor& theta) {
  return Run(obs, context, theta.defined() ? Views(theta) : OwnTensors(), true);
}

torch::Tensor MetaPolicyImpl::FlatParameters() const {
  std::vector<torch::Tensor> flat;
  for (const auto& t : ordered_) flat.push_back(t.detach().reshape({-1}));
  return torch::cat(flat);
}

void MetaPolicyImpl::SetFlatParameters(const torch::Tensor& theta) {
  const torch::Tensor t = theta.detach().to(torch::kFloat32).contiguous();
  NEUROMOD_CHECK(t.numel() == layout_.size(), "policy: theta has ", t.numel(), " values");
  CopyParametersFrom(t.data_ptr<float>());
}

void MetaPolicyImpl::CopyParametersTo(float* theta) const {
  for (size_t i = 0; i < ordered_.size(); ++i) {
    const ParameterSlot& slot = layout_.slots()[i];
    const torch::Tensor t = ordered_[i].detach().contiguous();
    std::memcpy(theta + slot.offset, t.data_ptr<float>(), sizeof(float) * slot.numel());
  }
}

void MetaPolicyImpl::CopyParametersFrom(const float* theta) {
  torch::NoGradGuard no_grad;
  for (size_t i = 0; i < ordered_.size(); ++i) {
    const ParameterSlot& slot = layout_.slots()[i];
    ordered_[i].copy_(
        torch::from_blob(const_cast<float*>(theta + slot.offset), slot.shape, torch::kFloat32));
  }
}

}  // namespace neuromod::metarl
