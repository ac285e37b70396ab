#include "neuromod/agents/ppo_agent.h"

#include <ATen/CPUGeneratorImpl.h>

#include <filesystem>
#include <limits>

#include "neuromod/core/error.h"
#include "neuromod/nn/checked_load.h"
#include "neuromod/nn/libtorch.h"
#include "neuromod/nn/runtime.h"

namespace neuromod::agents {

namespace {
std::string CheckpointPath(const std::string& dir) { return dir + "/agent.pt"; }
}  // namespace

PpoAgent::PpoAgent(const rl::PpoOptions& options, const lifelong::AgentContext& context)
    : options_(options),
      context_(context),
      generator_(at::make_generator<at::CPUGeneratorImpl>(context.seed)),
      seen_(static_cast<size_t>(std::max(context.num_tasks, 1)), 0) {
  NEUROMOD_CHECK(context.num_actions() > 0, "the agent needs a discrete action space");
  // LibTorch and BLAS stay at one thread (their reductions' order would depend on the count);
  // the run's other threads split the hand-differentiated passes, which gives the same bits.
  torch::set_num_threads(1);
  nn::SetBlasThreads(1);
  if (context.threads > 1) team_ = std::make_unique<SpinTeam>(context.threads);
}

void PpoAgent::Init(std::shared_ptr<rl::ActorCriticImpl> network) {
  network_ = std::move(network);
  ppo_ = std::make_unique<rl::Ppo>(
      options_, network_, network_->TrainableParameters(), generator_,
      rl::ObservationEncoder(context_.observation_space, context_.label_dim,
                             options_.observation_scale));
  if (team_) ppo_->SetTeam(team_.get());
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
  rl::PpoIterationStats ppo_stats;
  SelectTraining();
  ppo_->CollectRollout(envs, current_.label, ppo_stats);
  const rl::PpoSamples samples = ppo_->ProcessRollout();
  ppo_->Update(samples, MakePenalty(), ppo_stats);
  AfterUpdate(samples);
  lifelong::IterationStats stats;
  stats.env_steps = ppo_stats.env_steps;
  stats.episode_returns = std::move(ppo_stats.episode_returns);
  stats.values = ppo_stats.Values();
  stats.seconds_env = ppo_stats.seconds_env;
  stats.seconds_inference = ppo_stats.seconds_inference;
  stats.seconds_update = ppo_stats.seconds_update;
  return stats;
}

std::vector<std::string> PpoAgent::StatisticNames() const { return rl::PpoIterationStats::Names(); }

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

void PpoAgent::Act(std::span<const std::byte> observations, int batch, env::ActMode mode,
                   env::ActionBatch actions) {
  if (mode == env::ActMode::kGreedy) {
    ppo_->ActGreedy(observations, batch, eval_.label, actions.discrete);
  } else {
    ppo_->ActSample(observations, batch, eval_.label, actions.discrete);
  }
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
  const std::string file = CheckpointPath(dir);
  const std::string what = "checkpoint " + file;
  try {
    torch::serialize::InputArchive archive;
    archive.load_from(file);
    const int64_t num_tasks = static_cast<int64_t>(seen_.size());
    const std::vector<int64_t> five = {5}, tasks_size = {num_tasks};
    const torch::Tensor tasks =
        nn::ReadTensorChecked(archive, "tasks", true, what, &five).to(torch::kLong);
    const torch::Tensor seen =
        nn::ReadTensorChecked(archive, "seen", true, what, &tasks_size).to(torch::kLong);
    for (size_t i = 0; i < seen_.size(); ++i) {
      seen_[i] = static_cast<uint8_t>(seen[static_cast<int64_t>(i)].item<int64_t>() != 0);
    }
    const auto task_index = [&](int64_t i) {
      const int64_t v = tasks[i].item<int64_t>();
      if (v < 0 || v >= num_tasks) {
        throw RuntimeFailure(
            internal::Concat(what, ": task index ", v, " is outside [0, ", num_tasks - 1, "]"));
      }
      return static_cast<int>(v);
    };
    const auto label = [&](int64_t i) {
      const int64_t v = tasks[i].item<int64_t>();
      if (v < 0 || v > std::numeric_limits<int>::max()) {
        throw RuntimeFailure(internal::Concat(what, ": task label ", v, " is out of range"));
      }
      return static_cast<int>(v);
    };
    current_ = {task_index(0), label(1)};
    in_task_ = tasks[2].item<int64_t>() != 0;
    eval_ = {task_index(3), label(4)};
    torch::serialize::InputArchive net_archive;
    if (!archive.try_read("network", net_archive)) {
      throw RuntimeFailure(what + ": the network is missing");
    }
    // Shapes checked tensor by tensor; copied into the configured network's own storages.
    nn::LoadModuleChecked(*network_, net_archive, what);
    generator_.set_state(nn::ReadTensorChecked(archive, "generator", true, what));
    // Re-select the training task and rebind the optimiser's flat buffers to the parameters.
    network_->SetTask(current_.index, false);
    ppo_->SetTrainable(network_->TrainableParameters());
    torch::serialize::InputArchive opt_archive;
    archive.read("optimizer", opt_archive);
    ppo_->optimizer().Load(opt_archive);
    torch::serialize::InputArchive extra;
    archive.read("extra", extra);
    LoadExtra(extra);
  } catch (const c10::Error& e) {
    throw RuntimeFailure(what + " cannot be loaded: " + e.what_without_backtrace());
  }
}

// ---------------------------------------------------------------------------------------------

PlainPpoAgent::PlainPpoAgent(const rl::PpoOptions& options, const lifelong::AgentContext& context)
    : PpoAgent(options, context) {
  const rl::ObservationEncoder encoder(context.observation_space, context.label_dim);
  Init(std::make_shared<rl::CategoricalActorCriticNetImpl>(
      rl::ActorCriticNetOptions(encoder.encoded_dim(), context.num_actions())
          .hidden_sizes(options.hidden_sizes),
      generator()));
}

}  // namespace neuromod::agents
