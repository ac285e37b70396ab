// N copies of an environment stepped together into contiguous buffers, with auto-reset.
//
// What PPO's workers, meta-RL's trajectories per task and an evolutionary population need: one
// call steps every copy, observations land in one N × obs_bytes buffer ready to become a batch
// tensor, and nothing is allocated after construction. When copy i's episode ends (terminated
// or truncated), it is reset at once, continuing its RNG stream (Gymnasium's same-step
// autoreset, as the reference's worker wrapper does): `observations()` then holds the new
// episode's first observation, `final_observations()` the last one of the ended episode, and
// `episode_returns()`/`episode_lengths()` the ended episode's statistics.
#ifndef NEUROMOD_ENV_VECTOR_ENV_H_
#define NEUROMOD_ENV_VECTOR_ENV_H_

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "neuromod/env/environment.h"
#include "neuromod/env/policy.h"

namespace neuromod::env {

class VectorEnv {
 public:
  explicit VectorEnv(std::vector<std::unique_ptr<Environment>> envs);

  int num_envs() const { return static_cast<int>(envs_.size()); }
  const Space& single_observation_space() const { return envs_[0]->observation_space(); }
  const Space& single_action_space() const { return envs_[0]->action_space(); }
  size_t observation_bytes() const { return obs_bytes_; }

  // Resets copy i with seed DeriveSeed(seed, i).
  void Reset(uint64_t seed);
  // One discrete action per copy.
  void Step(std::span<const int64_t> actions);
  // num_envs × action_dim values, row-major (continuous action spaces).
  void StepContinuous(std::span<const float> actions);
  // The batch a Policy wrote: discrete or continuous, as the action space is.
  void Step(const ActionBatch& actions);

  std::span<const std::byte> observations() const { return obs_; }
  std::span<const std::byte> final_observations() const { return final_obs_; }
  template <class T>
  std::span<const T> observations_as() const {
    return {reinterpret_cast<const T*>(obs_.data()), obs_.size() / sizeof(T)};
  }
  std::span<const double> rewards() const { return rewards_; }
  std::span<const uint8_t> terminated() const { return terminated_; }
  std::span<const uint8_t> truncated() const { return truncated_; }
  // For copies whose episode ended on the last step: its return and length.
  std::span<const double> episode_returns() const { return episode_returns_; }
  std::span<const int64_t> episode_lengths() const { return episode_lengths_; }

  // Checkpointing: every copy's state plus the running episode statistics.
  nlohmann::json GetState() const;
  void SetState(const nlohmann::json& state);

  Environment& env(int i) { return *envs_[static_cast<size_t>(i)]; }
  const Environment& env(int i) const { return *envs_[static_cast<size_t>(i)]; }

 private:
  void AfterStep(size_t i, const StepResult& r);
  std::span<std::byte> Slot(std::vector<std::byte>& buffer, size_t i) {
    return {buffer.data() + i * obs_bytes_, obs_bytes_};
  }

  std::vector<std::unique_ptr<Environment>> envs_;
  size_t obs_bytes_ = 0;
  std::vector<std::byte> obs_;
  std::vector<std::byte> final_obs_;
  std::vector<double> rewards_;
  std::vector<uint8_t> terminated_;
  std::vector<uint8_t> truncated_;
  std::vector<double> running_returns_;
  std::vector<int64_t> running_lengths_;
  std::vector<double> episode_returns_;
  std::vector<int64_t> episode_lengths_;
};

}  // namespace neuromod::env

#endif  // NEUROMOD_ENV_VECTOR_ENV_H_
