#include "neuromod/rl/networks.h"

#include <torch/torch.h>

#include <string>

#include "neuromod/core/error.h"

namespace neuromod::rl {

void OrthogonalInit(torch::Tensor& weight, double gain, at::Generator generator) {
  torch::NoGradGuard no_grad;
  const int64_t rows = weight.size(0);
  const int64_t cols = weight.numel() / rows;
  torch::Tensor flat = torch::empty({rows, cols}).normal_(0.0, 1.0, generator);
  if (rows < cols) flat = flat.t();
  auto [q, r] = torch::linalg_qr(flat);
  q = q * torch::diagonal(r, 0).sign();
  if (rows < cols) q = q.t();
  weight.view_as(q).copy_(q);
  weight.mul_(gain);
}

namespace {
torch::nn::Linear MakeLinear(int64_t in, int64_t out, double scale, at::Generator& gen) {
  torch::nn::Linear layer(torch::nn::LinearOptions(in, out));
  OrthogonalInit(layer->weight, scale, gen);
  torch::NoGradGuard no_grad;
  layer->bias.zero_();
  return layer;
}
std::string HeadName(const char* base, int head, int num_heads) {
  std::string name(base);
  if (num_heads > 1) {
    name.push_back('_');
    name.append(std::to_string(head));
  }
  return name;
}
}  // namespace

CategoricalActorCriticNetImpl::CategoricalActorCriticNetImpl(const ActorCriticNetOptions& options,
                                                             at::Generator generator)
    : options_(options) {
  NEUROMOD_CHECK(!options.hidden_sizes().empty(), "the trunk needs at least one hidden layer");
  NEUROMOD_CHECK(options.num_heads() >= 1, "num_heads must be >= 1");
  int64_t in = options.input_dim();
  for (size_t i = 0; i < options.hidden_sizes().size(); ++i) {
    const int64_t out = options.hidden_sizes()[i];
    trunk_.push_back(
        register_module("trunk_" + std::to_string(i), MakeLinear(in, out, 1.0, generator)));
    in = out;
  }
  for (int h = 0; h < options.num_heads(); ++h) {
    actor_heads_.push_back(register_module(
        HeadName("actor", h, options.num_heads()),
        MakeLinear(in, options.num_actions(), options.head_init_scale(), generator)));
    value_heads_.push_back(
        register_module(HeadName("value", h, options.num_heads()),
                        MakeLinear(in, 1, options.head_init_scale(), generator)));
  }
}

void CategoricalActorCriticNetImpl::SetTask(int task_index, bool new_task) {
  if (options_.num_heads() == 1) return;
  NEUROMOD_CHECK(task_index >= 0 && task_index < options_.num_heads(), "head ", task_index,
                 " out of range");
  head_ = task_index;
}

ActorCriticOutput CategoricalActorCriticNetImpl::Forward(const torch::Tensor& encoded_obs) {
  torch::Tensor h = encoded_obs;
  for (auto& layer : trunk_) h = torch::relu(layer->forward(h));
  auto& actor = actor_heads_[static_cast<size_t>(head_)];
  auto& value = value_heads_[static_cast<size_t>(head_)];
  return {actor->forward(h), value->forward(h).squeeze(-1)};
}

}  // namespace neuromod::rl
