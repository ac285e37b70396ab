#include "neuromod/envs/point_robot/point_robot.h"

#include "neuromod/core/error.h"
#include "neuromod/core/random/numpy_random_state.h"
#include "neuromod/env/registry.h"

namespace neuromod::envs::point_robot {
namespace {
using internal::Concat;

nav2d::Nav2dOptions ToNav2d(const PointRobotOptions& o) {
  nav2d::Nav2dOptions n;
  if (o.task_index >= 0) {
    const auto goal = PointRobotGoals(o)[static_cast<size_t>(o.task_index)];
    n.goal = {goal[0], goal[1]};
  } else {
    n.goal = o.goal;
  }
  n.action_limit = o.action_limit;
  n.success_distance = 0.0;  // never terminates: |d| < 0 is never true
  n.max_episode_steps = o.max_episode_steps;
  n.goal_low = o.goal_low;
  n.goal_high = o.goal_high;
  return n;
}
}  // namespace

const Schema<PointRobotOptions>& PointRobotSchema() {
  static const auto* schema =
      &(new Schema<PointRobotOptions>)
           ->Add("goal", &PointRobotOptions::goal, "goal [x, y] when task_index is -1")
           .Add("task_index", &PointRobotOptions::task_index,
                "-1: use goal; i >= 0: goal i of the task set", InRange<int64_t>(-1, 1000000))
           .Add("num_tasks", &PointRobotOptions::num_tasks, "goals in the task set (reference 40)",
                InRange<int64_t>(1, 1000000))
           .Add("task_seed", &PointRobotOptions::task_seed, "numpy seed of the task set's goals",
                InRange<int64_t>(0, 4294967295))
           .Add("goal_low", &PointRobotOptions::goal_low, "lowest goal coordinate (reference -0.5)",
                InRange(-1e6, 1e6))
           .Add("goal_high", &PointRobotOptions::goal_high,
                "highest goal coordinate (reference 0.5)", InRange(-1e6, 1e6))
           .Add("action_limit", &PointRobotOptions::action_limit,
                "per-axis clip of the velocity action (reference 0.1)", InRange(1e-6, 1e6))
           .Add("max_episode_steps", &PointRobotOptions::max_episode_steps,
                "time limit (reference max_path_length 100)", InRange<int64_t>(1, 1000000000))
           .Validate([](const PointRobotOptions& o, const std::string& prefix) {
             if (o.goal.size() != 2) {
               throw ConfigError(
                   Concat("config key '", prefix, "goal': expected two numbers [x, y]"));
             }
             if (o.goal_low > o.goal_high) {
               throw ConfigError(Concat("config key '", prefix, "goal_low': ", o.goal_low,
                                        " is above goal_high ", o.goal_high));
             }
             if (o.task_index >= o.num_tasks) {
               throw ConfigError(Concat("config key '", prefix, "task_index': ", o.task_index,
                                        " is out of range; the task set has ", o.num_tasks,
                                        " goals (0..", o.num_tasks - 1, ")"));
             }
           });
  return *schema;
}

std::vector<std::array<double, 2>> PointRobotGoals(const PointRobotOptions& options) {
  NumpyRandomState numpy(static_cast<uint32_t>(options.task_seed));
  const double range = options.goal_high - options.goal_low;
  std::vector<std::array<double, 2>> goals(static_cast<size_t>(options.num_tasks));
  for (auto& g : goals) {
    g[0] = options.goal_low + range * numpy.RandomSample();
    g[1] = options.goal_low + range * numpy.RandomSample();
  }
  return goals;
}

PointRobot::PointRobot(const PointRobotOptions& options)
    : nav2d::Nav2d(ToNav2d(options)), options_(options) {}

nlohmann::json PointRobot::Describe() const {
  nlohmann::json j = nav2d::Nav2d::Describe();
  j.erase("success_distance");
  j["task_index"] = options_.task_index;
  j["num_tasks"] = options_.num_tasks;
  j["num_train_tasks"] = options_.num_tasks;
  return j;
}

namespace {
env::EnvironmentType MakePointRobotType() {
  return env::MakeEnvironmentType<PointRobotOptions, PointRobot>(
      "point-robot",
      "PEARL's 2D point robot: reach a goal with velocity actions, 100 steps (thesis Ch. 4)",
      "continuous", PointRobotSchema(),
      {{"--task-index", "task_index", "goal i of the task set"},
       {"--goal", "goal", "goal position as JSON [x, y]"}});
}
}  // namespace

NEUROMOD_REGISTER_ENVIRONMENT(MakePointRobotType());

}  // namespace neuromod::envs::point_robot
