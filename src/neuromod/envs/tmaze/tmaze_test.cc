#include "neuromod/envs/tmaze/tmaze.h"

#include <gtest/gtest.h>

#include <set>

#include "neuromod/core/error.h"
#include "neuromod/env/registry.h"

namespace neuromod::envs::tmaze {
namespace {
namespace tmaze_test {

struct Outcome {
  double total = 0.0;
  bool done = false;
  int steps = 0;
  int row = 0, col = 0;
  std::string state;
};

Outcome RunActions(TMaze& env, const std::vector<int64_t>& actions) {
  std::vector<std::byte> obs(env.observation_space().bytes());
  env.Reset(0, obs);
  Outcome o;
  for (int64_t a : actions) {
    const env::StepResult r = env.Step(env::Action::Discrete(a), obs);
    o.total += r.reward;
    ++o.steps;
    if (r.done()) {
      o.done = true;
      break;
    }
  }
  o.row = env.row();
  o.col = env.col();
  o.state = std::string(env.state_name());
  return o;
}

// From the start (0,3) facing south: forward twice to the junction (2,3); a right turn faces
// west (left faces east) and steps on; at (2,1) / (2,5) a second turn picks the south or north
// arm, which ends two cells on.
TEST(TMaze, KnownActionSequencesReachEachMazeEnd) {
  const std::vector<std::vector<int64_t>> paths{
      {0, 0, 2, 0, 1, 0},   // goal 0 (4,1): right, then left (west → south)
      {0, 0, 1, 0, 2, 0},   // goal 1 (4,5): left, then right (east → south)
      {0, 0, 2, 0, 2, 0},   // goal 2 (0,1): right, right (west → north)
      {0, 0, 1, 0, 1, 0}};  // goal 3 (0,5): left, left (east → north)
  for (int goal = 0; goal < kNumGoals; ++goal) {
    TMazeOptions options;
    options.goal = goal;
    TMaze env(options);
    for (int end = 0; end < kNumGoals; ++end) {
      const Outcome o = RunActions(env, paths[static_cast<size_t>(end)]);
      EXPECT_TRUE(o.done);
      EXPECT_EQ(o.steps, 6);
      EXPECT_EQ(o.row, kGoalCells[static_cast<size_t>(end)][0]);
      EXPECT_EQ(o.col, kGoalCells[static_cast<size_t>(end)][1]);
      EXPECT_EQ(o.total, end == goal ? 1.0 : 0.0) << "goal " << goal << " end " << end;
      EXPECT_EQ(o.state, end == goal ? "goal" : "end");
    }
  }
}

TEST(TMaze, CollisionsEndTheEpisodeWithTheCrashReward) {
  TMaze env(TMazeOptions{});
  // Straight on through the first junction into the wall at (3,3).
  Outcome o = RunActions(env, {0, 0, 0, 0});
  EXPECT_TRUE(o.done);
  EXPECT_EQ(o.steps, 3);
  EXPECT_DOUBLE_EQ(o.total, -0.4);
  EXPECT_EQ(o.state, "crash");
  EXPECT_TRUE(env.crashed());
  EXPECT_EQ(env.observation_id(), env.num_observation_ids() - 1);  // the black crash screen
  // Turning in the stem faces a wall; the automatic forward step crashes.
  o = RunActions(env, {1});
  EXPECT_TRUE(o.done);
  EXPECT_DOUBLE_EQ(o.total, -0.4);
  // Going back north from the start leaves the grid.
  o = RunActions(env, {0, 0, 1, 1});  // junction, left → (2,4) east, left → north into (1,4): wall
  EXPECT_TRUE(o.done);
  EXPECT_DOUBLE_EQ(o.total, -0.4);
  // Without auto-forward a turn stays in place, and the turn limit ends the episode.
  TMazeOptions spin;
  spin.auto_forward = false;
  spin.max_turns = 3;
  TMaze spinner(spin);
  o = RunActions(spinner, {1, 1, 1, 1});
  EXPECT_TRUE(o.done);
  EXPECT_EQ(o.steps, 4);
  EXPECT_DOUBLE_EQ(o.total, -0.4);
  EXPECT_EQ(o.state, "out of turns");
}

TEST(TMaze, ViewsAreDistinctAndShowTheGoalInTeal) {
  TMaze env(TMazeOptions{});
  EXPECT_EQ(env.num_observation_ids(), 4 * 15 * 4 + 1);  // 15 corridor cells
  // Looking down the goal arm from the second junction shows teal; the other arm does not.
  std::vector<uint8_t> view(32 * 32 * 3);
  auto teal_pixels = [&](int row, int col, int orientation, int64_t goal) {
    env.RenderView(row, col, orientation, goal, view);
    int n = 0;
    for (size_t i = 0; i < view.size(); i += 3)
      n += view[i] == 0 && view[i + 1] == view[i + 2] && view[i + 1] > 0;
    return n;
  };
  EXPECT_GT(teal_pixels(2, 1, kSouth, 0), 0);
  EXPECT_EQ(teal_pixels(2, 1, kNorth, 0), 0);
  EXPECT_GT(teal_pixels(2, 1, kNorth, 2), 0);
  // The first junction is a junction, and different places look different.
  std::vector<std::byte> obs(env.observation_space().bytes());
  env.Reset(0, obs);
  env.Step(env::Action::Discrete(0), obs);
  env.Step(env::Action::Discrete(0), obs);
  EXPECT_EQ(env.state_name(), "junction");
  std::set<std::vector<uint8_t>> distinct;
  for (int id = 0; id < env.num_observation_ids() / 4; ++id) {
    const auto v = env.view(id);
    distinct.insert(std::vector<uint8_t>(v.begin(), v.end()));
  }
  EXPECT_GT(distinct.size(), 15u);  // 22 here: views facing a near wall coincide
}

TEST(TMaze, RegisteredWithSchemaAndRenderImages) {
  auto env = env::MakeEnvironment("tmaze", Json{{"goal", 2}});
  EXPECT_EQ(env->observation_space().shape, (std::vector<int64_t>{32, 32, 3}));
  EXPECT_EQ(env->action_space().n, 3);
  const auto images = env->RenderImages();
  ASSERT_FALSE(images.empty());
  EXPECT_EQ(images[0].width, 7 * 8);
  EXPECT_THROW(env::MakeEnvironment("tmaze", Json{{"goal", 4}}), ConfigError);
  EXPECT_THROW(env::MakeEnvironment("tmaze", Json{{"no_such_key", 1}}), ConfigError);
}

}  // namespace tmaze_test
}  // namespace
}  // namespace neuromod::envs::tmaze
