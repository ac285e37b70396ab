#include "neuromod/agents/gaussian_agent.h"

#include <ATen/CPUGeneratorImpl.h>

#include <filesystem>

#include "neuromod/core/error.h"
#include "neuromod/nn/checked_load.h"
#include "neuromod/nn/libtorch.h"
#include "neuromod/nn/runtime.h"

namespace neuromod::agents {

const Schema<ContinuousSection>& ContinuousSectionSchema() {
  static const auto* schema =
      &(new Schema<ContinuousSection>)
           ->AddSection("continuous", &ContinuousSection::continuous, rl::GaussianSchema(),
                        "Gaussian policy settings, used when the action space is a Box");
  return *schema;
}

rl::GaussianOptions ParseContinuousSection(const Json& method_config, const std::string& prefix) {
  Json section = Json::object();
  if (method_config.is_object() && method_config.contains("continuous")) {
    section["continuous"] = method_config["continuous"];
  }
  const ContinuousSection defaults;
  return ContinuousSectionSchema().Parse(section, defaults, prefix).continuous;
}

Json WithoutContinuousSection(const Json& config) {
  Json out = config;
  if (out.is_object()) out.erase("continuous");
  return out;
}

namespace {
std::string GaussianCheckpointPath(const std::string& dir) { return dir + "/agent.pt"; }
}  // namespace

GaussianPpoAgent::GaussianPpoAgent(const GaussianAgentSetup& setup,
                                   const lifelong::AgentContext& context,
                                   const NetworkFactory& make_network)
    : setup_(setup),
      context_(context),
      generator_(at::make_generator<at::CPUGeneratorImpl>(context.seed)),
      seen_(static_cast<size_t>(std::max(context.num_tasks, 1)), 0) {
  NEUROMOD_CHECK(!context.action_space.is_discrete(),
                 "the Gaussian agent needs a Box action space");
  torch::set_num_threads(1);
  nn::SetBlasThreads(1);
  const rl::ObservationEncoder encoder(context.observation_space, context.label_dim,
                                       setup.ppo.observation_scale);
  network_ = make_network(encoder.encoded_dim(), context.action_space.numel(), generator_);
  ppo_ = std::make_unique<rl::GaussianPpo>(setup.ppo, setup.gaussian, network_, generator_, encoder,
                                           context.action_space);
}

std::vector<std::string> GaussianPpoAgent::StatisticNames() const {
  return rl::PpoIterationStats::Names();
}

void GaussianPpoAgent::BeginTask(const lifelong::TaskId& task) {
  NEUROMOD_CHECK(task.index >= 0 && task.index < static_cast<int>(seen_.size()), "task index ",
                 task.index, " out of range for ", seen_.size(), " tasks");
  const bool new_task = !seen_[static_cast<size_t>(task.index)];
  seen_[static_cast<size_t>(task.index)] = 1;
  current_ = task;
  in_task_ = true;
  network_->SetTask(task.index, new_task);
}

lifelong::IterationStats GaussianPpoAgent::TrainIteration(env::VectorEnv& envs) {
  NEUROMOD_CHECK(in_task_, "TrainIteration outside BeginTask/EndTask");
  network_->SetTask(current_.index, false);
  rl::PpoIterationStats s;
  ppo_->CollectRollout(envs, current_.label, s);
  const rl::GaussianSamples samples = ppo_->ProcessRollout();
  rl::GaussianPpo::Penalty penalty;
  if (setup_.ewc && !fisher_.empty()) {
    penalty = [this] {
      const auto params = network_->OptimizerParameters();
      torch::Tensor total = torch::zeros({});
      for (size_t i = 0; i < params.size(); ++i) {
        total = total + (fisher_[i] * (params[i] - anchor_[i]).pow(2)).sum();
      }
      return total * setup_.ewc_lambda;
    };
  }
  ppo_->Update(samples, penalty, s);
  if (setup_.ewc) rollouts_.push_back(samples);
  lifelong::IterationStats stats;
  stats.env_steps = s.env_steps;
  stats.episode_returns = std::move(s.episode_returns);
  stats.values = s.Values();
  stats.seconds_env = s.seconds_env;
  stats.seconds_inference = s.seconds_inference;
  stats.seconds_update = s.seconds_update;
  return stats;
}

void GaussianPpoAgent::ConsolidateEwc() {
  const auto params = network_->OptimizerParameters();
  std::vector<torch::Tensor> task_fisher;
  for (const auto& p : params) task_fisher.push_back(torch::zeros_like(p));
  for (const rl::GaussianSamples& rollout : rollouts_) {
    rl::GaussianSamples data = rollout;
    data.advantages = rl::NormalizeAdvantages(rollout.advantages);
    const int64_t m = data.size();
    const torch::Tensor perm =
        torch::randperm(m, ppo_->generator(), torch::TensorOptions().dtype(torch::kLong));
    const rl::GaussianSamples shuffled = data.IndexSelect(perm);
    const int64_t batch = std::max<int64_t>(1, m / setup_.ppo.num_mini_batches);
    for (int64_t begin = 0; begin < m; begin += batch) {
      const int64_t length = std::min(batch, m - begin);
      const rl::PpoLoss loss =
          rl::ComputeGaussianPpoLoss(*network_, shuffled.Slice(begin, length), setup_.ppo);
      const auto grads = torch::autograd::grad({loss.total}, params, {}, false, false, true);
      torch::NoGradGuard no_grad;
      for (size_t i = 0; i < params.size(); ++i) {
        if (grads[i].defined()) task_fisher[i].add_(grads[i].pow(2) / static_cast<double>(length));
      }
    }
  }
  torch::NoGradGuard no_grad;
  const double alpha = setup_.ewc_alpha;
  if (fisher_.empty()) {
    for (auto& f : task_fisher) fisher_.push_back(f * (1.0 - alpha));
  } else {
    for (size_t i = 0; i < fisher_.size(); ++i) {
      fisher_[i] = fisher_[i] * alpha + task_fisher[i] * (1.0 - alpha);
    }
  }
  anchor_.clear();
  for (const auto& p : params) anchor_.push_back(p.detach().clone());
  rollouts_.clear();
}

void GaussianPpoAgent::EndTask() {
  NEUROMOD_CHECK(in_task_, "EndTask without BeginTask");
  network_->SetTask(current_.index, false);
  if (setup_.ewc) ConsolidateEwc();
  network_->EndTask();
  in_task_ = false;
}

int GaussianPpoAgent::EvalNetworkTask(const lifelong::TaskId& task) const {
  if (setup_.unseen_uses_task0 && !seen_[static_cast<size_t>(task.index)]) return 0;
  return task.index;
}

void GaussianPpoAgent::SelectTask(const lifelong::TaskId& task) {
  NEUROMOD_CHECK(task.index >= 0 && task.index < static_cast<int>(seen_.size()), "task index ",
                 task.index, " out of range for ", seen_.size(), " tasks");
  eval_ = task;
  network_->SetTask(EvalNetworkTask(task), false);
}

void GaussianPpoAgent::Act(std::span<const std::byte> observations, int batch, env::ActMode mode,
                           env::ActionBatch actions) {
  const bool mean = mode == env::ActMode::kGreedy && setup_.gaussian.eval_actions == "mean";
  ppo_->Act(observations, batch, eval_.label, mean, actions.continuous);
}

std::vector<float> GaussianPpoAgent::ActionProbabilities(std::span<const std::byte> observation) {
  (void)observation;
  throw ConfigError(
      "analysis_task: action probabilities need a Discrete action space; this curriculum's "
      "actions are a Box (allowed: -1)");
}

void GaussianPpoAgent::Save(const std::string& dir) const {
  std::filesystem::create_directories(dir);
  torch::serialize::OutputArchive archive;
  torch::serialize::OutputArchive net;
  network_->save(net);
  archive.write("network", net);
  torch::serialize::OutputArchive ppo;
  ppo_->Save(ppo);
  archive.write("ppo", ppo);
  torch::Tensor seen = torch::empty({static_cast<int64_t>(seen_.size())}, torch::kLong);
  for (size_t i = 0; i < seen_.size(); ++i) seen[static_cast<int64_t>(i)] = seen_[i];
  archive.write("seen", seen, true);
  archive.write(
      "tasks",
      torch::tensor({static_cast<int64_t>(current_.index), static_cast<int64_t>(current_.label),
                     static_cast<int64_t>(in_task_), static_cast<int64_t>(eval_.index),
                     static_cast<int64_t>(eval_.label), static_cast<int64_t>(fisher_.size())}),
      true);
  for (size_t i = 0; i < fisher_.size(); ++i) {
    archive.write("fisher_" + std::to_string(i), fisher_[i], true);
    archive.write("anchor_" + std::to_string(i), anchor_[i], true);
  }
  archive.write("rollouts", torch::tensor({static_cast<int64_t>(rollouts_.size())}), true);
  for (size_t r = 0; r < rollouts_.size(); ++r) {
    const auto& s = rollouts_[r];
    const std::string k = "rollout_" + std::to_string(r) + "_";
    archive.write(k + "states", s.states, true);
    archive.write(k + "actions", s.actions, true);
    archive.write(k + "old_log_probs", s.old_log_probs, true);
    archive.write(k + "returns", s.returns, true);
    archive.write(k + "advantages", s.advantages, true);
  }
  archive.save_to(GaussianCheckpointPath(dir));
}

void GaussianPpoAgent::Load(const std::string& dir) {
  const std::string file = GaussianCheckpointPath(dir);
  const std::string what = "checkpoint " + file;
  try {
    torch::serialize::InputArchive archive;
    archive.load_from(file);
    const auto num_tasks = static_cast<int64_t>(seen_.size());
    const std::vector<int64_t> six = {6}, tasks_size = {num_tasks};
    const torch::Tensor tasks = nn::ReadTensorChecked(archive, "tasks", true, what, &six);
    const torch::Tensor seen = nn::ReadTensorChecked(archive, "seen", true, what, &tasks_size);
    for (size_t i = 0; i < seen_.size(); ++i) {
      seen_[i] = static_cast<uint8_t>(seen[static_cast<int64_t>(i)].item<int64_t>() != 0);
    }
    const auto index = [&](int64_t i) {
      const int64_t v = tasks[i].item<int64_t>();
      if (v < 0 || v >= num_tasks) {
        throw RuntimeFailure(
            internal::Concat(what, ": task index ", v, " is outside [0, ", num_tasks - 1, "]"));
      }
      return static_cast<int>(v);
    };
    current_ = {index(0), static_cast<int>(tasks[1].item<int64_t>())};
    in_task_ = tasks[2].item<int64_t>() != 0;
    eval_ = {index(3), static_cast<int>(tasks[4].item<int64_t>())};
    torch::serialize::InputArchive net;
    if (!archive.try_read("network", net)) throw RuntimeFailure(what + ": the network is missing");
    nn::LoadModuleChecked(*network_, net, what);
    network_->SetTask(current_.index, false);
    torch::serialize::InputArchive ppo;
    if (!archive.try_read("ppo", ppo)) throw RuntimeFailure(what + ": the learner is missing");
    ppo_->Load(ppo, what);
    fisher_.clear();
    anchor_.clear();
    const int64_t n = tasks[5].item<int64_t>();
    for (int64_t i = 0; i < n; ++i) {
      fisher_.push_back(nn::ReadTensorChecked(archive, "fisher_" + std::to_string(i), true, what));
      anchor_.push_back(nn::ReadTensorChecked(archive, "anchor_" + std::to_string(i), true, what));
    }
    rollouts_.clear();
    const int64_t r = nn::ReadTensorChecked(archive, "rollouts", true, what).item<int64_t>();
    for (int64_t i = 0; i < r; ++i) {
      const std::string k = "rollout_" + std::to_string(i) + "_";
      rollouts_.push_back({nn::ReadTensorChecked(archive, k + "states", true, what),
                           nn::ReadTensorChecked(archive, k + "actions", true, what),
                           nn::ReadTensorChecked(archive, k + "old_log_probs", true, what),
                           nn::ReadTensorChecked(archive, k + "returns", true, what),
                           nn::ReadTensorChecked(archive, k + "advantages", true, what)});
    }
  } catch (const c10::Error& e) {
    throw RuntimeFailure(what + " cannot be loaded: " + e.what_without_backtrace());
  }
}

}  // namespace neuromod::agents
