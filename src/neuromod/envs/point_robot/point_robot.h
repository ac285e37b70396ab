// PEARL's 2D point robot, `point-robot-v0` of dlpbc/nm-metarl e90252a
// (`nm_oyster/rlkit/envs/point_robot.py`, config `configs/point-robot-v0.json`): the 2D
// navigation benchmark of the thesis's PEARL experiments (§4.6 "2D Navigation", Fig. 4.3a).
//
// It is nav2d's point (envs/nav2d/) with PEARL's episode rules: the point starts at (0, 0), an
// action is a velocity clipped to [-0.1, 0.1] per axis, the reward is -||position - goal||
// after the move, and the episode never terminates: it is truncated after 100 steps
// (max_path_length). The tasks are `num_tasks` (40) goals U[-0.5, 0.5]^2; the reference draws
// them from numpy's global, unseeded stream, here from numpy's RandomState(task_seed) in the
// order x0, y0, x1, y1, ... (reproducible; docs/fidelity.md). PEARL trains and evaluates on the
// same 40 goals. `task_index` selects goal i; -1 uses `goal`.
#ifndef NEUROMOD_ENVS_POINT_ROBOT_POINT_ROBOT_H_
#define NEUROMOD_ENVS_POINT_ROBOT_POINT_ROBOT_H_

#include <array>
#include <cstdint>
#include <vector>

#include "neuromod/core/config.h"
#include "neuromod/envs/nav2d/nav2d.h"

namespace neuromod::envs::point_robot {

struct PointRobotOptions {
  std::vector<double> goal{0.25, -0.25};  // the task when task_index is -1
  int64_t task_index = -1;
  int64_t num_tasks = 40;
  int64_t task_seed = 1337;
  double goal_low = -0.5;
  double goal_high = 0.5;
  double action_limit = 0.1;
  int64_t max_episode_steps = 100;
};

const Schema<PointRobotOptions>& PointRobotSchema();

// The task set: num_tasks goals, U[goal_low, goal_high]^2 from RandomState(task_seed).
std::vector<std::array<double, 2>> PointRobotGoals(const PointRobotOptions& options);

class PointRobot : public nav2d::Nav2d {
 public:
  explicit PointRobot(const PointRobotOptions& options);
  std::string_view name() const override { return "point-robot"; }
  nlohmann::json Describe() const override;

 private:
  PointRobotOptions options_;
};

}  // namespace neuromod::envs::point_robot

#endif  // NEUROMOD_ENVS_POINT_ROBOT_POINT_ROBOT_H_
