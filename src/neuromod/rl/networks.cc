#include "neuromod/rl/networks.h"

#include <string>

#include "neuromod/core/error.h"
#include "neuromod/nn/libtorch.h"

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

torch::nn::Linear OrthogonalLinear(int64_t in, int64_t out, double gain, at::Generator& gen) {
  torch::nn::Linear layer(torch::nn::LinearOptions(in, out));
  OrthogonalInit(layer->weight, gain, gen);
  torch::NoGradGuard no_grad;
  layer->bias.zero_();
  return layer;
}

namespace {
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
        register_module("trunk_" + std::to_string(i), OrthogonalLinear(in, out, 1.0, generator)));
    in = out;
  }
  for (int h = 0; h < options.num_heads(); ++h) {
    actor_heads_.push_back(register_module(
        HeadName("actor", h, options.num_heads()),
        OrthogonalLinear(in, options.num_actions(), options.head_init_scale(), generator)));
    value_heads_.push_back(
        register_module(HeadName("value", h, options.num_heads()),
                        OrthogonalLinear(in, 1, options.head_init_scale(), generator)));
  }
  auto fused = [this](const torch::nn::Linear& layer) {
    fused_layers_.push_back(std::make_unique<nn::DenseFusedLayer>(layer->weight, layer->bias));
    return static_cast<nn::FusedLayer*>(fused_layers_.back().get());
  };
  std::vector<nn::FusedLayer*> trunk;
  for (const auto& layer : trunk_) trunk.push_back(fused(layer));
  for (int h = 0; h < options.num_heads(); ++h) {
    fused(actor_heads_[static_cast<size_t>(h)]);
    fused(value_heads_[static_cast<size_t>(h)]);
  }
  fused_ = std::make_unique<nn::FusedMlp>(std::move(trunk), FusedHeads());
}

std::vector<nn::FusedLayer*> CategoricalActorCriticNetImpl::FusedHeads() const {
  const size_t first = trunk_.size() + 2 * static_cast<size_t>(head_);
  return {fused_layers_[first].get(), fused_layers_[first + 1].get()};
}

void CategoricalActorCriticNetImpl::ManualForward(const float* encoded, int64_t batch,
                                                  float* logits, float* value) {
  float* outputs[2] = {logits, value};
  fused_->Forward(encoded, batch, outputs);
}

void CategoricalActorCriticNetImpl::ManualBackward(const float* grad_logits,
                                                   const float* grad_value) {
  const float* grads[2] = {grad_logits, grad_value};
  fused_->Backward(grads);
}

void CategoricalActorCriticNetImpl::SetTask(int task_index, bool new_task) {
  if (options_.num_heads() == 1) return;
  NEUROMOD_CHECK(task_index >= 0 && task_index < options_.num_heads(), "head ", task_index,
                 " out of range");
  if (head_ == task_index) return;
  head_ = task_index;
  fused_->SetHeads(FusedHeads());
}

ActorCriticOutput CategoricalActorCriticNetImpl::Forward(const torch::Tensor& encoded_obs) {
  torch::Tensor h = encoded_obs;
  for (auto& layer : trunk_) h = torch::relu(layer->forward(h));
  auto& actor = actor_heads_[static_cast<size_t>(head_)];
  auto& value = value_heads_[static_cast<size_t>(head_)];
  return {actor->forward(h), value->forward(h).squeeze(-1)};
}

}  // namespace neuromod::rl
