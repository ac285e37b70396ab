#include "neuromod/systems/masks/mask_network.h"

#include "neuromod/core/error.h"
#include "neuromod/nn/libtorch.h"

namespace neuromod::systems::masks {

MaskActorCriticNetImpl::MaskActorCriticNetImpl(const MaskNetOptions& options,
                                               at::Generator generator)
    : options_(options) {
  NEUROMOD_CHECK(!options.hidden_sizes().empty(), "the trunk needs at least one hidden layer");
  int64_t in = options.input_dim();
  auto add = [&](const std::string& name, int64_t from, int64_t to) {
    nn::MaskedLinear layer(nn::MaskedLinearOptions(from, to).mask(options.mask()), generator);
    layers_.emplace_back(name, register_module(name, layer));
  };
  for (size_t i = 0; i < options.hidden_sizes().size(); ++i) {
    add("trunk_" + std::to_string(i), in, options.hidden_sizes()[i]);
    in = options.hidden_sizes()[i];
  }
  add("actor", in, options.num_actions());
  add("value", in, 1);
  std::vector<nn::MaskedLayer*> trunk, heads;
  for (size_t i = 0; i < layers_.size(); ++i) {
    (i + 2 < layers_.size() ? trunk : heads).push_back(layers_[i].second.get());
  }
  fused_ = std::make_unique<nn::FusedMaskedMlp>(std::move(trunk), std::move(heads));
}

void MaskActorCriticNetImpl::ManualForward(const float* encoded, int64_t batch, float* logits,
                                           float* value) {
  float* outputs[2] = {logits, value};
  fused_->Forward(encoded, batch, outputs);
}

void MaskActorCriticNetImpl::ManualBackward(const float* grad_logits, const float* grad_value) {
  const float* grads[2] = {grad_logits, grad_value};
  fused_->Backward(grads);
}

rl::ActorCriticOutput MaskActorCriticNetImpl::Forward(const torch::Tensor& encoded_obs) {
  torch::Tensor h = encoded_obs;
  const size_t trunk = layers_.size() - 2;
  for (size_t i = 0; i < trunk; ++i) h = torch::relu(layers_[i].second->forward(h));
  return {layers_[trunk].second->forward(h), layers_[trunk + 1].second->forward(h).squeeze(-1)};
}

void MaskActorCriticNetImpl::SetTask(int task_index, bool new_task) {
  task_ = task_index;
  for (auto& [name, layer] : layers_) layer->SetTask(task_index, new_task);
}

void MaskActorCriticNetImpl::EndTask() {
  for (auto& [name, layer] : layers_) layer->EndTask();
}

std::vector<torch::Tensor> MaskActorCriticNetImpl::TrainableParameters() {
  std::vector<torch::Tensor> out;
  for (auto& [name, layer] : layers_) {
    for (auto& p : layer->CurrentTrainableParameters()) out.push_back(p);
  }
  return out;
}

int64_t MaskActorCriticNetImpl::mask_bytes_per_task() const {
  int64_t total = 0;
  for (const auto& [name, layer] : layers_) total += layer->mask_bytes_per_task();
  return total;
}

int MaskActorCriticNetImpl::num_tasks_learned() const {
  return layers_.front().second->num_tasks_learned();
}

}  // namespace neuromod::systems::masks
