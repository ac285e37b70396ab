#include "neuromod/systems/metarl/cavia/sampler.h"

#include <cstring>

#include "neuromod/core/error.h"

namespace neuromod::metarl {

int64_t TaskRollouts::valid_steps() const {
  int64_t n = 0;
  for (int64_t l : lengths) n += l;
  return n;
}

TrajectorySampler::TrajectorySampler(env::VectorEnv& envs, int64_t batch, int64_t max_steps)
    : envs_(envs),
      batch_(batch),
      max_steps_(max_steps > 0 ? max_steps : envs.env(0).max_episode_steps().value_or(100000)),
      encoder_(envs.single_observation_space(), 0, 1.0 / 255.0),
      action_values_(
          envs.single_action_space().is_discrete() ? 1 : envs.single_action_space().numel()) {
  NEUROMOD_CHECK(batch > 0, "sampler: the batch must be positive");
}

void TrajectorySampler::Sample(TaskBatchPolicy& policy, int64_t num_tasks, uint64_t seed,
                               env::ActMode mode, std::vector<TaskRollouts>& out) {
  const int64_t copies = num_tasks * batch_;
  NEUROMOD_CHECK(num_tasks > 0 && copies <= envs_.num_envs(), "sampler: ", num_tasks, " tasks × ",
                 batch_, " trajectories need more than the ", envs_.num_envs(),
                 " environment copies");
  const bool discrete = envs_.single_action_space().is_discrete();
  const int64_t obs_dim = encoder_.obs_dim();
  const size_t obs_bytes = envs_.observation_bytes();
  const auto b_count = static_cast<size_t>(batch_);
  out.resize(static_cast<size_t>(num_tasks));
  for (TaskRollouts& r : out) {
    r.steps = 0;
    r.batch = batch_;
    r.obs_dim = obs_dim;
    r.action_values = action_values_;
    r.observations.clear();
    r.actions.clear();
    r.rewards.clear();
    r.mask.clear();
    r.lengths.assign(b_count, 0);
    r.terminated.assign(b_count, 0);
    r.returns.assign(b_count, 0.0);
  }
  const auto n_env = static_cast<size_t>(envs_.num_envs());
  active_.assign(n_env, 0);
  for (int64_t i = 0; i < copies; ++i) active_[static_cast<size_t>(i)] = 1;
  env_discrete_.assign(discrete ? n_env : 0, 0);
  env_continuous_.assign(discrete ? 0 : n_env * static_cast<size_t>(action_values_), 0.0f);
  envs_.Reset(seed);
  int64_t running = copies;
  for (int64_t t = 0; running > 0; ++t) {
    if (t >= max_steps_) {
      throw RuntimeFailure(internal::Concat(
          "sampler: ", running, " trajectories still running after ", max_steps_, " steps"));
    }
    active_copies_.clear();
    row_task_.clear();
    for (int64_t i = 0; i < copies; ++i) {
      if (!active_[static_cast<size_t>(i)]) continue;
      active_copies_.push_back(static_cast<int32_t>(i));
      row_task_.push_back(static_cast<int32_t>(i / batch_));
    }
    const int64_t n = static_cast<int64_t>(active_copies_.size());
    // Tasks with running trajectories grow by one (zero-padded) time step.
    for (int64_t k = 0; k < n; ++k) {
      TaskRollouts& r = out[static_cast<size_t>(row_task_[static_cast<size_t>(k)])];
      if (r.steps == t + 1) continue;
      r.steps = t + 1;
      r.observations.resize(static_cast<size_t>(r.steps * batch_ * obs_dim), 0.0f);
      r.actions.resize(static_cast<size_t>(r.steps * batch_ * action_values_), 0.0f);
      r.rewards.resize(static_cast<size_t>(r.steps * batch_), 0.0f);
      r.mask.resize(static_cast<size_t>(r.steps * batch_), 0.0f);
    }
    compact_obs_.resize(static_cast<size_t>(n) * obs_bytes);
    const std::span<const std::byte> all_obs = envs_.observations();
    for (int64_t k = 0; k < n; ++k) {
      std::memcpy(
          compact_obs_.data() + static_cast<size_t>(k) * obs_bytes,
          all_obs.data() + static_cast<size_t>(active_copies_[static_cast<size_t>(k)]) * obs_bytes,
          obs_bytes);
    }
    decoded_.resize(static_cast<size_t>(n * obs_dim));
    encoder_.Encode(compact_obs_, static_cast<int>(n), 0, decoded_.data());
    env::ActionBatch compact;
    if (discrete) {
      compact_discrete_.resize(static_cast<size_t>(n));
      compact.discrete = compact_discrete_;
    } else {
      compact_continuous_.resize(static_cast<size_t>(n * action_values_));
      compact.continuous = compact_continuous_;
    }
    policy.SetRowTasks(row_task_);
    policy.Act(compact_obs_, static_cast<int>(n), mode, compact);
    for (int64_t k = 0; k < n; ++k) {
      const auto i = static_cast<size_t>(active_copies_[static_cast<size_t>(k)]);
      TaskRollouts& r = out[i / b_count];
      const auto slot = static_cast<size_t>(t) * b_count + i % b_count;
      std::memcpy(r.observations.data() + slot * static_cast<size_t>(obs_dim),
                  decoded_.data() + static_cast<size_t>(k * obs_dim),
                  sizeof(float) * static_cast<size_t>(obs_dim));
      if (discrete) {
        env_discrete_[i] = compact_discrete_[static_cast<size_t>(k)];
        r.actions[slot] = static_cast<float>(env_discrete_[i]);
      } else {
        for (int64_t d = 0; d < action_values_; ++d) {
          const float v = compact_continuous_[static_cast<size_t>(k * action_values_ + d)];
          env_continuous_[i * static_cast<size_t>(action_values_) + static_cast<size_t>(d)] = v;
          r.actions[slot * static_cast<size_t>(action_values_) + static_cast<size_t>(d)] = v;
        }
      }
    }
    env::ActionBatch step;
    step.discrete = env_discrete_;
    step.continuous = env_continuous_;
    envs_.Step(step);
    for (int64_t k = 0; k < n; ++k) {
      const auto i = static_cast<size_t>(active_copies_[static_cast<size_t>(k)]);
      TaskRollouts& r = out[i / b_count];
      const size_t b = i % b_count;
      const auto slot = static_cast<size_t>(t) * b_count + b;
      const auto reward = static_cast<float>(envs_.rewards()[i]);
      r.rewards[slot] = reward;
      r.mask[slot] = 1.0f;
      r.returns[b] += reward;
      if (envs_.terminated()[i] || envs_.truncated()[i]) {
        active_[i] = 0;
        --running;
        r.lengths[b] = t + 1;
        r.terminated[b] = envs_.terminated()[i];
      }
    }
  }
}

}  // namespace neuromod::metarl
