#include "neuromod/systems/masks/mask_gaussian_network.h"

#include "neuromod/core/error.h"
#include "neuromod/nn/libtorch.h"
#include "neuromod/nn/mask_ops.h"

namespace neuromod::systems::masks {

MaskGaussianActorCriticImpl::MaskGaussianActorCriticImpl(const rl::GaussianNetOptions& net,
                                                         const nn::MaskedLayerOptions& mask,
                                                         at::Generator generator)
    : net_(net), body_layers_(net.hidden_sizes().size()) {
  NEUROMOD_CHECK(!net.hidden_sizes().empty(), "the bodies need at least one hidden layer");
  if (net.log_std() != rl::LogStdKind::kHead) {
    throw ConfigError(
        "continuous.log_std: 'parameter' is not available for the mask methods; allowed: head");
  }
  auto add = [&](const std::string& name, int64_t from, int64_t to) {
    nn::MaskedLinear layer(nn::MaskedLinearOptions(from, to).mask(mask), generator);
    layers_.emplace_back(name, register_module(name, layer));
  };
  for (const char* body : {"actor_body_", "critic_body_"}) {
    int64_t in = net.input_dim();
    for (size_t i = 0; i < body_layers_; ++i) {
      add(body + std::to_string(i), in, net.hidden_sizes()[i]);
      in = net.hidden_sizes()[i];
    }
  }
  const int64_t feature = net.hidden_sizes().back();
  add("mean", feature, net.action_dim());
  add("value", feature, 1);
  add("log_std", feature, net.action_dim());
}

rl::GaussianOutput MaskGaussianActorCriticImpl::Forward(const torch::Tensor& encoded_obs) {
  torch::Tensor a = encoded_obs, c = encoded_obs;
  for (size_t i = 0; i < body_layers_; ++i) {
    a = rl::Activate(layers_[i].second->forward(a), net_.activation());
    c = rl::Activate(layers_[body_layers_ + i].second->forward(c), net_.activation());
  }
  const size_t heads = 2 * body_layers_;
  return {
      layers_[heads].second->forward(a),
      torch::clamp(layers_[heads + 2].second->forward(a), net_.log_std_min(), net_.log_std_max()),
      layers_[heads + 1].second->forward(c).squeeze(-1)};
}

void MaskGaussianActorCriticImpl::SetTask(int task_index, bool new_task) {
  task_ = task_index;
  for (auto& [name, layer] : layers_) layer->SetTask(task_index, new_task);
}

void MaskGaussianActorCriticImpl::EndTask() {
  for (auto& [name, layer] : layers_) layer->EndTask();
}

std::vector<torch::Tensor> MaskGaussianActorCriticImpl::TrainableParameters() {
  std::vector<torch::Tensor> out;
  for (auto& [name, layer] : layers_) {
    for (auto& p : layer->CurrentTrainableParameters()) out.push_back(p);
  }
  return out;
}

Json MaskGaussianAnalysis(const MaskGaussianActorCriticImpl& net,
                          const std::vector<uint8_t>& seen) {
  Json out = Json::object();
  const auto& layers = net.layers();
  std::vector<int> tasks;
  for (size_t t = 0; t < seen.size(); ++t) {
    if (seen[t]) tasks.push_back(static_cast<int>(t));
  }
  const auto& first = layers.front().second->options();
  out["tasks"] = tasks;
  out["tasks_learned"] = layers.front().second->num_tasks_learned();
  int64_t bytes = 0;
  for (const auto& [name, layer] : layers) bytes += layer->mask_bytes_per_task();
  out["mask_bytes_per_task"] = bytes;
  out["combination"] = nn::MaskCombinationName(first.combination());
  out["mask_type"] = first.mask_type() == nn::MaskType::kBinary ? "binary" : "continuous";
  Json layer_list = Json::array();
  for (const auto& [name, layer] : layers) {
    Json l = Json::object();
    l["name"] = name;
    l["shape"] = layer->weight().sizes().vec();
    l["bytes_per_task"] = layer->mask_bytes_per_task();
    Json coeff = Json::array(), nonzero = Json::array(), hamming = Json::array();
    std::vector<torch::Tensor> masks;
    for (int t : tasks) {
      coeff.push_back(layer->Coefficients(t));
      masks.push_back(layer->Mask(t).ne(0));
      nonzero.push_back(masks.back().to(torch::kDouble).mean().item<double>());
    }
    for (const auto& a : masks) {
      Json row = Json::array();
      for (const auto& b : masks) row.push_back(nn::HammingDistance(a, b));
      hamming.push_back(row);
    }
    l["coefficients"] = coeff;
    l["fraction_ones"] = nonzero;
    l["hamming"] = hamming;
    layer_list.push_back(l);
  }
  out["layers"] = layer_list;
  return out;
}

}  // namespace neuromod::systems::masks
