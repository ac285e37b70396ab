#include "neuromod/systems/masks/agents.h"

#include <ATen/CPUGeneratorImpl.h>
#include <torch/torch.h>

#include <filesystem>

#include "neuromod/core/error.h"
#include "neuromod/rl/blas_threads.h"

namespace neuromod::systems::masks {

namespace {
std::string CheckpointPath(const std::string& dir) { return dir + "/agent.pt"; }
}  // namespace

PpoAgent::PpoAgent(const rl::PpoOptions& options, const lifelong::AgentContext& context)
    : options_(options),
      context_(context),
      generator_(at::make_generator<at::CPUGeneratorImpl>(context.seed)),
      seen_(static_cast<size_t>(std::max(context.num_tasks, 1)), 0) {
  NEUROMOD_CHECK(context.num_actions > 0, "the agent needs a discrete action space");
  if (context.threads > 0) {
    torch::set_num_threads(context.threads);
    rl::SetBlasThreads(context.threads);
  }
}

void PpoAgent::Init(std::shared_ptr<rl::ActorCriticImpl> network) {
  network_ = std::move(network);
  ppo_ = std::make_unique<rl::Ppo>(
      options_, network_, network_->TrainableParameters(), generator_,
      rl::ObservationEncoder(context_.observation_space, context_.label_dim,
                             options_.observation_scale));
}

void PpoAgent::BeginTask(const lifelong::TaskId& task) {
  NEUROMOD_CHECK(task.index >= 0 && task.index < static_cast<int>(seen_.size()), "task index ",
                 task.index, " out of range for ", seen_.size(), " tasks");
  const bool new_task = !seen_[static_cast<size_t>(task.index)];
  seen_[static_cast<size_t>(task.index)] = 1;
  current_ = task;
  in_task_ = true;
  network_->SetTask(task.index, new_task);
}

void PpoAgent::SelectTraining() { network_->SetTask(current_.index, false); }

lifelong::IterationStats PpoAgent::TrainIteration(env::VectorEnv& envs) {
  NEUROMOD_CHECK(in_task_, "TrainIteration outside BeginTask/EndTask");
  lifelong::IterationStats stats;
  SelectTraining();
  ppo_->CollectRollout(envs, current_.label, stats);
  const rl::PpoSamples samples = ppo_->ProcessRollout();
  ppo_->Update(samples, MakePenalty(), stats);
  AfterUpdate(samples);
  return stats;
}

void PpoAgent::EndTask() {
  NEUROMOD_CHECK(in_task_, "EndTask without BeginTask");
  SelectTraining();
  BeforeEndTask();
  network_->EndTask();
  in_task_ = false;
}

void PpoAgent::SelectTask(const lifelong::TaskId& task) {
  eval_ = task;
  network_->SetTask(EvalNetworkTask(task), false);
}

void PpoAgent::ActGreedy(std::span<const std::byte> observations, int batch,
                         std::span<int64_t> actions) {
  ppo_->ActGreedy(observations, batch, eval_.label, actions);
}

std::vector<float> PpoAgent::ActionProbabilities(std::span<const std::byte> observation) {
  return ppo_->ActionProbabilities(observation, eval_.label);
}

void PpoAgent::Save(const std::string& dir) const {
  std::filesystem::create_directories(dir);
  torch::serialize::OutputArchive archive;
  torch::serialize::OutputArchive net_archive;
  network_->save(net_archive);
  archive.write("network", net_archive);
  torch::serialize::OutputArchive opt_archive;
  ppo_->optimizer().Save(opt_archive);
  archive.write("optimizer", opt_archive);
  archive.write("generator", generator_.get_state(), /*is_buffer=*/true);
  torch::Tensor seen = torch::empty({static_cast<int64_t>(seen_.size())}, torch::kLong);
  for (size_t i = 0; i < seen_.size(); ++i) seen[static_cast<int64_t>(i)] = seen_[i];
  archive.write("seen", seen, true);
  archive.write(
      "tasks",
      torch::tensor({static_cast<int64_t>(current_.index), static_cast<int64_t>(current_.label),
                     static_cast<int64_t>(in_task_), static_cast<int64_t>(eval_.index),
                     static_cast<int64_t>(eval_.label)}),
      true);
  torch::serialize::OutputArchive extra;
  SaveExtra(extra);
  archive.write("extra", extra);
  archive.save_to(CheckpointPath(dir));
}

void PpoAgent::Load(const std::string& dir) {
  torch::serialize::InputArchive archive;
  archive.load_from(CheckpointPath(dir));
  torch::Tensor tasks, seen, state;
  archive.read("tasks", tasks, true);
  archive.read("seen", seen, true);
  NEUROMOD_CHECK(seen.numel() == static_cast<int64_t>(seen_.size()), "checkpoint has ",
                 seen.numel(), " tasks; agent has ", seen_.size());
  for (size_t i = 0; i < seen_.size(); ++i) {
    seen_[i] = static_cast<uint8_t>(seen[static_cast<int64_t>(i)].item<int64_t>());
  }
  current_ = {static_cast<int>(tasks[0].item<int64_t>()),
              static_cast<int>(tasks[1].item<int64_t>())};
  in_task_ = tasks[2].item<int64_t>() != 0;
  eval_ = {static_cast<int>(tasks[3].item<int64_t>()), static_cast<int>(tasks[4].item<int64_t>())};
  torch::serialize::InputArchive net_archive;
  archive.read("network", net_archive);
  network_->load(net_archive);  // note: replaces parameter storages
  archive.read("generator", state, true);
  generator_.set_state(state);
  // Re-select the training task and rebind the optimiser's flat buffers to the loaded tensors.
  network_->SetTask(current_.index, false);
  ppo_->SetTrainable(network_->TrainableParameters());
  torch::serialize::InputArchive opt_archive;
  archive.read("optimizer", opt_archive);
  ppo_->optimizer().Load(opt_archive);
  torch::serialize::InputArchive extra;
  archive.read("extra", extra);
  LoadExtra(extra);
}

// ---------------------------------------------------------------------------------------------

PlainPpoAgent::PlainPpoAgent(const rl::PpoOptions& options, const lifelong::AgentContext& context)
    : PpoAgent(options, context) {
  const rl::ObservationEncoder encoder(context.observation_space, context.label_dim);
  Init(std::make_shared<rl::CategoricalActorCriticNetImpl>(
      rl::ActorCriticNetOptions(encoder.encoded_dim(), context.num_actions)
          .hidden_sizes(options.hidden_sizes),
      generator()));
}

// ---------------------------------------------------------------------------------------------

MaskAgent::MaskAgent(const MaskMethodOptions& options, nn::MaskCombination combination,
                     const lifelong::AgentContext& context)
    : PpoAgent(options.ppo, context) {
  const rl::ObservationEncoder encoder(context.observation_space, context.label_dim);
  mask_net_ = std::make_shared<MaskActorCriticNetImpl>(
      MaskNetOptions(encoder.encoded_dim(), context.num_actions)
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
