#include "neuromod/envs/nav2d/nav2d.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "neuromod/core/error.h"
#include "neuromod/env/registry.h"

namespace neuromod::envs::nav2d {
namespace {
namespace nav2d_test {

std::array<float, 2> Read(const std::vector<std::byte>& obs) {
  std::array<float, 2> p;
  std::memcpy(p.data(), obs.data(), sizeof(p));
  return p;
}

TEST(Nav2d, StartsAtTheOriginAndMovesByTheClippedAction) {
  Nav2dOptions o;
  o.goal = {0.3, 0.4};
  Nav2d env(o);
  std::vector<std::byte> obs(env.observation_space().bytes());
  env.Reset(7, obs);
  EXPECT_EQ(Read(obs), (std::array<float, 2>{0.0f, 0.0f}));
  const float action[2] = {0.05f, 5.0f};  // y clipped to 0.1
  const auto r = env.Step(env::Action::Continuous(action), obs);
  const auto p = Read(obs);
  EXPECT_FLOAT_EQ(p[0], 0.05f);
  EXPECT_FLOAT_EQ(p[1], 0.1f);
  // Reward after the move: −sqrt(0.25² + 0.3²).
  EXPECT_NEAR(r.reward, -std::sqrt(0.25 * 0.25 + 0.3 * 0.3), 1e-6);
  EXPECT_FALSE(r.terminated);
  EXPECT_FALSE(r.truncated);
}

TEST(Nav2d, TerminatesWithinSuccessDistanceOnBothAxes) {
  Nav2dOptions o;
  o.goal = {0.1, -0.095};
  Nav2d env(o);
  std::vector<std::byte> obs(env.observation_space().bytes());
  env.Reset(obs);
  const float action[2] = {0.1f, -0.1f};
  const auto r = env.Step(env::Action::Continuous(action), obs);
  EXPECT_TRUE(r.terminated);  // |dx| = 0, |dy| = 0.005
  EXPECT_EQ(env.state_name(), "goal");
  EXPECT_THROW(env.Step(env::Action::Continuous(action), obs), UsageError);
}

TEST(Nav2d, TruncatesAtTheTimeLimit) {
  Nav2dOptions o;
  o.max_episode_steps = 3;
  Nav2d env(o);
  std::vector<std::byte> obs(env.observation_space().bytes());
  env.Reset(obs);
  const float still[2] = {0.0f, 0.0f};
  EXPECT_FALSE(env.Step(env::Action::Continuous(still), obs).done());
  EXPECT_FALSE(env.Step(env::Action::Continuous(still), obs).done());
  const auto r = env.Step(env::Action::Continuous(still), obs);
  EXPECT_TRUE(r.truncated);
  EXPECT_FALSE(r.terminated);
}

TEST(Nav2d, RejectsMalformedActionsAndConfigs) {
  Nav2d env(Nav2dOptions{});
  std::vector<std::byte> obs(env.observation_space().bytes());
  env.Reset(obs);
  const float nan_action[2] = {NAN, 0.0f};
  EXPECT_THROW(env.Step(env::Action::Continuous(nan_action), obs), UsageError);
  const float one[1] = {0.0f};
  EXPECT_THROW(env.Step(env::Action::Continuous(one), obs), UsageError);
  EXPECT_THROW(env::MakeEnvironment("nav2d", {{"goal", {1.0}}}), ConfigError);
  EXPECT_THROW(env::MakeEnvironment("nav2d", {{"max_episode_steps", 0}}), ConfigError);
  EXPECT_THROW(env::MakeEnvironment("nav2d", {{"goal_low", 1.0}, {"goal_high", 0.0}}), ConfigError);
}

TEST(Nav2d, ActionSpaceIsTheClipBox) {
  Nav2d env(Nav2dOptions{});
  const auto& a = env.action_space();
  EXPECT_FALSE(a.is_discrete());
  EXPECT_EQ(a.numel(), 2);
  EXPECT_DOUBLE_EQ(a.low_at(1), -0.1);
  EXPECT_DOUBLE_EQ(a.high_at(0), 0.1);
  const float inside[2] = {0.1f, -0.1f}, outside[2] = {0.0f, 0.2f};
  EXPECT_TRUE(a.Contains(inside));
  EXPECT_FALSE(a.Contains(outside));
  EXPECT_NE(a.Explain(outside).find("element 1"), std::string::npos);
}

TEST(Nav2d, StateRoundTrips) {
  Nav2d a(Nav2dOptions{}), b(Nav2dOptions{});
  std::vector<std::byte> obs(a.observation_space().bytes()), obs_b(obs.size());
  a.Reset(obs);
  const float act[2] = {0.03f, 0.07f};
  a.Step(env::Action::Continuous(act), obs);
  b.Reset(obs_b);
  b.SetState(a.GetState());
  const auto ra = a.Step(env::Action::Continuous(act), obs);
  const auto rb = b.Step(env::Action::Continuous(act), obs_b);
  EXPECT_EQ(ra.reward, rb.reward);
  EXPECT_EQ(obs, obs_b);
  EXPECT_THROW(b.SetState({{"position", {1}}}), UsageError);
}

}  // namespace nav2d_test
}  // namespace
}  // namespace neuromod::envs::nav2d
