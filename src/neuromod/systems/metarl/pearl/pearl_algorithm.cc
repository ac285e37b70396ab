#include "neuromod/systems/metarl/pearl/pearl_algorithm.h"

#include <algorithm>
#include <chrono>
#include <cstring>
#include <ctime>

#include "neuromod/core/error.h"
#include "neuromod/core/timing.h"
#include "neuromod/env/registry.h"
#include "neuromod/nn/libtorch.h"

namespace neuromod::metarl {
namespace {
using internal::Concat;
using Clock = std::chrono::steady_clock;

// A [1, n] float tensor's values.
std::vector<double> TensorValues(const torch::Tensor& t) {
  const torch::Tensor c = t.detach().to(torch::kCPU, torch::kDouble).contiguous();
  return {c.data_ptr<double>(), c.data_ptr<double>() + c.numel()};
}

double ThreadCpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

Json TaskConfig(const Json& base, int64_t task) {
  Json config = base.is_null() ? Json::object() : base;
  config["task_index"] = task;
  return config;
}

}  // namespace

// Observation/action sizes and the task count of the task set, from one probe instance.
PearlAlgorithm::Probe PearlAlgorithm::ProbeEnvironment(const PearlOptions& o) {
  auto e = env::MakeEnvironment(o.env, TaskConfig(o.env_config, 0));
  Probe p;
  if (e->action_space().is_discrete() || e->observation_space().dtype != env::DType::kFloat32) {
    throw ConfigError(Concat("PEARL needs float observations and Box actions; environment '", o.env,
                             "' does not have them"));
  }
  p.obs_dim = e->observation_space().numel();
  p.action_dim = e->action_space().numel();
  p.action_space = e->action_space();
  const Json d = e->Describe();
  if (!d.contains("num_tasks")) {
    throw ConfigError(Concat("environment '", o.env, "' has no PEARL task set (set ",
                             "env_config.task_set to pearl)"));
  }
  p.num_tasks = d.at("num_tasks").get<int64_t>();
  return p;
}

PearlAlgorithm::PearlAlgorithm(const PearlOptions& options, uint64_t seed)
    : PearlAlgorithm(options, seed, ProbeEnvironment(options)) {}

PearlAlgorithm::PearlAlgorithm(const PearlOptions& options, uint64_t seed, const Probe& probe)
    : options_(options),
      seed_(seed),
      learner_(options, probe.obs_dim, probe.action_dim, seed),
      action_space_(probe.action_space),
      obs_dim_(probe.obs_dim),
      action_dim_(probe.action_dim),
      num_tasks_(probe.num_tasks),
      rng_(DeriveSeed(seed, 2)) {
  for (int64_t i = 0; i < std::min(options.num_train_tasks, num_tasks_); ++i) {
    train_tasks_.push_back(i);
  }
  for (int64_t i = std::max<int64_t>(0, num_tasks_ - options.num_eval_tasks); i < num_tasks_; ++i) {
    eval_tasks_.push_back(i);
  }
  for (size_t i = 0; i < train_tasks_.size(); ++i) {
    replay_.emplace_back(obs_dim_, action_dim_, options.replay_buffer_size);
    encoder_.emplace_back(obs_dim_, action_dim_, options.replay_buffer_size);
  }
  const auto rows = static_cast<size_t>(options.max_path_length);
  path_.obs.resize(rows * static_cast<size_t>(obs_dim_));
  path_.next_obs.resize(rows * static_cast<size_t>(obs_dim_));
  path_.actions.resize(rows * static_cast<size_t>(action_dim_));
  path_.rewards.resize(rows);
  path_.terminals.resize(rows);
  action_buffer_.resize(static_cast<size_t>(action_dim_));
  env_action_.resize(static_cast<size_t>(action_dim_));
}

const rl::sac::ReplayBuffer& PearlAlgorithm::replay_buffer(int64_t task) const {
  return replay_.at(static_cast<size_t>(task));
}
const rl::sac::ReplayBuffer& PearlAlgorithm::encoder_buffer(int64_t task) const {
  return encoder_.at(static_cast<size_t>(task));
}

std::unique_ptr<env::Environment> PearlAlgorithm::MakeTaskEnv(int64_t task) {
  return env::MakeEnvironment(options_.env, TaskConfig(options_.env_config, task));
}

void PearlAlgorithm::Rollout(env::Environment& env, const torch::Tensor& z, bool deterministic,
                             Path& path, std::vector<float>* context) {
  const auto od = static_cast<size_t>(obs_dim_), ad = static_cast<size_t>(action_dim_);
  std::span<float> current(path.obs.data(), od);
  env.Reset(std::as_writable_bytes(current));
  path.length = 0;
  while (path.length < options_.max_path_length) {
    const auto t = static_cast<size_t>(path.length);
    float* obs = path.obs.data() + t * od;
    if (t > 0) std::memcpy(obs, path.next_obs.data() + (t - 1) * od, od * sizeof(float));
    learner_.Act({obs, od}, z, deterministic, action_buffer_);
    // rlkit's NormalizedBoxEnv: [-1, 1] → [low, high], clipped.
    for (size_t i = 0; i < ad; ++i) {
      const double lo = action_space_.low_at(static_cast<int64_t>(i));
      const double hi = action_space_.high_at(static_cast<int64_t>(i));
      env_action_[i] =
          static_cast<float>(std::clamp(lo + (action_buffer_[i] + 1.0) * 0.5 * (hi - lo), lo, hi));
    }
    const env::StepResult r =
        env.Step(env::Action::Continuous(env_action_),
                 std::as_writable_bytes(std::span<float>(path.next_obs.data() + t * od, od)));
    std::copy(action_buffer_.begin(), action_buffer_.end(), path.actions.begin() + t * ad);
    path.rewards[t] = static_cast<float>(r.reward);
    path.terminals[t] = r.terminated ? 1.0f : 0.0f;
    if (context) {
      context->insert(context->end(), obs, obs + od);
      context->insert(context->end(), action_buffer_.begin(), action_buffer_.end());
      context->push_back(path.rewards[t]);
    }
    ++path.length;
    if (r.done()) break;
  }
}

void PearlAlgorithm::AddPath(int64_t task, const Path& path, bool add_to_encoder_buffer) {
  const auto od = static_cast<size_t>(obs_dim_), ad = static_cast<size_t>(action_dim_);
  for (int64_t t = 0; t < path.length; ++t) {
    const auto i = static_cast<size_t>(t);
    const std::span<const float> obs(path.obs.data() + i * od, od);
    const std::span<const float> next(path.next_obs.data() + i * od, od);
    const std::span<const float> act(path.actions.data() + i * ad, ad);
    replay_[static_cast<size_t>(task)].Add(obs, act, path.rewards[i], path.terminals[i] != 0, next);
    if (add_to_encoder_buffer) {
      encoder_[static_cast<size_t>(task)].Add(obs, act, path.rewards[i], path.terminals[i] != 0,
                                              next);
    }
  }
}

int64_t PearlAlgorithm::CollectData(int64_t task, int64_t num_samples,
                                    int64_t update_posterior_every, bool add_to_encoder_buffer) {
  auto env = MakeTaskEnv(task);
  {
    std::vector<float> scratch(static_cast<size_t>(obs_dim_));
    env->Reset(DeriveSeed(seed_, 1000 + env_counter_++), env::AsBytes(scratch));
  }
  torch::NoGradGuard no_grad;
  GaussianPosterior posterior = UnitPrior(1, options_.latent_size);  // clear_z
  torch::Tensor z = learner_.SampleZ(posterior);
  int64_t collected = 0, trajectories = 0;
  while (collected < num_samples) {
    Rollout(*env, z, /*deterministic=*/false, path_, nullptr);
    AddPath(task, path_, add_to_encoder_buffer);
    collected += path_.length;
    ++trajectories;
    const bool update = update_posterior_every > 0 && trajectories % update_posterior_every == 0;
    if (update) {
      const int64_t one[1] = {task};
      posterior = learner_.InferPosterior(SampleContext(one));
    }
    z = learner_.SampleZ(posterior);  // resample after every trajectory (infer_posterior too)
  }
  total_env_steps_ += collected;
  return collected;
}

torch::Tensor PearlAlgorithm::SampleContext(std::span<const int64_t> tasks) {
  const int64_t n = options_.embedding_batch_size, width = obs_dim_ + action_dim_ + 1;
  torch::Tensor context = torch::empty({static_cast<int64_t>(tasks.size()), n, width});
  std::vector<int64_t> idx(static_cast<size_t>(n));
  std::vector<float> obs(static_cast<size_t>(n * obs_dim_)),
      act(static_cast<size_t>(n * action_dim_)), rew(static_cast<size_t>(n));
  float* out = context.data_ptr<float>();
  for (size_t k = 0; k < tasks.size(); ++k) {
    const auto& buffer = encoder_.at(static_cast<size_t>(tasks[k]));
    buffer.SampleIndices(rng_, idx);
    buffer.Gather(idx, obs.data(), act.data(), rew.data(), nullptr, nullptr);
    for (int64_t i = 0; i < n; ++i) {
      float* row = out + (static_cast<int64_t>(k) * n + i) * width;
      std::memcpy(row, obs.data() + i * obs_dim_, sizeof(float) * obs_dim_);
      std::memcpy(row + obs_dim_, act.data() + i * action_dim_, sizeof(float) * action_dim_);
      row[obs_dim_ + action_dim_] = rew[static_cast<size_t>(i)];
    }
  }
  return context;
}

PearlBatch PearlAlgorithm::SampleBatch(std::span<const int64_t> tasks) {
  const auto t = static_cast<int64_t>(tasks.size()), b = options_.batch_size;
  PearlBatch batch;
  batch.obs = torch::empty({t, b, obs_dim_});
  batch.actions = torch::empty({t, b, action_dim_});
  batch.rewards = torch::empty({t, b, 1});
  batch.next_obs = torch::empty({t, b, obs_dim_});
  batch.terminals = torch::empty({t, b, 1});
  std::vector<int64_t> idx(static_cast<size_t>(b));
  for (int64_t k = 0; k < t; ++k) {
    const auto& buffer = replay_.at(static_cast<size_t>(tasks[static_cast<size_t>(k)]));
    buffer.SampleIndices(rng_, idx);
    buffer.Gather(idx, batch.obs[k].data_ptr<float>(), batch.actions[k].data_ptr<float>(),
                  batch.rewards[k].data_ptr<float>(), batch.terminals[k].data_ptr<float>(),
                  batch.next_obs[k].data_ptr<float>());
  }
  return batch;
}

PearlLosses PearlAlgorithm::TrainStep() {
  std::vector<int64_t> tasks(static_cast<size_t>(options_.meta_batch));
  for (auto& task : tasks) {
    task = train_tasks_[rng_.Below(static_cast<uint64_t>(train_tasks_.size()))];
  }
  // _do_training: one context batch, consumed in mini-batches (one when the sizes are equal).
  const torch::Tensor context_batch = SampleContext(tasks);
  PearlLosses losses;
  const int64_t mb = options_.embedding_mini_batch_size;
  for (int64_t i = 0; i < options_.embedding_batch_size / mb; ++i) {
    PearlBatch batch = SampleBatch(tasks);
    batch.context = context_batch.narrow(1, i * mb, mb);
    losses = learner_.TrainStep(batch);
  }
  return losses;
}

PearlIterationStats PearlAlgorithm::RunIteration() {
  PearlIterationStats stats;
  stats.iteration = iteration_;
  const auto t0 = Clock::now();
  const double c0 = ThreadCpuSeconds();
  const int64_t before = total_env_steps_;
  if (iteration_ == 0) {
    for (int64_t task : train_tasks_) CollectData(task, options_.num_initial_steps, 0, true);
  }
  for (int64_t i = 0; i < options_.num_tasks_sample; ++i) {
    const int64_t task = train_tasks_[rng_.Below(static_cast<uint64_t>(train_tasks_.size()))];
    encoder_[static_cast<size_t>(task)].Clear();
    if (options_.num_steps_prior > 0) CollectData(task, options_.num_steps_prior, 0, true);
    if (options_.num_steps_posterior > 0) {
      CollectData(task, options_.num_steps_posterior, options_.update_post_train, true);
    }
    if (options_.num_extra_rl_steps_posterior > 0) {
      CollectData(task, options_.num_extra_rl_steps_posterior, options_.update_post_train, false);
    }
  }
  stats.env_steps = total_env_steps_ - before;
  stats.seconds_sample = SecondsSince(t0);
  const double c1 = ThreadCpuSeconds();
  stats.cpu_seconds_sample = c1 - c0;
  const auto t1 = Clock::now();
  for (int64_t s = 0; s < options_.num_train_steps_per_itr; ++s) stats.last_losses = TrainStep();
  stats.train_steps = options_.num_train_steps_per_itr;
  stats.seconds_train = SecondsSince(t1);
  stats.cpu_seconds_train = ThreadCpuSeconds() - c1;
  ++iteration_;
  return stats;
}

torch::Tensor PearlAlgorithm::ContextTensor(const std::vector<float>& context) const {
  const int64_t width = obs_dim_ + action_dim_ + 1;
  const auto rows = static_cast<int64_t>(context.size()) / width;
  return torch::from_blob(const_cast<float*>(context.data()), {1, rows, width}, torch::kFloat)
      .clone();
}

double PearlAlgorithm::EvaluateTasks(std::span<const int64_t> tasks) {
  torch::NoGradGuard no_grad;
  double total = 0.0;
  std::vector<float> context;
  for (int64_t task : tasks) {
    double final_returns = 0.0;
    for (int64_t run = 0; run < options_.num_evals; ++run) {
      auto env = MakeTaskEnv(task);
      std::vector<float> scratch(static_cast<size_t>(obs_dim_));
      env->Reset(DeriveSeed(seed_, 1000 + env_counter_++), env::AsBytes(scratch));
      context.clear();
      GaussianPosterior posterior = UnitPrior(1, options_.latent_size);
      torch::Tensor z = learner_.SampleZ(posterior);
      int64_t steps = 0, trajectories = 0;
      double last = 0.0;
      while (steps < options_.num_steps_per_eval) {
        Rollout(*env, z, options_.eval_deterministic, path_, &context);
        last = 0.0;
        for (int64_t t = 0; t < path_.length; ++t) last += path_.rewards[static_cast<size_t>(t)];
        steps += path_.length;
        ++trajectories;
        if (trajectories >= options_.num_exp_traj_eval) {
          posterior = learner_.InferPosterior(ContextTensor(context));
        }
        z = learner_.SampleZ(posterior);
      }
      final_returns += last;
    }
    total += final_returns / static_cast<double>(options_.num_evals);
  }
  return tasks.empty() ? 0.0 : total / static_cast<double>(tasks.size());
}

PearlMetaTestResult PearlAlgorithm::MetaTest(std::span<const int64_t> tasks, int64_t num_trajs) {
  torch::NoGradGuard no_grad;
  PearlMetaTestResult result;
  result.mean_per_trajectory.assign(static_cast<size_t>(num_trajs), 0.0);
  std::vector<float> context;
  for (int64_t task : tasks) {
    auto env = MakeTaskEnv(task);
    std::vector<float> scratch(static_cast<size_t>(obs_dim_));
    env->Reset(DeriveSeed(seed_, 1000 + env_counter_++), env::AsBytes(scratch));
    context.clear();
    torch::Tensor z = learner_.SampleZ(UnitPrior(1, options_.latent_size));
    std::vector<double> returns;
    for (int64_t n = 0; n < num_trajs; ++n) {
      Rollout(*env, z, /*deterministic=*/false, path_, &context);
      double ret = 0.0;
      for (int64_t t = 0; t < path_.length; ++t) ret += path_.rewards[static_cast<size_t>(t)];
      returns.push_back(ret);
      result.mean_per_trajectory[static_cast<size_t>(n)] += ret / static_cast<double>(tasks.size());
      // sim_policy.py: `if n >= num_exp_traj_eval: agent.infer_posterior(agent.context)`.
      if (n >= options_.num_exp_traj_eval) {
        z = learner_.SampleZ(learner_.InferPosterior(ContextTensor(context)));
      }
    }
    result.tasks.push_back(task);
    result.returns.push_back(std::move(returns));
    const GaussianPosterior q = learner_.InferPosterior(ContextTensor(context));
    result.posterior_mean.push_back(TensorValues(q.mean));
    result.posterior_variance.push_back(TensorValues(q.variance));
    const Json described = env->Describe();
    std::vector<double> parameters;
    if (described.contains("goal")) {
      result.task_parameter_names = {"goal_x", "goal_y"};
      parameters = described["goal"].get<std::vector<double>>();
      result.oracle_return.push_back(GreedyGoalReturn(task, parameters));
    } else if (described.contains("task_value")) {
      result.task_parameter_names = {"task_value"};
      parameters.push_back(described["task_value"].get<double>());
    }
    result.task_parameters.push_back(std::move(parameters));
  }
  return result;
}

double PearlAlgorithm::GreedyGoalReturn(int64_t task, std::span<const double> goal) {
  // Each step moves every coordinate by min(|goal - position|, limit) towards the goal (the
  // environment clips the velocity per axis): no policy is closer on any axis after any step,
  // so none earns more of the -distance reward. A fresh environment; the run's streams are not
  // touched.
  auto env = MakeTaskEnv(task);
  std::vector<float> obs(static_cast<size_t>(obs_dim_)), action(static_cast<size_t>(action_dim_));
  NEUROMOD_CHECK(goal.size() == action.size() && action.size() <= obs.size(), "a goal of ",
                 goal.size(), " coordinates for ", action.size(), " actions");
  env->Reset(0, env::AsBytes(obs));
  double total = 0.0;
  for (int64_t t = 0; t < options_.max_path_length; ++t) {
    for (size_t i = 0; i < action.size(); ++i) {
      action[i] = static_cast<float>(goal[i] - obs[i]);
    }
    const env::StepResult r = env->Step(env::Action::Continuous(action), env::AsBytes(obs));
    total += r.reward;
    if (r.terminated || r.truncated) break;
  }
  return total;
}

}  // namespace neuromod::metarl
