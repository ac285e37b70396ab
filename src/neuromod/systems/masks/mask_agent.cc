#include "neuromod/systems/masks/mask_agent.h"

#include "neuromod/nn/libtorch.h"

namespace neuromod::systems::masks {

MaskAgent::MaskAgent(const MaskMethodOptions& options, nn::MaskCombination combination,
                     const lifelong::AgentContext& context)
    : PpoAgent(options.ppo, context) {
  const rl::ObservationEncoder encoder(context.observation_space, context.label_dim);
  mask_net_ = std::make_shared<MaskActorCriticNetImpl>(
      MaskNetOptions(encoder.encoded_dim(), context.num_actions())
          .hidden_sizes(options.ppo.hidden_sizes)
          .mask(nn::MaskedLayerOptions()
                    .num_tasks(std::max(context.num_tasks, 1))
                    .combination(combination)
                    .mask_type(nn::ParseMaskType(options.mask_type))
                    .strict_threshold(options.strict_threshold)),
      generator());
  Init(mask_net_);
}

void MaskAgent::BeginTask(const lifelong::TaskId& task) {
  PpoAgent::BeginTask(task);
  // Only the task's own scores and β train; the optimiser keeps β's running averages.
  ppo().SetTrainable(mask_net_->TrainableParameters());
}

int MaskAgent::EvalNetworkTask(const lifelong::TaskId& task) const {
  if (task.index >= 0 && task.index < static_cast<int>(context().num_tasks) && seen(task.index)) {
    return task.index;
  }
  return 0;  // reference `task_eval_start`: a task not yet seen uses task 0's mask
}

Json MaskAgent::Analysis() const {
  Json out = Json::object();
  const auto& layers = mask_net_->layers();
  std::vector<int> tasks;
  for (int t = 0; t < context().num_tasks; ++t) {
    if (seen(t)) tasks.push_back(t);
  }
  out["tasks"] = tasks;
  out["tasks_learned"] = mask_net_->num_tasks_learned();
  out["mask_bytes_per_task"] = mask_net_->mask_bytes_per_task();
  out["combination"] = nn::MaskCombinationName(layers.front().second->options().combination());
  out["mask_type"] = layers.front().second->options().mask_type() == nn::MaskType::kBinary
                         ? "binary"
                         : "continuous";
  Json layer_list = Json::array();
  for (const auto& [name, layer] : layers) {
    Json l = Json::object();
    l["name"] = name;
    l["shape"] = layer->weight().sizes().vec();
    l["bytes_per_task"] = layer->mask_bytes_per_task();
    Json coeff = Json::array(), ones = Json::array(), hamming = Json::array();
    std::vector<torch::Tensor> masks;
    for (int t : tasks) {
      coeff.push_back(layer->Coefficients(t));
      masks.push_back(layer->Mask(t));
      ones.push_back(masks.back().ne(0).to(torch::kDouble).mean().item<double>());
    }
    for (size_t a = 0; a < masks.size(); ++a) {
      Json row = Json::array();
      for (size_t b = 0; b < masks.size(); ++b)
        row.push_back(nn::HammingDistance(masks[a], masks[b]));
      hamming.push_back(row);
    }
    l["coefficients"] = coeff;
    l["fraction_ones"] = ones;
    l["hamming"] = hamming;
    layer_list.push_back(l);
  }
  out["layers"] = layer_list;
  return out;
}

}  // namespace neuromod::systems::masks
