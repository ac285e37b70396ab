// CAVIA's Half-Cheetah task families (systems/metarl/tasks.h): the reference's distributions
// (cavia 91f093a `rl/envs/mujoco/half_cheetah.py: sample_tasks`), that Apply sets the task the
// reward is computed for, the analysis tasks, success, and refused task sets. Skipped in builds
// without MuJoCo (the environments are not registered there).
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <string>
#include <vector>

#include "neuromod/core/config_io.h"
#include "neuromod/core/error.h"
#include "neuromod/env/registry.h"
#include "neuromod/systems/metarl/tasks.h"

namespace neuromod::metarl {
namespace {
namespace cheetah_tasks_test {

bool CheetahBuilt() { return env::EnvironmentRegistry::Global().Contains("cheetah-dir"); }

// The environment config of the metarl-cheetah-<task> preset.
Json CaviaConfig(const std::string& task) {
  return LoadYamlFile(std::string(NEUROMOD_SOURCE_DIR) + "/configs/experiments/metarl-cheetah-" +
                      task + ".yaml")
      .at("env_config");
}

// The reward of one zero-action step from the reset of `seed`, with the family's task applied.
double FirstReward(const TaskFamily& family, env::Environment& env, double task, uint64_t seed) {
  family.Apply({{task}}, env);
  std::vector<float> obs(20);
  env.Reset(seed, std::as_writable_bytes(std::span<float>(obs)));
  const std::vector<float> zero(6, 0.0f);
  return env.Step(env::Action::Continuous(zero), std::as_writable_bytes(std::span<float>(obs)))
      .reward;
}

TEST(CheetahTasks, DirectionIsPlusOrMinusOneWithEqualOdds) {
  if (!CheetahBuilt()) GTEST_SKIP() << "built without MuJoCo: no cheetah-dir";
  const auto env = env::MakeEnvironment("cheetah-dir", CaviaConfig("dir"));
  const auto family = MakeTaskFamily(*env);
  Rng a(3), b(3);
  const auto tasks = family->Sample(2000, a);
  EXPECT_EQ(tasks, family->Sample(2000, b));  // the caller's generator decides
  int forwards = 0;
  for (const auto& t : tasks) {
    ASSERT_EQ(t.values.size(), 1u);
    ASSERT_TRUE(t.values[0] == 1.0 || t.values[0] == -1.0) << t.values[0];
    forwards += t.values[0] == 1.0;
  }
  // 2·Bernoulli(0.5) − 1: 1000 ± 22 (1 s.d.) of 2000; ±100 is 4.5 s.d.
  EXPECT_NEAR(forwards, 1000, 100);
  // Both directions, backwards first, whatever the count.
  const auto analysis = family->AnalysisTasks(10, a);
  ASSERT_EQ(analysis.size(), 2u);
  EXPECT_EQ(analysis[0].values[0], -1.0);
  EXPECT_EQ(analysis[1].values[0], 1.0);
  EXPECT_EQ(family->ToJson(analysis[0]), Json({{"direction", -1.0}}));
  // Success: net progress in the task's direction.
  EXPECT_TRUE(family->Success(0.5, false));
  EXPECT_FALSE(family->Success(-0.5, false));
}

TEST(CheetahTasks, ApplySetsTheDirectionTheRewardUses) {
  if (!CheetahBuilt()) GTEST_SKIP() << "built without MuJoCo: no cheetah-dir";
  const auto env = env::MakeEnvironment("cheetah-dir", CaviaConfig("dir"));
  const auto family = MakeTaskFamily(*env);
  // Zero action: no control cost, r = d·v with the same v for the same reset, so r(−1) = −r(+1).
  const double forwards = FirstReward(*family, *env, 1.0, 17);
  const double backwards = FirstReward(*family, *env, -1.0, 17);
  EXPECT_NE(forwards, 0.0);
  EXPECT_DOUBLE_EQ(backwards, -forwards);
  EXPECT_EQ(env->Describe()["task_value"], -1.0);
  EXPECT_THROW(family->Apply({{0.5}}, *env), UsageError);  // not a direction
  // A family applies to its own environment only.
  const auto vel = env::MakeEnvironment("cheetah-vel", CaviaConfig("vel"));
  EXPECT_ANY_THROW(family->Apply({{1.0}}, *vel));
}

TEST(CheetahTasks, VelocityIsUniformOnZeroToTwo) {
  if (!CheetahBuilt()) GTEST_SKIP() << "built without MuJoCo: no cheetah-vel";
  const auto env = env::MakeEnvironment("cheetah-vel", CaviaConfig("vel"));
  const auto family = MakeTaskFamily(*env);
  Rng rng(11);
  const auto tasks = family->Sample(4000, rng);
  double lo = 10, hi = -10, sum = 0;
  for (const auto& t : tasks) {
    lo = std::min(lo, t.values[0]);
    hi = std::max(hi, t.values[0]);
    sum += t.values[0];
  }
  EXPECT_GE(lo, 0.0);
  EXPECT_LT(hi, 2.0);
  EXPECT_LT(lo, 0.01);
  EXPECT_GT(hi, 1.99);
  // U[0, 2]: mean 1, s.d. 2/√12 = 0.577, so the mean of 4000 is 1 ± 0.009 (1 s.d.).
  EXPECT_NEAR(sum / 4000.0, 1.0, 0.05);
  // The range follows the environment config.
  Json narrow = CaviaConfig("vel");
  narrow["velocity_low"] = 0.5;
  narrow["velocity_high"] = 0.75;
  const auto narrow_family = MakeTaskFamily(*env::MakeEnvironment("cheetah-vel", narrow));
  for (const auto& t : narrow_family->Sample(200, rng)) {
    EXPECT_GE(t.values[0], 0.5);
    EXPECT_LT(t.values[0], 0.75);
  }
  // The analysis draws `count` distinct targets; velocity tasks have no success criterion.
  std::set<double> distinct;
  for (const auto& t : family->AnalysisTasks(10, rng)) distinct.insert(t.values[0]);
  EXPECT_EQ(distinct.size(), 10u);
  EXPECT_FALSE(family->Success(100.0, false));
  EXPECT_EQ(family->ToJson({{1.25}}), Json({{"velocity", 1.25}}));
}

TEST(CheetahTasks, ApplySetsTheTargetVelocityTheRewardUses) {
  if (!CheetahBuilt()) GTEST_SKIP() << "built without MuJoCo: no cheetah-vel";
  const auto env = env::MakeEnvironment("cheetah-vel", CaviaConfig("vel"));
  const auto family = MakeTaskFamily(*env);
  // Zero action from a reset near rest: r = −|v − v*| with |v| < 0.5 (checked through v* = 0),
  // so r(0.5) − r(1.5) = −(0.5 − v) + (1.5 − v) = 1.
  const double at_zero = FirstReward(*family, *env, 0.0, 5);
  ASSERT_LT(-at_zero, 0.5);
  const double slow = FirstReward(*family, *env, 0.5, 5);
  const double fast = FirstReward(*family, *env, 1.5, 5);
  EXPECT_NEAR(slow - fast, 1.0, 1e-12);
  EXPECT_EQ(env->Describe()["task_value"], 1.5);
}

TEST(CheetahTasks, PearlTaskSetsAreRefused) {
  if (!CheetahBuilt()) GTEST_SKIP() << "built without MuJoCo: no cheetah-vel";
  Json pearl = CaviaConfig("vel");
  pearl["task_set"] = "pearl";
  try {
    MakeTaskFamily(*env::MakeEnvironment("cheetah-vel", pearl));
    FAIL() << "a pearl task set was accepted";
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("task_set 'cavia'"), std::string::npos) << e.what();
  }
}

}  // namespace cheetah_tasks_test
}  // namespace
}  // namespace neuromod::metarl
