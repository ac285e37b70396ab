#include "neuromod/envs/ctgraph/ctgraph.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <new>
#include <set>
#include <string>
#include <vector>

#include "neuromod/core/config_io.h"
#include "neuromod/core/error.h"
#include "neuromod/core/rng.h"
#include "neuromod/env/registry.h"
#include "neuromod/envs/ctgraph/ctgraph_images.h"

// Counts heap allocations, to check that stepping allocates nothing.
namespace {
std::atomic<int64_t> g_allocations{0};
}  // namespace
// The replacements pair malloc with free; GCC's -Wmismatched-new-delete cannot see that.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop

namespace neuromod::envs::ctgraph {
namespace {

using ::testing::HasSubstr;

// Steps an environment and keeps its observation buffer.
struct Runner {
  explicit Runner(const CTGraphOptions& options)
      : env(options), obs(env.observation_space().bytes()) {
    env.Reset(env::AsBytes(obs));
  }
  env::StepResult Step(int64_t action) {
    return env.Step(env::Action::Discrete(action), env::AsBytes(obs));
  }
  std::vector<uint8_t> Image(int index) const {
    const auto set = env.dataset();
    const auto begin = set.begin() + index * static_cast<int64_t>(obs.size());
    return {begin, begin + static_cast<int64_t>(obs.size())};
  }
  CTGraph env;
  std::vector<uint8_t> obs;
};

// Actions reaching `leaf` (base-b digits, first decision first), without the final action.
std::vector<int64_t> PathTo(const CTGraph& env, int64_t leaf) {
  auto actions = env.OptimalActions(leaf);
  if (!env.options().end_on_arrival) actions.pop_back();
  return actions;
}

CTGraphOptions Penna(int depth) {  // Ch. 3 fully aliased configuration
  CTGraphOptions o;
  o.depth = depth;
  o.crash_reward_value = -0.4;
  o.mdp_decision_states = false;
  o.mdp_wait_states = false;
  o.wait_states = {2, 2};
  o.decision_states = {3, 3};
  o.graph_ends = {4, 4};
  o.nr_of_images = 5;
  return o;
}

TEST(CTGraphTest, DefaultsAreTheCt8Config) {
  const CTGraphOptions o;
  EXPECT_EQ(o.depth, 3);
  EXPECT_EQ(o.branching_factor, 2);
  EXPECT_EQ(o.nr_of_images, 18);
  CTGraph env(o);
  EXPECT_EQ(env.action_space().n, 3);
  EXPECT_EQ(env.observation_space().shape, (std::vector<int64_t>{12, 12}));
  EXPECT_EQ(env.observation_space().dtype, env::DType::kUInt8);
  EXPECT_EQ(env.num_leaves(), 8);
  EXPECT_FALSE(env.max_episode_steps().has_value());
  // goal -1: RandomState(3).randint(0, 2, 3) = [0, 0, 1] (numpy 1.24).
  EXPECT_EQ(env.GoalPath(), (std::vector<int>{0, 0, 1}));
  EXPECT_EQ(env.goal(), 1);
}

TEST(CTGraphTest, TransitionTableFromEveryState) {
  CTGraphOptions o;
  o.crash_reward_value = -0.25;
  o.goal = 0;
  // Home: any action → wait, no reward.
  for (int64_t a = 0; a <= 2; ++a) {
    Runner r(o);
    EXPECT_EQ(r.env.state_name(), "home");
    const auto s = r.Step(a);
    EXPECT_EQ(r.env.state_name(), "wait");
    EXPECT_EQ(s.reward, 0.0);
    EXPECT_FALSE(s.done());
  }
  // Wait (before d decisions): 0 → decision; 1, 2 → crash (terminal, crash reward).
  for (int64_t a = 0; a <= 2; ++a) {
    Runner r(o);
    r.Step(0);
    const auto s = r.Step(a);
    if (a == 0) {
      EXPECT_EQ(r.env.state_name(), "decision");
      EXPECT_FALSE(s.done());
      EXPECT_EQ(s.reward, 0.0);
    } else {
      EXPECT_EQ(r.env.state_name(), "crash");
      EXPECT_TRUE(s.terminated);
      EXPECT_EQ(s.reward, -0.25);
      EXPECT_EQ(r.obs, r.Image(1));  // crash image
      EXPECT_THROW(r.Step(0), UsageError);
    }
  }
  // Decision: 1, 2 → wait recording branch a−1; 0 → crash.
  for (int64_t a = 0; a <= 2; ++a) {
    Runner r(o);
    r.Step(0);
    r.Step(0);
    const auto s = r.Step(a);
    if (a == 0) {
      EXPECT_EQ(r.env.state_name(), "crash");
      EXPECT_TRUE(s.terminated);
      EXPECT_EQ(s.reward, -0.25);
    } else {
      EXPECT_EQ(r.env.state_name(), "wait");
      EXPECT_EQ(r.env.decisions_taken(), 1);
      EXPECT_FALSE(s.done());
    }
  }
  // Last wait: 0 → leaf (reward), 1, 2 → crash.
  for (int64_t a = 0; a <= 2; ++a) {
    Runner r(o);
    for (int64_t step : {0, 0, 1, 0, 1, 0, 1}) r.Step(step);
    ASSERT_EQ(r.env.state_name(), "wait");
    ASSERT_EQ(r.env.decisions_taken(), 3);
    const auto s = r.Step(a);
    EXPECT_EQ(r.env.state_name(), a == 0 ? "end" : "crash");
    EXPECT_EQ(s.reward, a == 0 ? 1.0 : -0.25);
    EXPECT_EQ(s.terminated, a != 0);
  }
  // Leaf: any action ends the episode and shows the home image.
  for (int64_t a = 0; a <= 2; ++a) {
    Runner r(o);
    for (int64_t step : {0, 0, 1, 0, 1, 0, 1, 0}) r.Step(step);
    ASSERT_EQ(r.env.state_name(), "end");
    const auto s = r.Step(a);
    EXPECT_TRUE(s.terminated);
    EXPECT_FALSE(s.truncated);
    EXPECT_EQ(s.reward, 0.0);
    EXPECT_EQ(r.env.state_name(), "home");
    EXPECT_EQ(r.obs, r.Image(0));
    EXPECT_THROW(r.Step(a), UsageError);
    r.env.Reset(env::AsBytes(r.obs));
    EXPECT_NO_THROW(r.Step(a));
  }
}

TEST(CTGraphTest, InvalidActionsAndBuffersAreUsageErrors) {
  Runner r{CTGraphOptions{}};
  EXPECT_THROW(r.Step(3), UsageError);
  EXPECT_THROW(r.Step(-1), UsageError);
  std::vector<uint8_t> small(10);
  EXPECT_THROW(r.env.Step(env::Action::Discrete(0), env::AsBytes(small)), UsageError);
  CTGraph fresh{CTGraphOptions{}};
  std::vector<uint8_t> obs(144);
  EXPECT_THROW(fresh.Step(env::Action::Discrete(0), env::AsBytes(obs)), UsageError);  // no Reset
}

TEST(CTGraphTest, OptimalEpisodeRewardsOnStep2dPlus2AndEndsOn2dPlus3) {
  for (int64_t goal = 0; goal < 8; ++goal) {
    CTGraphOptions o;
    o.goal = goal;
    Runner r(o);
    const auto actions = r.env.OptimalActions(goal);
    ASSERT_EQ(actions.size(), 9u);  // 2d + 3
    double total = 0;
    for (size_t t = 0; t < actions.size(); ++t) {
      const auto s = r.Step(actions[t]);
      total += s.reward;
      const size_t step = t + 1;
      EXPECT_EQ(s.reward, step == 8 ? 1.0 : 0.0) << "goal " << goal << " step " << step;
      EXPECT_EQ(s.terminated, step == 9) << "goal " << goal << " step " << step;
      if (step == 8) {
        // Reward cue: the central 6×6 block is 254 on the goal leaf.
        for (int y = 0; y < 12; ++y) {
          for (int x = 0; x < 12; ++x) {
            const bool cue = y >= 3 && y < 9 && x >= 3 && x < 9;
            const auto leaf_image = r.Image(r.env.current_image());
            if (cue) {
              EXPECT_EQ(r.obs[y * 12 + x], 254);
            } else {
              EXPECT_EQ(r.obs[y * 12 + x], leaf_image[y * 12 + x]);
            }
          }
        }
      }
    }
    EXPECT_EQ(total, 1.0);
  }
}

TEST(CTGraphTest, WrongLeafGivesZeroAndABlackCue) {
  CTGraphOptions o;
  o.goal = 5;
  Runner r(o);
  for (int64_t a : PathTo(r.env, 2)) {
    const auto s = r.Step(a);
    EXPECT_EQ(s.reward, 0.0);
  }
  ASSERT_EQ(r.env.state_name(), "end");
  for (int y = 3; y < 9; ++y) {
    for (int x = 3; x < 9; ++x) EXPECT_EQ(r.obs[y * 12 + x], 0);
  }
  EXPECT_TRUE(r.Step(1).terminated);
}

TEST(CTGraphTest, EndOnArrivalTerminatesOnTheLeaf) {
  CTGraphOptions o;
  o.goal = 6;
  o.end_on_arrival = true;
  Runner r(o);
  const auto actions = r.env.OptimalActions(6);
  ASSERT_EQ(actions.size(), 8u);  // 2d + 2
  for (size_t t = 0; t < actions.size(); ++t) {
    const auto s = r.Step(actions[t]);
    EXPECT_EQ(s.terminated, t + 1 == 8);
    EXPECT_EQ(s.reward, t + 1 == 8 ? 1.0 : 0.0);
  }
  EXPECT_EQ(r.env.state_name(), "end");
  EXPECT_EQ(r.obs[6 * 12 + 6], 254);
  EXPECT_THROW(r.Step(0), UsageError);
}

TEST(CTGraphTest, PomdpWaitIndexMapsOfTheReference) {
  // d3_imgseed1_pomdp_wait: waits [2,2], decisions [3,9], ends [10,17].
  std::map<std::string, int> decision_image;
  std::map<int64_t, int> leaf_image;
  for (int64_t leaf = 0; leaf < 8; ++leaf) {
    Runner r{CTGraphOptions{}};
    std::string path;
    for (int64_t a : PathTo(r.env, leaf)) {
      r.Step(a);
      const auto state = r.env.state_name();
      if (state == "wait") {
        EXPECT_EQ(r.env.current_image(), 2);
        EXPECT_EQ(r.obs, r.Image(2));
      } else if (state == "decision") {
        decision_image[path] = r.env.current_image();
        EXPECT_EQ(r.obs, r.Image(r.env.current_image()));
      }
      if (state == "wait" && r.env.decisions_taken() > static_cast<int>(path.size())) {
        path += static_cast<char>('0' + a - 1);
      }
    }
    ASSERT_EQ(r.env.state_name(), "end");
    leaf_image[leaf] = r.env.current_image();
  }
  // DPs in BFS order map to 3, 4, ...
  const std::map<std::string, int> expected_dp = {{"", 3},   {"0", 4},  {"1", 5}, {"00", 6},
                                                  {"01", 7}, {"10", 8}, {"11", 9}};
  EXPECT_EQ(decision_image, expected_dp);
  // Leaf P → 10 + ((P − 1) mod 8): 000 → 17, 001 → 10, ..., 111 → 16.
  const std::map<int64_t, int> expected_leaf = {{0, 17}, {1, 10}, {2, 11}, {3, 12},
                                                {4, 13}, {5, 14}, {6, 15}, {7, 16}};
  EXPECT_EQ(leaf_image, expected_leaf);
}

TEST(CTGraphTest, FullMdpGivesEveryWaitStateItsOwnImage) {
  // d3_imgseed1: waits [2,16], decisions [17,23], ends [24,31], both MDP flags.
  CTGraphOptions o;
  o.mdp_wait_states = true;
  o.wait_states = {2, 16};
  o.decision_states = {17, 23};
  o.graph_ends = {24, 31};
  o.nr_of_images = 32;
  std::set<int> waits;
  std::set<int> leaves;
  for (int64_t leaf = 0; leaf < 8; ++leaf) {
    Runner r(o);
    for (int64_t a : PathTo(r.env, leaf)) {
      r.Step(a);
      if (r.env.state_name() == "wait") waits.insert(r.env.current_image());
    }
    leaves.insert(r.env.current_image());
  }
  EXPECT_EQ(waits.size(), 15u);
  EXPECT_EQ(*waits.begin(), 2);
  EXPECT_EQ(*waits.rbegin(), 16);
  EXPECT_EQ(leaves.size(), 8u);
}

TEST(CTGraphTest, FullyAliasedPennaConfig) {
  Runner r(Penna(2));
  EXPECT_EQ(r.obs, r.Image(0));
  const std::map<std::string, int> image_of = {{"wait", 2}, {"decision", 3}, {"end", 4}};
  for (int64_t a : PathTo(r.env, 3)) {
    r.Step(a);
    EXPECT_EQ(r.env.current_image(), image_of.at(std::string(r.env.state_name())));
  }
  // Crash gives −0.4.
  Runner c(Penna(2));
  c.Step(0);
  const auto s = c.Step(2);
  EXPECT_EQ(s.reward, -0.4);
  EXPECT_TRUE(s.terminated);
  EXPECT_EQ(c.env.current_image(), 1);
}

TEST(CTGraphTest, NonMdpStatesDrawFromTheirRange) {
  CTGraphOptions o = Penna(3);
  o.wait_states = {2, 5};
  o.decision_states = {6, 8};
  o.graph_ends = {9, 10};
  o.nr_of_images = 11;
  std::set<int> waits;
  std::set<int> decisions;
  Runner r(o);
  for (int episode = 0; episode < 50; ++episode) {
    r.env.Reset(env::AsBytes(r.obs));
    EXPECT_EQ(r.env.current_image(), 0);
    for (int64_t a : PathTo(r.env, 0)) {
      r.Step(a);
      if (r.env.state_name() == "wait") waits.insert(r.env.current_image());
      if (r.env.state_name() == "decision") decisions.insert(r.env.current_image());
      if (r.env.state_name() == "end") {
        EXPECT_GE(r.env.current_image(), 9);
        EXPECT_LE(r.env.current_image(), 10);
      }
    }
  }
  EXPECT_EQ(waits, (std::set<int>{2, 3, 4, 5}));
  EXPECT_EQ(decisions, (std::set<int>{6, 7, 8}));
}

TEST(CTGraphTest, LinearRewardByHand) {
  CTGraphOptions o;
  o.reward_distribution = "linear";
  o.high_reward_value = 2.0;
  o.goal = 0;  // path 000
  struct Case {
    int64_t leaf;
    double reward;
    uint8_t cue;
  };
  // weights (3, 2, 1): 011 matches the first decision only → 3/6; 100 → 3/6 for the last two;
  // 001 → 5/6; 111 → 0.
  const Case cases[] = {
      {0, 2.0, 254}, {3, 1.0, 127}, {4, 2.0 * 3 / 6, 127}, {1, 5.0 / 6 * 2.0, 211}, {7, 0.0, 0}};
  for (const auto& c : cases) {
    Runner r(o);
    double reward = 0;
    for (int64_t a : PathTo(r.env, c.leaf)) reward += r.Step(a).reward;
    EXPECT_DOUBLE_EQ(reward, c.reward) << c.leaf;
    EXPECT_EQ(r.obs[5 * 12 + 5], c.cue) << c.leaf;  // 254 · r / high, truncated
  }
}

TEST(CTGraphTest, WaitProbabilityWithSeededRng) {
  CTGraphOptions o;
  o.wait_prob = 0.5;
  o.goal = 0;
  CTGraph env(o);
  std::vector<uint8_t> obs(144);
  int stays = 0;
  int waits = 0;
  std::vector<std::string> trace;
  env.Reset(123, env::AsBytes(obs));
  env.Step(env::Action::Discrete(0), env::AsBytes(obs));
  for (int i = 0; i < 2000; ++i) {
    ASSERT_EQ(env.state_name(), "wait");
    const int image = env.current_image();
    const int before = env.decisions_taken();
    env.Step(env::Action::Discrete(0), env::AsBytes(obs));
    ++waits;
    if (env.state_name() == "wait") {
      ++stays;
      EXPECT_EQ(env.decisions_taken(), before);
      EXPECT_EQ(env.current_image(), image);
      trace.push_back("stay");
      continue;
    }
    trace.push_back(std::string(env.state_name()));
    if (env.state_name() == "decision") {
      env.Step(env::Action::Discrete(1), env::AsBytes(obs));
    } else {  // reached the leaf: finish and start again
      env.Step(env::Action::Discrete(0), env::AsBytes(obs));
      env.Reset(env::AsBytes(obs));
      env.Step(env::Action::Discrete(0), env::AsBytes(obs));
    }
  }
  EXPECT_NEAR(static_cast<double>(stays) / waits, 0.5, 0.05);
  // Same seed → same trace.
  CTGraph again(o);
  again.Reset(123, env::AsBytes(obs));
  again.Step(env::Action::Discrete(0), env::AsBytes(obs));
  std::vector<std::string> trace2;
  for (int i = 0; i < 2000; ++i) {
    again.Step(env::Action::Discrete(0), env::AsBytes(obs));
    if (again.state_name() == "wait") {
      trace2.push_back("stay");
      continue;
    }
    trace2.push_back(std::string(again.state_name()));
    if (again.state_name() == "decision") {
      again.Step(env::Action::Discrete(1), env::AsBytes(obs));
    } else {
      again.Step(env::Action::Discrete(0), env::AsBytes(obs));
      again.Reset(env::AsBytes(obs));
      again.Step(env::Action::Discrete(0), env::AsBytes(obs));
    }
  }
  EXPECT_EQ(trace, trace2);
}

// A stochastic configuration: random wait/decision images, wait probability, reward noise,
// read noise and rotation.
CTGraphOptions Stochastic() {
  CTGraphOptions o;
  o.mdp_decision_states = false;
  o.wait_states = {2, 4};
  o.decision_states = {5, 7};
  o.graph_ends = {8, 15};
  o.nr_of_images = 16;
  o.wait_prob = 0.3;
  o.stochastic_sampling = true;
  o.reward_std = 0.1;
  o.noise_on_images_on_read = 20;
  o.small_rotation_on_read = 15;
  o.goal = 3;
  return o;
}

std::vector<std::vector<uint8_t>> Trajectory(CTGraph& env, uint64_t seed, int steps,
                                             std::vector<double>* rewards) {
  std::vector<uint8_t> obs(env.observation_space().bytes());
  std::vector<std::vector<uint8_t>> frames;
  env.Reset(seed, env::AsBytes(obs));
  frames.push_back(obs);
  for (int i = 0; i < steps; ++i) {
    // Walk to the goal: 0 at home, wait and leaf; the goal branch at decision points.
    const int64_t a = env.state_name() == "decision"
                          ? env.GoalPath()[static_cast<size_t>(env.decisions_taken())] + 1
                          : 0;
    const auto s = env.Step(env::Action::Discrete(a), env::AsBytes(obs));
    rewards->push_back(s.reward);
    frames.push_back(obs);
    if (s.done()) env.Reset(env::AsBytes(obs));
  }
  return frames;
}

TEST(CTGraphTest, DeterministicUnderTheSameSeed) {
  CTGraph a(Stochastic());
  CTGraph b(Stochastic());
  std::vector<double> ra;
  std::vector<double> rb;
  const auto fa = Trajectory(a, 77, 300, &ra);
  const auto fb = Trajectory(b, 77, 300, &rb);
  EXPECT_EQ(fa, fb);
  EXPECT_EQ(ra, rb);
  std::vector<double> rc;
  CTGraph c(Stochastic());
  EXPECT_NE(Trajectory(c, 78, 300, &rc), fa);
  // Leaf rewards are noisy around 1.
  std::set<double> positive;
  for (double r : ra) {
    if (r != 0.0) positive.insert(r);
  }
  ASSERT_GE(positive.size(), 2u);
  for (double r : positive) EXPECT_NEAR(r, 1.0, 0.6);
}

TEST(CTGraphTest, StepAndResetDoNotAllocate) {
  for (const CTGraphOptions& o : {CTGraphOptions{}, Stochastic(), Penna(3)}) {
    const int64_t at_start = g_allocations.load();
    CTGraph env(o);
    EXPECT_GT(g_allocations.load(), at_start);  // the counter is live: construction allocates
    std::vector<uint8_t> obs(env.observation_space().bytes());
    env.Reset(1, env::AsBytes(obs));
    Rng actions(4);
    const int64_t before = g_allocations.load();
    for (int i = 0; i < 2000; ++i) {
      // Mostly forward moves so that leaves are reached too.
      const int64_t a = actions.Uniform() < 0.6 ? (env.state_name() == "decision" ? 1 : 0)
                                                : static_cast<int64_t>(actions.Below(3));
      if (env.Step(env::Action::Discrete(a), env::AsBytes(obs)).done()) {
        env.Reset(env::AsBytes(obs));
      }
    }
    EXPECT_EQ(g_allocations.load() - before, 0);
  }
}

TEST(CTGraphTest, NoiseOnReadStaysWithinTheNoiseBand) {
  CTGraphOptions o;
  o.noise_on_images_on_read = 5;  // high value 249; rotation 1 → never rotated
  Runner r(o);
  const auto home = r.Image(0);
  EXPECT_EQ(*std::max_element(home.begin(), home.end()), 249);
  bool any_noise = false;
  for (int i = 0; i < 144; ++i) {
    EXPECT_GE(r.obs[i], home[i]);
    EXPECT_LE(r.obs[i], home[i] + 5);
    any_noise |= r.obs[i] != home[i];
  }
  EXPECT_TRUE(any_noise);
}

TEST(CTGraphTest, CheckpointResumesBitIdentically) {
  CTGraph a(Stochastic());
  std::vector<uint8_t> obs(144);
  a.Reset(5, env::AsBytes(obs));
  a.Step(env::Action::Discrete(0), env::AsBytes(obs));
  a.Step(env::Action::Discrete(0), env::AsBytes(obs));
  const auto state = a.GetState();
  CTGraph b(Stochastic());
  b.SetState(state);
  std::vector<uint8_t> obs_b(144);
  for (int i = 0; i < 50; ++i) {
    const int64_t action = a.state_name() == "decision" ? 1 : 0;
    const auto sa = a.Step(env::Action::Discrete(action), env::AsBytes(obs));
    const auto sb = b.Step(env::Action::Discrete(action), env::AsBytes(obs_b));
    ASSERT_EQ(obs, obs_b) << i;
    ASSERT_EQ(sa.reward, sb.reward);
    ASSERT_EQ(sa.terminated, sb.terminated);
    ASSERT_EQ(a.state_name(), b.state_name());
    if (sa.done()) {
      a.Reset(env::AsBytes(obs));
      b.Reset(env::AsBytes(obs_b));
    }
  }
  EXPECT_THROW(b.SetState(nlohmann::json{{"state", 1}}), UsageError);
}

TEST(CTGraphTest, MaxEpisodeStepsTruncates) {
  CTGraphOptions o;
  o.max_episode_steps = 4;
  Runner r(o);
  EXPECT_EQ(r.env.max_episode_steps(), 4);
  const int64_t actions[] = {0, 0, 1, 0};  // home → wait → decision → wait → decision
  for (int t = 1; t <= 4; ++t) {
    const auto s = r.Step(actions[t - 1]);
    EXPECT_EQ(s.truncated, t == 4);
    EXPECT_FALSE(s.terminated);
  }
  EXPECT_THROW(r.Step(0), UsageError);
}

TEST(CTGraphTest, AutomaticGoalChanges) {
  CTGraphOptions o;
  o.min_static_reward_episodes = 2;
  o.max_static_reward_episodes = 3;  // period U[2, 3) = 2 episodes
  CTGraph env(o);
  std::vector<uint8_t> obs(144);
  std::vector<int64_t> goals;
  env.Reset(9, env::AsBytes(obs));
  for (int episode = 0; episode < 40; ++episode) {
    env.Step(env::Action::Discrete(1), env::AsBytes(obs));  // first step of the episode
    goals.push_back(env.goal());
    env.Step(env::Action::Discrete(1), env::AsBytes(obs));  // crash
    env.Reset(env::AsBytes(obs));
  }
  // The goal is re-drawn on the first step of episodes 2, 4, 6, ... (1-based).
  int changes = 0;
  for (size_t i = 1; i < goals.size(); ++i) {
    if (goals[i] != goals[i - 1]) {
      ++changes;
      EXPECT_EQ(i % 2, 1u) << i;
    }
  }
  EXPECT_GE(changes, 10);
}

TEST(CTGraphTest, OneHotObservations) {
  // metarl_d2: 16 images, ranges [2,8]/[9,11]/[12,15], both MDP flags, crash −0.01.
  CTGraphOptions o;
  o.general_seed = 2;
  o.depth = 2;
  o.crash_reward_value = -0.01;
  o.mdp_wait_states = true;
  o.wait_states = {2, 8};
  o.decision_states = {9, 11};
  o.graph_ends = {12, 15};
  o.nr_of_images = 16;
  o.observation = "onehot";
  Runner r(o);
  EXPECT_EQ(r.env.observation_space().shape, (std::vector<int64_t>{17}));
  EXPECT_EQ(r.env.GoalPath(), (std::vector<int>{0, 1}));  // RandomState(2).randint(0, 2, 2)
  auto expect_one_hot = [&](int index, uint8_t cue) {
    for (int i = 0; i < 17; ++i) {
      EXPECT_EQ(r.obs[i], i == index ? 254 : (i == 16 ? cue : 0)) << i;
    }
  };
  expect_one_hot(0, 0);
  for (int64_t a : PathTo(r.env, 1)) {
    r.Step(a);
    if (r.env.state_name() != "end") expect_one_hot(r.env.current_image(), 0);
  }
  ASSERT_EQ(r.env.state_name(), "end");
  expect_one_hot(r.env.current_image(), 254);
}

TEST(CTGraphTest, BranchingThreeUsesThreeBranchActions) {
  CTGraphOptions o;
  o.general_seed = 2;
  o.depth = 2;
  o.branching_factor = 3;
  o.mdp_wait_states = true;
  o.wait_states = {2, 14};
  o.decision_states = {15, 18};
  o.graph_ends = {19, 27};
  o.nr_of_images = 28;
  o.goal = 8;  // path 22
  Runner r(o);
  EXPECT_EQ(r.env.action_space().n, 4);
  EXPECT_EQ(r.env.OptimalActions(8), (std::vector<int64_t>{0, 0, 3, 0, 3, 0, 0}));
  double total = 0;
  for (int64_t a : r.env.OptimalActions(8)) total += r.Step(a).reward;
  EXPECT_EQ(total, 1.0);
  EXPECT_NEAR(r.env.RandomSuccessProbability(), std::pow(0.25, 5), 1e-15);

  // The reference's index map for b = 3 (metarl_d2_b3): idx = (max(code − 1, 0) mod size) +
  // start with code = 3^k + Σ path_i·3^(k−1−i). It aliases: the third child's decision point
  // wraps around onto the root's image 15.
  struct Visit {
    int64_t leaf;
    std::vector<int> images;  // after each action of PathTo(leaf)
  };
  const Visit visits[] = {
      {0, {2, 15, 4, 17, 10, 27}},  // 00: wait k=1 → 4, DP "0" → 17, wait "00" → 10, leaf → 27
      {1, {2, 15, 4, 17, 11, 19}},
      {7, {2, 15, 6, 15, 4, 25}},  // 21
      {8, {2, 15, 6, 15, 5, 26}},  // 22
  };
  for (const auto& v : visits) {
    Runner b3(o);
    std::vector<int> images;
    for (int64_t a : PathTo(b3.env, v.leaf)) {
      b3.Step(a);
      images.push_back(b3.env.current_image());
    }
    EXPECT_EQ(images, v.images) << v.leaf;
  }
}

TEST(CTGraphTest, DescribeAndDistinctObservations) {
  CTGraph env{CTGraphOptions{}};
  const auto d = env.Describe();
  EXPECT_EQ(d["depth"], 3);
  EXPECT_EQ(d["branching"], 2);
  EXPECT_EQ(d["num_leaves"], 8);
  EXPECT_EQ(d["goal"], 1);
  EXPECT_EQ(d["optimal_actions"], (std::vector<int64_t>{0, 0, 1, 0, 1, 0, 2, 0, 0}));
  EXPECT_DOUBLE_EQ(d["p_random_success"].get<double>(), 1.0 / 2187.0);  // 1/3^7
  EXPECT_EQ(d["mdp_size"], 32);
  const auto all = env.DistinctObservations();
  ASSERT_EQ(all.size(), 18u);
  EXPECT_EQ(all[0].label, "0 home");
  EXPECT_EQ(all[1].label, "1 crash");
  EXPECT_EQ(all[2].label, "2 wait");
  EXPECT_EQ(all[3].label, "3 decision");
  EXPECT_EQ(all[17].label, "17 end");
  const auto six = ComputeRandomSet(1, 6, 0);
  EXPECT_EQ(all[5].pixels, std::vector<uint8_t>(six.begin() + 5 * 144, six.end()));
}

TEST(CTGraphTest, SetGoal) {
  Runner r{CTGraphOptions{}};
  r.env.SetGoal(6);
  EXPECT_EQ(r.env.goal(), 6);
  EXPECT_EQ(r.env.GoalPath(), (std::vector<int>{1, 1, 0}));
  double total = 0;
  for (int64_t a : r.env.OptimalActions(6)) total += r.Step(a).reward;
  EXPECT_EQ(total, 1.0);
  EXPECT_THROW(r.env.SetGoal(8), UsageError);
  EXPECT_THROW(r.env.SetGoal(-1), UsageError);
}

// ConfigError naming `key` for `overrides` applied to the default config.
void ExpectConfigError(const std::string& yaml, const std::string& key) {
  const Json tree = ParseYaml(yaml);
  try {
    CTGraphSchema().Parse(tree);
    ADD_FAILURE() << "no ConfigError for: " << yaml;
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr(key)) << yaml;
  }
}

TEST(CTGraphTest, ConfigErrors) {
  ExpectConfigError("graph_shape: {depth: 0}", "graph_shape.depth");
  ExpectConfigError("graph_shape: {branching_factor: 1}", "graph_shape.branching_factor");
  ExpectConfigError("graph_shape: {wait_prob: 1.0}", "graph_shape.wait_prob");
  ExpectConfigError("graph_shape: {wait_prob: -0.1}", "graph_shape.wait_prob");
  ExpectConfigError("goal: 8", "goal");
  ExpectConfigError("goal: -2", "goal");
  ExpectConfigError("observations: {decision_states: [2, 9]}", "overlap");
  ExpectConfigError("observations: {graph_ends: [9, 17]}", "overlap");
  ExpectConfigError("observations: {decision_states: [3, 8]}", "observations.decision_states");
  ExpectConfigError("observations: {MDP_wait_s: true}", "observations.wait_states");
  ExpectConfigError("image_dataset: {nr_of_images: 17}", "image_dataset.nr_of_images");
  ExpectConfigError("observations: {wait_states: [1, 2]}", "reserved");
  ExpectConfigError("observations: {wait_states: [2, 1]}", "observations.wait_states");
  ExpectConfigError("observations: {wait_states: [2]}", "observations.wait_states");
  ExpectConfigError("reward: {reward_distribution: uniform}", "reward.reward_distribution");
  ExpectConfigError("reward: {min_static_reward_episodes: 5, max_static_reward_episodes: 5}",
                    "reward.min_static_reward_episodes");
  ExpectConfigError("reward: {high_reward_value: 0}", "reward.high_reward_value");
  ExpectConfigError("observation: rgb", "observation");
  ExpectConfigError("image_dataset: {small_rotation_on_read: 0}",
                    "image_dataset.small_rotation_on_read");
  ExpectConfigError("image_dataset: {seed: -1}", "image_dataset.seed");
  ExpectConfigError("graph_shape: {depth: 40}", "2^30");
  ExpectConfigError("graph_shape: {dpeth: 3}", "dpeth");
  ExpectConfigError("max_episode_steps: -1", "max_episode_steps");
  // Depth 5 with the CT8 ranges: too few decision images for an MDP.
  ExpectConfigError("graph_shape: {depth: 5}", "31 decision states");
  // Direct construction validates as well.
  CTGraphOptions bad;
  bad.depth = 0;
  EXPECT_THROW(CTGraph{bad}, ConfigError);
}

TEST(CTGraphTest, RegisteredWithCliOptions) {
  const auto& type = env::EnvironmentRegistry::Global().Get("ctgraph", "environment");
  EXPECT_EQ(type.action_kind, "discrete");
  std::map<std::string, std::string> flags;
  for (const auto& c : type.cli_options) flags[c.flag] = c.config_key;
  EXPECT_EQ(flags.at("--depth"), "graph_shape.depth");
  EXPECT_EQ(flags.at("--branching"), "graph_shape.branching_factor");
  EXPECT_EQ(flags.at("--goal"), "goal");
  EXPECT_EQ(flags.at("--observation"), "observation");
  EXPECT_EQ(flags.at("--wait-prob"), "graph_shape.wait_prob");
  const auto env = env::MakeEnvironment("ctgraph", ParseYaml("graph_shape: {depth: 2}"));
  EXPECT_EQ(env->Describe()["num_leaves"], 4);
  EXPECT_EQ(type.resolve(Json::object())["observations"]["decision_states"],
            (std::vector<int>{3, 9}));
}

TEST(CTGraphTest, EveryShippedConfigLoadsAndIsSolvable) {
  const auto& type = env::EnvironmentRegistry::Global().Get("ctgraph", "environment");
  const std::filesystem::path dir =
      std::filesystem::path(NEUROMOD_SOURCE_DIR) / "configs" / "envs" / "ctgraph";
  std::set<std::string> on_disk;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().extension() == ".yaml") on_disk.insert(entry.path().filename().string());
  }
  EXPECT_EQ(on_disk,
            std::set<std::string>(type.shipped_configs.begin(), type.shipped_configs.end()));
  for (const auto& name : type.shipped_configs) {
    SCOPED_TRACE(name);
    const auto tree = LoadYamlFile((dir / name).string());
    auto base = type.factory(tree);
    auto* env = dynamic_cast<CTGraph*>(base.get());
    ASSERT_NE(env, nullptr);
    std::vector<uint8_t> obs(env->observation_space().bytes());
    for (int64_t leaf : {int64_t{0}, env->num_leaves() - 1}) {
      env->SetGoal(leaf);
      env->Reset(env::AsBytes(obs));
      double total = 0;
      env::StepResult s;
      for (int64_t a : env->OptimalActions(leaf)) {
        s = env->Step(env::Action::Discrete(a), env::AsBytes(obs));
        total += s.reward;
      }
      EXPECT_TRUE(s.terminated);
      EXPECT_DOUBLE_EQ(total, env->options().high_reward_value);
    }
  }
  // Spot checks of the reference values.
  const auto ct8 =
      CTGraphSchema().Parse(LoadYamlFile((dir / "d3_imgseed1_pomdp_wait.yaml").string()));
  const CTGraphOptions defaults;
  EXPECT_EQ(CTGraphSchema().ToJson(ct8), CTGraphSchema().ToJson(defaults));
  const auto metarl = CTGraphSchema().Parse(LoadYamlFile((dir / "metarl_d2_b3.yaml").string()));
  EXPECT_EQ(metarl.branching_factor, 3);
  EXPECT_EQ(metarl.crash_reward_value, -0.01);
  EXPECT_EQ(metarl.observation, "onehot");
  const auto penna = CTGraphSchema().Parse(LoadYamlFile((dir / "penna_d3.yaml").string()));
  EXPECT_EQ(penna.crash_reward_value, -0.4);
  EXPECT_FALSE(penna.mdp_decision_states);
  EXPECT_FALSE(penna.mdp_wait_states);
  EXPECT_EQ(penna.nr_of_images, 5);
  const auto seed2 = CTGraphSchema().Parse(LoadYamlFile((dir / "d2_imgseed2.yaml").string()));
  EXPECT_EQ(seed2.image_seed, 2);
}

}  // namespace
}  // namespace neuromod::envs::ctgraph

namespace neuromod::envs::ctgraph {
namespace {

TEST(CTGraphDataset, InstancesShareOneReadOnlyDataset) {
  CTGraph a(CTGraphOptions{}), b(CTGraphOptions{});
  EXPECT_EQ(a.dataset().data(), b.dataset().data());  // computed once
  CTGraphOptions other;
  other.image_seed = 2;
  CTGraph c(other);
  EXPECT_NE(a.dataset().data(), c.dataset().data());
  EXPECT_EQ(a.dataset().size(), c.dataset().size());
}

}  // namespace
}  // namespace neuromod::envs::ctgraph
