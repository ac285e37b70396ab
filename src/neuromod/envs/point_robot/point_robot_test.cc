#include "neuromod/envs/point_robot/point_robot.h"

#include <gtest/gtest.h>

#include <cmath>

#include "neuromod/core/error.h"
#include "neuromod/env/registry.h"

namespace neuromod::envs::point_robot {
namespace {
namespace point_robot_test {

TEST(PointRobot, GoalsAreNumpySeededUniformPairs) {
  const auto goals = PointRobotGoals(PointRobotOptions{});
  ASSERT_EQ(goals.size(), 40u);
  // np.random.seed(1337); [[uniform(-0.5, 0.5), uniform(-0.5, 0.5)] for _ in range(40)]:
  EXPECT_EQ(goals[0][0], -0.2379753249844183);
  EXPECT_EQ(goals[0][1], -0.3413160278455344);
  EXPECT_EQ(goals[39][0], 0.2919254338973798);
  EXPECT_EQ(goals[39][1], -0.006601755218804017);
}

TEST(PointRobot, StartsAtOriginRewardIsMinusDistanceAndNeverTerminates) {
  PointRobotOptions o;
  o.goal = {0.3, -0.4};
  PointRobot env(o);
  std::vector<float> obs(2);
  env.Reset(0, env::AsBytes(obs));
  EXPECT_EQ(obs, (std::vector<float>{0.0f, 0.0f}));
  // (0.5, -0.05) clips to (0.1, -0.05); distance to (0.3, -0.4) = sqrt(0.2^2 + 0.35^2).
  const std::vector<float> a = {0.5f, -0.05f};
  const auto r = env.Step(env::Action::Continuous(a), env::AsBytes(obs));
  EXPECT_FLOAT_EQ(obs[0], 0.1f);
  EXPECT_FLOAT_EQ(obs[1], -0.05f);
  EXPECT_NEAR(r.reward, -std::sqrt(0.2 * 0.2 + 0.35 * 0.35), 1e-6);
  // Standing on the goal does not end the episode; the 100th step truncates it.
  for (int t = 2; t <= 100; ++t) {
    const std::vector<float> toward = {0.1f * (t <= 3), -0.1f * (t <= 5)};
    const auto s = env.Step(env::Action::Continuous(toward), env::AsBytes(obs));
    EXPECT_FALSE(s.terminated);
    EXPECT_EQ(s.truncated, t == 100);
  }
  EXPECT_EQ(env.name(), "point-robot");
}

TEST(PointRobot, TaskIndexSelectsAGoalAndIsRangeChecked) {
  auto env = env::MakeEnvironment("point-robot", {{"task_index", 39}});
  EXPECT_EQ(env->Describe().at("goal")[0].get<double>(), 0.2919254338973798);
  EXPECT_THROW(env::MakeEnvironment("point-robot", {{"task_index", 40}}), ConfigError);
}

}  // namespace point_robot_test
}  // namespace
}  // namespace neuromod::envs::point_robot
