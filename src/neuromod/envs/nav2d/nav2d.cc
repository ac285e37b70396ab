#include "neuromod/envs/nav2d/nav2d.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "neuromod/core/error.h"
#include "neuromod/env/registry.h"

namespace neuromod::envs::nav2d {
namespace {
using internal::Concat;
constexpr double kInf = std::numeric_limits<double>::infinity();
}  // namespace

const Schema<Nav2dOptions>& Nav2dSchema() {
  static const auto* schema =
      &(new Schema<Nav2dOptions>)
           ->Add("goal", &Nav2dOptions::goal, "goal position [x, y] (the task)")
           .Add("action_limit", &Nav2dOptions::action_limit,
                "per-axis clip of the velocity action (reference 0.1)", InRange(1e-6, 1e6))
           .Add("success_distance", &Nav2dOptions::success_distance,
                "the episode terminates when both axes are this close to the goal",
                InRange(0.0, 1e6))
           .Add("max_episode_steps", &Nav2dOptions::max_episode_steps, "time limit (truncation)",
                InRange<int64_t>(1, 1000000000))
           .Add("goal_low", &Nav2dOptions::goal_low, "lowest goal coordinate task samplers draw",
                InRange(-1e6, 1e6))
           .Add("goal_high", &Nav2dOptions::goal_high, "highest goal coordinate task samplers draw",
                InRange(-1e6, 1e6))
           .Validate([](const Nav2dOptions& o, const std::string& prefix) {
             if (o.goal.size() != 2 || !std::isfinite(o.goal[0]) || !std::isfinite(o.goal[1])) {
               throw ConfigError(
                   Concat("config key '", prefix, "goal': expected two finite numbers [x, y]"));
             }
             if (o.goal_low > o.goal_high) {
               throw ConfigError(Concat("config key '", prefix, "goal_low': ", o.goal_low,
                                        " is above goal_high ", o.goal_high));
             }
           });
  return *schema;
}

Nav2d::Nav2d(const Nav2dOptions& options)
    : options_(options),
      observation_space_(env::Space::Box({2}, env::DType::kFloat32, -kInf, kInf)),
      action_space_(
          env::Space::Box({2}, env::DType::kFloat32, -options.action_limit, options.action_limit)) {
  SetGoal(options.goal[0], options.goal[1]);
}

void Nav2d::SetGoal(double x, double y) {
  if (!std::isfinite(x) || !std::isfinite(y)) {
    throw UsageError(Concat("environment 'nav2d': goal (", x, ", ", y, ") is not finite"));
  }
  goal_ = {x, y};
}

void Nav2d::WriteObservation(std::span<std::byte> obs) const {
  if (obs.size() != observation_space_.bytes()) {
    throw UsageError(Concat("environment 'nav2d': observation buffer has ", obs.size(),
                            " bytes; expected ", observation_space_.bytes()));
  }
  std::memcpy(obs.data(), position_.data(), sizeof(position_));
}

void Nav2d::Reset(uint64_t seed, std::span<std::byte> obs) {
  (void)seed;  // deterministic: the start state is always the origin
  Reset(obs);
}

void Nav2d::Reset(std::span<std::byte> obs) {
  position_ = {0.0f, 0.0f};
  steps_ = 0;
  reached_ = false;
  episode_over_ = false;
  WriteObservation(obs);
}

env::StepResult Nav2d::Step(const env::Action& action, std::span<std::byte> obs) {
  if (episode_over_) {
    throw UsageError("environment 'nav2d': the episode has ended; call Reset first");
  }
  ValidateAction(action);  // size and finiteness; out-of-range values are clipped below
  const auto limit = static_cast<float>(options_.action_limit);
  for (size_t i = 0; i < 2; ++i) {
    position_[i] += std::clamp(action.values[i], -limit, limit);
  }
  const double dx = static_cast<double>(position_[0]) - goal_[0];
  const double dy = static_cast<double>(position_[1]) - goal_[1];
  env::StepResult r;
  r.reward = -std::sqrt(dx * dx + dy * dy);
  ++steps_;
  reached_ = std::abs(dx) < options_.success_distance && std::abs(dy) < options_.success_distance;
  r.terminated = reached_;
  r.truncated = !r.terminated && steps_ >= options_.max_episode_steps;
  episode_over_ = r.done();
  WriteObservation(obs);
  return r;
}

std::string_view Nav2d::state_name() const { return reached_ ? "goal" : "moving"; }

nlohmann::json Nav2d::Describe() const {
  return {{"goal", {goal_[0], goal_[1]}},
          {"action_limit", options_.action_limit},
          {"success_distance", options_.success_distance},
          {"goal_range", {options_.goal_low, options_.goal_high}}};
}

nlohmann::json Nav2d::GetState() const {
  return {{"position", {position_[0], position_[1]}},
          {"goal", {goal_[0], goal_[1]}},
          {"steps", steps_},
          {"reached", reached_},
          {"episode_over", episode_over_}};
}

void Nav2d::SetState(const nlohmann::json& state) {
  try {
    const auto position = state.at("position").get<std::vector<float>>();
    const auto goal = state.at("goal").get<std::vector<double>>();
    const auto steps = state.at("steps").get<int64_t>();
    if (position.size() != 2 || goal.size() != 2 || steps < 0 ||
        steps > options_.max_episode_steps) {
      throw UsageError("inconsistent values");
    }
    for (double v : {double{position[0]}, double{position[1]}, goal[0], goal[1]}) {
      if (!std::isfinite(v)) throw UsageError("position and goal must be finite numbers");
    }
    SetGoal(goal[0], goal[1]);
    position_ = {position[0], position[1]};
    steps_ = steps;
    reached_ = state.at("reached").get<bool>();
    episode_over_ = state.at("episode_over").get<bool>();
  } catch (const std::exception& e) {
    throw UsageError(Concat("environment 'nav2d': invalid state: ", e.what()));
  }
}

namespace {
env::EnvironmentType MakeNav2dType() {
  auto type = env::MakeEnvironmentType<Nav2dOptions, Nav2d>(
      "nav2d", "2D point navigation to a goal with velocity actions (CAVIA/MAML; thesis Ch. 4)",
      "continuous", Nav2dSchema(),
      {{"--goal", "goal", "goal position as JSON [x, y]"},
       {"--max-episode-steps", "max_episode_steps", "time limit"}});
  type.shipped_configs = {"nav2d.yaml"};
  return type;
}
}  // namespace

NEUROMOD_REGISTER_ENVIRONMENT(MakeNav2dType());

}  // namespace neuromod::envs::nav2d
