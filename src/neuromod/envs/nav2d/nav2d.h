// 2D point navigation (thesis §4.5.1, Fig. 4.2a; the meta-RL benchmark of MAML and CAVIA),
// re-implemented from cavia's `rl/envs/navigation.py` (lmzintgraf/cavia 91f093a, byte-identical
// in dlpbc/nm-metarl e90252a).
//
// The agent is a point in the plane starting at (0, 0); the observation is its position. An
// action is a 2-D velocity, clipped by the environment to [−0.1, 0.1] per axis (the policy's
// Gaussian samples are unbounded and stored unclipped, as in the reference); the point moves by
// it and the reward is −‖position − goal‖₂ measured after the move. The episode terminates when
// both coordinates are within 0.01 of the goal and is truncated after 100 steps (gym TimeLimit).
// A task is a goal; meta-RL task samplers draw goals from U[−0.5, 0.5]² (`goal_low`,
// `goal_high`). Also the small continuous environment on which the conformance suite checks
// Box actions.
#ifndef NEUROMOD_ENVS_NAV2D_NAV2D_H_
#define NEUROMOD_ENVS_NAV2D_NAV2D_H_

#include <array>
#include <cstdint>
#include <vector>

#include "neuromod/core/config.h"
#include "neuromod/env/environment.h"

namespace neuromod::envs::nav2d {

struct Nav2dOptions {
  std::vector<double> goal{0.25, -0.25};  // the task
  double action_limit = 0.1;              // per-axis clip of the velocity action
  double success_distance = 0.01;         // per-axis distance that ends the episode
  int64_t max_episode_steps = 100;
  // Range goals are drawn from by task samplers (documented here so they are configurable).
  double goal_low = -0.5;
  double goal_high = 0.5;
};

const Schema<Nav2dOptions>& Nav2dSchema();

class Nav2d : public env::Environment {
 public:
  explicit Nav2d(const Nav2dOptions& options);

  std::string_view name() const override { return "nav2d"; }
  const env::Space& observation_space() const override { return observation_space_; }
  const env::Space& action_space() const override { return action_space_; }
  std::optional<int64_t> max_episode_steps() const override { return options_.max_episode_steps; }

  void Reset(uint64_t seed, std::span<std::byte> obs) override;
  void Reset(std::span<std::byte> obs) override;
  env::StepResult Step(const env::Action& action, std::span<std::byte> obs) override;
  std::string_view state_name() const override;
  nlohmann::json Describe() const override;
  nlohmann::json GetState() const override;
  void SetState(const nlohmann::json& state) override;

  void SetGoal(double x, double y);
  std::array<double, 2> goal() const { return goal_; }
  std::array<float, 2> position() const { return position_; }

 private:
  void WriteObservation(std::span<std::byte> obs) const;

  Nav2dOptions options_;
  env::Space observation_space_;
  env::Space action_space_;
  std::array<double, 2> goal_{};
  std::array<float, 2> position_{};
  int64_t steps_ = 0;
  bool reached_ = false;
  bool episode_over_ = true;
};

}  // namespace neuromod::envs::nav2d

#endif  // NEUROMOD_ENVS_NAV2D_NAV2D_H_
