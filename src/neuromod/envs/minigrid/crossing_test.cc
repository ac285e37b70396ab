// CrossingEnv: seed -> layout equality with Farama Minigrid (golden layouts printed by
// tools/golden/minigrid_layouts.py from numpy's real Generator), dynamics (turns, blocked moves,
// lava, goal reward formula, truncation, no-op actions), the 3-action restriction, determinism,
// checkpoints, registry/config handling and the shipped MG10 configs.
#include "neuromod/envs/minigrid/crossing.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "neuromod/core/config_io.h"
#include "neuromod/core/error.h"
#include "neuromod/core/rng.h"
#include "neuromod/env/registry.h"

namespace neuromod::minigrid {
namespace {
namespace crossing_test {

using Layout = std::vector<std::string>;

struct GoldenLayout {
  const char* name;
  uint64_t seed;
  Layout first;   // reset(seed=seed)
  Layout second;  // the following reset() (stream continues)
};

// /usr/bin/python3 tools/golden/minigrid_layouts.py (numpy 1.24.2)
const std::vector<GoldenLayout>& Goldens() {
  static const auto* goldens = new std::vector<GoldenLayout>{
      {"SimpleCrossingS9N1",
       0,
       {"#########", "#.......#", "#.#######", "#.......#", "#.......#", "#.......#", "#.......#",
        "#......G#", "#########"},
       {"#########", "#.......#", "#.......#", "#.......#", "#####.###", "#.......#", "#.......#",
        "#......G#", "#########"}},
      {"SimpleCrossingS9N1",
       1,
       {"#########", "#.......#", "#.......#", "#.......#", "#######.#", "#.......#", "#.......#",
        "#......G#", "#########"},
       {"#########", "#.....#.#", "#.....#.#", "#.....#.#", "#.....#.#", "#.....#.#", "#.......#",
        "#.....#G#", "#########"}},
      {"SimpleCrossingS9N1",
       42,
       {"#########", "#.......#", "#.#######", "#.......#", "#.......#", "#.......#", "#.......#",
        "#......G#", "#########"},
       {"#########", "#.#.....#", "#.#.....#", "#.#.....#", "#.#.....#", "#.#.....#", "#.......#",
        "#.#....G#", "#########"}},
      {"SimpleCrossingS9N1",
       860,
       {"#########", "#.#.....#", "#.#.....#", "#.#.....#", "#.#.....#", "#.#.....#", "#.#.....#",
        "#......G#", "#########"},
       {"#########", "#...#...#", "#.......#", "#...#...#", "#...#...#", "#...#...#", "#...#...#",
        "#...#..G#", "#########"}},
      {"SimpleCrossingS9N1",
       861,
       {"#########", "#.......#", "#...#...#", "#...#...#", "#...#...#", "#...#...#", "#...#...#",
        "#...#..G#", "#########"},
       {"#########", "#.....#.#", "#.....#.#", "#.....#.#", "#.....#.#", "#.....#.#", "#.....#.#",
        "#......G#", "#########"}},
      {"SimpleCrossingS9N1",
       12345,
       {"#########", "#.......#", "#.......#", "#.......#", "#######.#", "#.......#", "#.......#",
        "#......G#", "#########"},
       {"#########", "#.......#", "#.......#", "#.......#", "#.......#", "#.......#", "##.######",
        "#......G#", "#########"}},
      {"SimpleCrossingS9N2",
       0,
       {"#########", "#.....#.#", "#.#######", "#.....#.#", "#.....#.#", "#.....#.#", "#.....#.#",
        "#......G#", "#########"},
       {"#########", "#.#...#.#", "#.#...#.#", "#.#...#.#", "#.#...#.#", "#.#.....#", "#.....#.#",
        "#.#...#G#", "#########"}},
      {"SimpleCrossingS9N2",
       1,
       {"#########", "#.#.....#", "#.#.....#", "#.#.....#", "#.#######", "#.......#", "#.#.....#",
        "#.#....G#", "#########"},
       {"#########", "#.....#.#", "###.#####", "#.....#.#", "#.....#.#", "#.....#.#", "#.......#",
        "#.....#G#", "#########"}},
      {"SimpleCrossingS9N2",
       42,
       {"#########", "#.......#", "#######.#", "#.....#.#", "#.....#.#", "#.....#.#", "#.....#.#",
        "#.....#G#", "#########"},
       {"#########", "#.#...#.#", "#.#...#.#", "#.#...#.#", "#.#.....#", "#.#...#.#", "#.....#.#",
        "#.#...#G#", "#########"}},
      {"SimpleCrossingS9N2",
       860,
       {"#########", "#.#.....#", "#.#######", "#.#.....#", "#.#.....#", "#.#.....#", "#.......#",
        "#.#....G#", "#########"},
       {"#########", "#...#...#", "#.#######", "#.......#", "#...#...#", "#...#...#", "#...#...#",
        "#...#..G#", "#########"}},
      {"SimpleCrossingS9N2",
       861,
       {"#########", "#...#...#", "#...#...#", "#...#...#", "#...#...#", "#...#...#", "##.######",
        "#......G#", "#########"},
       {"#########", "#.......#", "#.#######", "#.......#", "###.#####", "#.......#", "#.......#",
        "#......G#", "#########"}},
      {"SimpleCrossingS9N2",
       12345,
       {"#########", "#.......#", "###.#####", "#.......#", "######.##", "#.......#", "#.......#",
        "#......G#", "#########"},
       {"#########", "#.....#.#", "#.......#", "#.....#.#", "#######.#", "#.....#.#", "#.....#.#",
        "#.....#G#", "#########"}},
      {"SimpleCrossingS9N3",
       0,
       {"#########", "#.......#", "#######.#", "#.....#.#", "#.....#.#", "#.....#.#", "#######.#",
        "#.....#G#", "#########"},
       {"#########", "#.......#", "#.....#.#", "#.....#.#", "#######.#", "#.....#.#", "#######.#",
        "#.....#G#", "#########"}},
      {"SimpleCrossingS9N3",
       1,
       {"#########", "#.....#.#", "#.#...#.#", "#.#.....#", "#######.#", "#.#...#.#", "#.#...#.#",
        "#.#...#G#", "#########"},
       {"#########", "#.....#.#", "#.#.#.#.#", "#.#.#.#.#", "#.#.#.#.#", "#.#.#.#.#", "#.#.#.#.#",
        "#.#.#..G#", "#########"}},
      {"SimpleCrossingS9N3",
       42,
       {"#########", "#.....#.#", "##.######", "#.......#", "#.....#.#", "#.....#.#", "#######.#",
        "#.....#G#", "#########"},
       {"#########", "#.#...#.#", "#.#...#.#", "#.......#", "#.#...#.#", "#.#...#.#", "#######.#",
        "#.#...#G#", "#########"}},
      {"SimpleCrossingS9N3",
       860,
       {"#########", "#.......#", "#######.#", "#.#...#.#", "#.#...#.#", "#.#...#.#", "#.#...#.#",
        "#.#...#G#", "#########"},
       {"#########", "#...#...#", "#.#######", "#...#...#", "#...#...#", "#...#...#", "###.#####",
        "#......G#", "#########"}},
      {"SimpleCrossingS9N3",
       861,
       {"#########", "#...#.#.#", "#...#...#", "#.....#.#", "#...#.#.#", "#...#.#.#", "#######.#",
        "#...#.#G#", "#########"},
       {"#########", "#.......#", "######.##", "#.......#", "#####.###", "#.......#", "######.##",
        "#......G#", "#########"}},
      {"SimpleCrossingS9N3",
       12345,
       {"#########", "#.#.....#", "#.#######", "#.......#", "#######.#", "#.#.....#", "#.#.....#",
        "#.#....G#", "#########"},
       {"#########", "#.....#.#", "#.#...#.#", "#.#...#.#", "#####.###", "#.#...#.#", "#.#...#.#",
        "#.#....G#", "#########"}},
      {"LavaCrossingS9N1",
       0,
       {"#########", "#.......#", "#.LLLLLL#", "#.......#", "#.......#", "#.......#", "#.......#",
        "#......G#", "#########"},
       {"#########", "#.......#", "#.......#", "#.......#", "#LLLL.LL#", "#.......#", "#.......#",
        "#......G#", "#########"}},
      {"LavaCrossingS9N1",
       1,
       {"#########", "#.......#", "#.......#", "#.......#", "#LLLLLL.#", "#.......#", "#.......#",
        "#......G#", "#########"},
       {"#########", "#.....L.#", "#.....L.#", "#.....L.#", "#.....L.#", "#.....L.#", "#.......#",
        "#.....LG#", "#########"}},
      {"LavaCrossingS9N1",
       42,
       {"#########", "#.......#", "#.LLLLLL#", "#.......#", "#.......#", "#.......#", "#.......#",
        "#......G#", "#########"},
       {"#########", "#.L.....#", "#.L.....#", "#.L.....#", "#.L.....#", "#.L.....#", "#.......#",
        "#.L....G#", "#########"}},
      {"LavaCrossingS9N1",
       860,
       {"#########", "#.L.....#", "#.L.....#", "#.L.....#", "#.L.....#", "#.L.....#", "#.L.....#",
        "#......G#", "#########"},
       {"#########", "#...L...#", "#.......#", "#...L...#", "#...L...#", "#...L...#", "#...L...#",
        "#...L..G#", "#########"}},
      {"LavaCrossingS9N1",
       861,
       {"#########", "#.......#", "#...L...#", "#...L...#", "#...L...#", "#...L...#", "#...L...#",
        "#...L..G#", "#########"},
       {"#########", "#.....L.#", "#.....L.#", "#.....L.#", "#.....L.#", "#.....L.#", "#.....L.#",
        "#......G#", "#########"}},
      {"LavaCrossingS9N1",
       12345,
       {"#########", "#.......#", "#.......#", "#.......#", "#LLLLLL.#", "#.......#", "#.......#",
        "#......G#", "#########"},
       {"#########", "#.......#", "#.......#", "#.......#", "#.......#", "#.......#", "#L.LLLLL#",
        "#......G#", "#########"}},
      {"LavaCrossingS9N2",
       0,
       {"#########", "#.....L.#", "#.LLLLLL#", "#.....L.#", "#.....L.#", "#.....L.#", "#.....L.#",
        "#......G#", "#########"},
       {"#########", "#.L...L.#", "#.L...L.#", "#.L...L.#", "#.L...L.#", "#.L.....#", "#.....L.#",
        "#.L...LG#", "#########"}},
      {"LavaCrossingS9N2",
       1,
       {"#########", "#.L.....#", "#.L.....#", "#.L.....#", "#.LLLLLL#", "#.......#", "#.L.....#",
        "#.L....G#", "#########"},
       {"#########", "#.....L.#", "#LL.LLLL#", "#.....L.#", "#.....L.#", "#.....L.#", "#.......#",
        "#.....LG#", "#########"}},
      {"LavaCrossingS9N2",
       42,
       {"#########", "#.......#", "#LLLLLL.#", "#.....L.#", "#.....L.#", "#.....L.#", "#.....L.#",
        "#.....LG#", "#########"},
       {"#########", "#.L...L.#", "#.L...L.#", "#.L...L.#", "#.L.....#", "#.L...L.#", "#.....L.#",
        "#.L...LG#", "#########"}},
      {"LavaCrossingS9N2",
       860,
       {"#########", "#.L.....#", "#.LLLLLL#", "#.L.....#", "#.L.....#", "#.L.....#", "#.......#",
        "#.L....G#", "#########"},
       {"#########", "#...L...#", "#.LLLLLL#", "#.......#", "#...L...#", "#...L...#", "#...L...#",
        "#...L..G#", "#########"}},
      {"LavaCrossingS9N2",
       861,
       {"#########", "#...L...#", "#...L...#", "#...L...#", "#...L...#", "#...L...#", "#L.LLLLL#",
        "#......G#", "#########"},
       {"#########", "#.......#", "#.LLLLLL#", "#.......#", "#LL.LLLL#", "#.......#", "#.......#",
        "#......G#", "#########"}},
      {"LavaCrossingS9N2",
       12345,
       {"#########", "#.......#", "#LL.LLLL#", "#.......#", "#LLLLL.L#", "#.......#", "#.......#",
        "#......G#", "#########"},
       {"#########", "#.....L.#", "#.......#", "#.....L.#", "#LLLLLL.#", "#.....L.#", "#.....L.#",
        "#.....LG#", "#########"}},
      {"LavaCrossingS9N3",
       0,
       {"#########", "#.......#", "#LLLLLL.#", "#.....L.#", "#.....L.#", "#.....L.#", "#LLLLLL.#",
        "#.....LG#", "#########"},
       {"#########", "#.......#", "#.....L.#", "#.....L.#", "#LLLLLL.#", "#.....L.#", "#LLLLLL.#",
        "#.....LG#", "#########"}},
      {"LavaCrossingS9N3",
       1,
       {"#########", "#.....L.#", "#.L...L.#", "#.L.....#", "#LLLLLL.#", "#.L...L.#", "#.L...L.#",
        "#.L...LG#", "#########"},
       {"#########", "#.....L.#", "#.L.L.L.#", "#.L.L.L.#", "#.L.L.L.#", "#.L.L.L.#", "#.L.L.L.#",
        "#.L.L..G#", "#########"}},
      {"LavaCrossingS9N3",
       42,
       {"#########", "#.....L.#", "#L.LLLLL#", "#.......#", "#.....L.#", "#.....L.#", "#LLLLLL.#",
        "#.....LG#", "#########"},
       {"#########", "#.L...L.#", "#.L...L.#", "#.......#", "#.L...L.#", "#.L...L.#", "#LLLLLL.#",
        "#.L...LG#", "#########"}},
      {"LavaCrossingS9N3",
       860,
       {"#########", "#.......#", "#LLLLLL.#", "#.L...L.#", "#.L...L.#", "#.L...L.#", "#.L...L.#",
        "#.L...LG#", "#########"},
       {"#########", "#...L...#", "#.LLLLLL#", "#...L...#", "#...L...#", "#...L...#", "#LL.LLLL#",
        "#......G#", "#########"}},
      {"LavaCrossingS9N3",
       861,
       {"#########", "#...L.L.#", "#...L...#", "#.....L.#", "#...L.L.#", "#...L.L.#", "#LLLLLL.#",
        "#...L.LG#", "#########"},
       {"#########", "#.......#", "#LLLLL.L#", "#.......#", "#LLLL.LL#", "#.......#", "#LLLLL.L#",
        "#......G#", "#########"}},
      {"LavaCrossingS9N3",
       12345,
       {"#########", "#.L.....#", "#.LLLLLL#", "#.......#", "#LLLLLL.#", "#.L.....#", "#.L.....#",
        "#.L....G#", "#########"},
       {"#########", "#.....L.#", "#.L...L.#", "#.L...L.#", "#LLLL.LL#", "#.L...L.#", "#.L...L.#",
        "#.L....G#", "#########"}},
  };
  return *goldens;
}

CrossingOptions Options(const std::string& name, int num_actions = 7, int64_t layout_seed = -1,
                        int max_steps = 0) {
  CrossingOptions o;
  o.name = name;
  o.num_actions = num_actions;
  o.fixed_layout_seed = layout_seed;
  o.max_steps = max_steps;
  return o;
}

struct Runner {
  explicit Runner(const CrossingOptions& o) : env(o), obs(kViewEncodingSize) {}
  void Reset(uint64_t seed) { env.Reset(seed, env::AsBytes(obs)); }
  void Reset() { env.Reset(env::AsBytes(obs)); }
  env::StepResult Step(int64_t a) { return env.Step(env::Action::Discrete(a), env::AsBytes(obs)); }
  CrossingEnv env;
  std::vector<uint8_t> obs;
};

TEST(CrossingLayout, SeedsGiveFaramaLayoutsForEveryVariant) {
  ASSERT_EQ(Goldens().size(), 36U);
  for (const auto& g : Goldens()) {
    Runner r(Options(g.name));
    r.Reset(g.seed);
    EXPECT_EQ(r.env.grid().ToStrings(), g.first) << g.name << " seed " << g.seed;
    r.Reset();
    EXPECT_EQ(r.env.grid().ToStrings(), g.second) << g.name << " seed " << g.seed << " 2nd reset";
  }
}

TEST(CrossingLayout, FixedLayoutSeedRebuildsTheSameLayoutEveryReset) {
  for (const auto& g : Goldens()) {
    if (g.seed != 860 && g.seed != 861) continue;
    Runner r(Options(g.name, 3, static_cast<int64_t>(g.seed)));
    EXPECT_EQ(r.env.grid().ToStrings(), g.first) << "before any reset";
    r.Reset(12345);
    EXPECT_EQ(r.env.grid().ToStrings(), g.first) << g.name;
    r.Step(2);
    r.Reset();
    EXPECT_EQ(r.env.grid().ToStrings(), g.first) << g.name;
  }
}

TEST(CrossingLayout, FreshInstanceBehavesAsSeededWithZero) {
  Runner a(Options("LavaCrossingS9N3"));
  Runner b(Options("LavaCrossingS9N3"));
  b.Reset(0);
  EXPECT_EQ(a.env.grid().ToStrings(), b.env.grid().ToStrings());  // preview = Reset(0)'s layout
  a.Reset();
  EXPECT_EQ(a.env.grid().ToStrings(), b.env.grid().ToStrings());
  EXPECT_EQ(a.obs, b.obs);
}

TEST(CrossingLayout, StructuralInvariantsOverManySeeds) {
  for (const auto& v : kCrossingVariants) {
    Runner r(Options(std::string(v.name)));
    for (uint64_t seed = 0; seed < 200; ++seed) {
      r.Reset(seed);
      const Grid& g = r.env.grid();
      const char obstacle = v.obstacle == ObjectType::kLava ? 'L' : '#';
      const auto rows = g.ToStrings();
      EXPECT_EQ(rows[1][1], '.');
      EXPECT_EQ(rows[7][7], 'G');
      // Count river lines: interior rows/columns at even positions full of obstacles but one.
      int rivers = 0;
      for (int p = 2; p <= 6; p += 2) {
        int row_obst = 0;
        int col_obst = 0;
        for (int q = 1; q <= 7; ++q) {
          row_obst += rows[static_cast<size_t>(p)][static_cast<size_t>(q)] == obstacle;
          col_obst += rows[static_cast<size_t>(q)][static_cast<size_t>(p)] == obstacle;
        }
        rivers += row_obst >= 6;
        rivers += col_obst >= 6;
      }
      EXPECT_EQ(rivers, v.num_crossings) << v.name << " seed " << seed;
    }
  }
}

TEST(CrossingDynamics, StartObservationOfSimpleCrossingN1Seed860) {
  // Layout: wall column x = 2 with its gap at (2, 7). Facing +x from (1, 1), view (vx, vy) is
  // world (7 - vy, vx - 2): row vy = 5 is the wall column (opaque everywhere), so only the agent
  // row and the wall row are seen, and columns 0-1 stay hidden behind the top wall.
  Runner r(Options("SimpleCrossingS9N1", 3, 860));
  r.Reset(0);
  ASSERT_EQ(r.obs.size(), 147U);
  for (int vx = 0; vx < 7; ++vx) {
    for (int vy = 0; vy < 7; ++vy) {
      std::array<uint8_t, 3> want = {1, 0, 0};
      if (vx < 2 || vy < 5)
        want = {0, 0, 0};
      else if (vx == 2 || vy == 5)
        want = {2, 5, 0};
      const size_t k = static_cast<size_t>((vx * 7 + vy) * 3);
      EXPECT_EQ((std::array<uint8_t, 3>{r.obs[k], r.obs[k + 1], r.obs[k + 2]}), want)
          << vx << "," << vy;
    }
  }
  EXPECT_EQ(r.env.state_name(), "empty");
}

TEST(CrossingDynamics, TurnsBlockedMovesAndGoalReward) {
  Runner r(Options("SimpleCrossingS9N1", 3, 860));
  r.Reset(1);
  EXPECT_EQ(r.env.agent_x(), 1);
  EXPECT_EQ(r.env.agent_y(), 1);
  EXPECT_EQ(r.env.agent_dir(), 0);
  // Forward into the wall at (2, 1): blocked, but the step counts.
  auto s = r.Step(2);
  EXPECT_EQ(r.env.agent_x(), 1);
  EXPECT_EQ(r.env.step_count(), 1);
  EXPECT_FALSE(s.done());
  EXPECT_EQ(s.reward, 0.0);
  // left: dir 0 -> 3 (up); right twice: 3 -> 0 -> 1.
  r.Step(0);
  EXPECT_EQ(r.env.agent_dir(), 3);
  r.Step(1);
  EXPECT_EQ(r.env.agent_dir(), 0);
  r.Step(1);
  EXPECT_EQ(r.env.agent_dir(), 1);
  // Forward up against the top wall is blocked too: face up and try.
  r.Step(0);
  r.Step(0);
  EXPECT_EQ(r.env.agent_dir(), 3);
  r.Step(2);
  EXPECT_EQ(r.env.agent_y(), 1);
  r.Step(1);
  r.Step(1);  // facing down again; 9 steps so far
  EXPECT_EQ(r.env.agent_dir(), 1);
  EXPECT_EQ(r.env.step_count(), 9);
  for (int k = 0; k < 6; ++k) r.Step(2);  // down to (1, 7)
  EXPECT_EQ(r.env.agent_y(), 7);
  r.Step(2);  // bottom wall
  EXPECT_EQ(r.env.agent_y(), 7);
  r.Step(0);  // face +x
  EXPECT_EQ(r.env.agent_dir(), 0);
  for (int k = 0; k < 5; ++k) {
    s = r.Step(2);
    EXPECT_FALSE(s.done());
  }
  EXPECT_EQ(r.env.agent_x(), 6);
  s = r.Step(2);  // onto the goal
  const int steps = 9 + 6 + 1 + 1 + 6;
  EXPECT_EQ(r.env.step_count(), steps);
  EXPECT_TRUE(s.terminated);
  EXPECT_FALSE(s.truncated);
  EXPECT_DOUBLE_EQ(s.reward, 1.0 - 0.9 * (steps / 324.0));
  EXPECT_EQ(r.env.state_name(), "goal");
  EXPECT_EQ(r.env.agent_x(), 7);
}

TEST(CrossingDynamics, LavaTerminatesWithZeroReward) {
  Runner r(Options("LavaCrossingS9N1", 3, 860));  // lava column x = 2
  r.Reset(0);
  const auto s = r.Step(2);
  EXPECT_TRUE(s.terminated);
  EXPECT_FALSE(s.truncated);
  EXPECT_EQ(s.reward, 0.0);
  EXPECT_EQ(r.env.agent_x(), 2);  // the agent does move onto the lava
  EXPECT_EQ(r.env.state_name(), "lava");
}

TEST(CrossingDynamics, TruncatesAtMaxSteps) {
  Runner r(Options("SimpleCrossingS9N2"));
  EXPECT_EQ(r.env.max_steps(), 324);
  EXPECT_EQ(r.env.max_episode_steps(), 324);
  r.Reset(5);
  for (int t = 1; t < 324; ++t) {
    const auto s = r.Step(t % 2);
    ASSERT_FALSE(s.done()) << "step " << t;
  }
  const auto s = r.Step(0);
  EXPECT_TRUE(s.truncated);
  EXPECT_FALSE(s.terminated);
  EXPECT_EQ(s.reward, 0.0);
}

TEST(CrossingDynamics, GoalOnTheLastStepIsTerminatedAndTruncated) {
  // Shortest route in SimpleCrossingS9N1 seed 860: right, 6 forward, left, 6 forward = 14.
  Runner r(Options("SimpleCrossingS9N1", 3, 860, 14));
  r.Reset(0);
  const int64_t plan[] = {1, 2, 2, 2, 2, 2, 2, 0, 2, 2, 2, 2, 2, 2};
  env::StepResult s;
  for (int64_t a : plan) s = r.Step(a);
  EXPECT_TRUE(s.terminated);
  EXPECT_TRUE(s.truncated);
  EXPECT_DOUBLE_EQ(s.reward, 1.0 - 0.9 * (14.0 / 14.0));
}

TEST(CrossingDynamics, ActionsThreeToSixAreNoOpsThatUseAStep) {
  Runner r(Options("LavaCrossingS9N2", 7));
  r.Reset(860);
  r.Step(1);
  const std::vector<uint8_t> before = r.obs;
  for (int64_t a = 3; a <= 6; ++a) {
    const auto s = r.Step(a);
    EXPECT_FALSE(s.done());
    EXPECT_EQ(s.reward, 0.0);
    EXPECT_EQ(r.obs, before) << "action " << a;
    EXPECT_EQ(r.env.agent_x(), 1);
    EXPECT_EQ(r.env.agent_y(), 1);
    EXPECT_EQ(r.env.agent_dir(), 1);
  }
  EXPECT_EQ(r.env.step_count(), 5);
}

TEST(CrossingActions, ThreeActionRestriction) {
  Runner r3(Options("SimpleCrossingS9N1", 3));
  EXPECT_EQ(r3.env.action_space().n, 3);
  r3.Reset(0);
  EXPECT_THROW(r3.Step(3), UsageError);
  EXPECT_THROW(r3.Step(-1), UsageError);
  EXPECT_EQ(r3.env.step_count(), 0);  // rejected actions do not count
  EXPECT_NO_THROW(r3.Step(2));
  Runner r7(Options("SimpleCrossingS9N1", 7));
  EXPECT_EQ(r7.env.action_space().n, 7);
  r7.Reset(0);
  EXPECT_NO_THROW(r7.Step(6));
  EXPECT_THROW(r7.Step(7), UsageError);
}

TEST(CrossingEnvTest, SpacesAndDescribe) {
  Runner r(Options("LavaCrossingS9N2", 3, 861));
  const env::Space& os = r.env.observation_space();
  EXPECT_EQ(os.shape, (std::vector<int64_t>{7, 7, 3}));
  EXPECT_EQ(os.dtype, env::DType::kUInt8);
  EXPECT_EQ(os.bytes(), 147U);
  const auto d = r.env.Describe();
  EXPECT_EQ(d["variant"], "LavaCrossingS9N2");
  EXPECT_EQ(d["size"], 9);
  EXPECT_EQ(d["num_crossings"], 2);
  EXPECT_EQ(d["obstacle"], "lava");
  EXPECT_EQ(d["agent_start"], nlohmann::json({1, 1}));
  EXPECT_EQ(d["max_steps"], 324);
  EXPECT_EQ(d["layout"].size(), 9U);
  EXPECT_EQ(d["layout"][6], "#L.LLLLL#");
  const auto dist = r.env.DistinctObservations();
  ASSERT_EQ(dist.size(), 2U);
  EXPECT_EQ(dist[0].pixels.size(), 9U * 9U * 3U);
  EXPECT_EQ(dist[0].pixels[(1 * 9 + 1) * 3], 10);  // the agent, FullyObsWrapper style
  EXPECT_EQ(dist[0].pixels[(7 * 9 + 7) * 3], 8);   // goal
  EXPECT_EQ(dist[1].pixels.size(), 147U);
  const auto full = r.env.EncodeFullGrid(false);
  EXPECT_EQ(full[(1 * 9 + 1) * 3], 1);
  EXPECT_EQ(full[(4 * 9 + 1) * 3], 9);  // (4, 1) is lava
  const auto images = r.env.RenderImages();
  ASSERT_EQ(images.size(), 2U);
  EXPECT_EQ(images[0].rgb.size(), static_cast<size_t>(images[0].width * images[0].height * 3));
}

TEST(CrossingEnvTest, DeterministicForASeed) {
  for (const auto& v : kCrossingVariants) {
    Runner a(Options(std::string(v.name)));
    Runner b(Options(std::string(v.name)));
    Rng actions(7);
    a.Reset(99);
    b.Reset(99);
    for (int t = 0; t < 3000; ++t) {
      const auto act = static_cast<int64_t>(actions.Below(7));
      const auto sa = a.Step(act);
      const auto sb = b.Step(act);
      ASSERT_EQ(a.obs, b.obs);
      // The cached view equals the view computed from scratch.
      std::vector<uint8_t> direct(kViewEncodingSize);
      a.env.grid().EncodeAgentView(a.env.agent_x(), a.env.agent_y(), a.env.agent_dir(), direct);
      ASSERT_EQ(a.obs, direct) << v.name << " t " << t;
      ASSERT_EQ(sa.reward, sb.reward);
      ASSERT_EQ(sa.terminated, sb.terminated);
      ASSERT_EQ(sa.truncated, sb.truncated);
      if (sa.done()) {
        a.Reset();
        b.Reset();
        ASSERT_EQ(a.env.grid().ToStrings(), b.env.grid().ToStrings());
      }
    }
  }
}

struct GoldenRollout {
  const char* name;
  uint64_t env_seed;
  uint64_t action_seed;
  int num_actions;
  int steps;
  uint64_t obs_hash;  // FNV-1a 64 over every observation byte, reset observations included
  int episodes;
  double total_reward;
  std::vector<std::array<int64_t, 4>> ends;  // (t, round(reward * 1e6), terminated, truncated)
};

// /usr/bin/python3 tools/golden/minigrid_rollouts.py: an independent literal Python port of
// Minigrid's CrossingEnv (slice / rotate_left / process_vis / encode) on numpy's Generator.
const std::vector<GoldenRollout>& Rollouts() {
  static const auto* rollouts = new std::vector<GoldenRollout>{
      {"SimpleCrossingS9N1",
       860ULL,
       1ULL,
       3,
       1500,
       0x4995e9c519fcc130ULL,
       5,
       0.7361111111111112,
       {{323, 0, 0, 1}, {647, 0, 0, 1}, {971, 0, 0, 1}, {1295, 0, 0, 1}, {1390, 736111, 1, 0}}},
      {"SimpleCrossingS9N2",
       861ULL,
       2ULL,
       7,
       1500,
       0xc8ff97e187d8bb6eULL,
       4,
       0.0,
       {{323, 0, 0, 1}, {647, 0, 0, 1}, {971, 0, 0, 1}, {1295, 0, 0, 1}}},
      {"SimpleCrossingS9N3",
       5ULL,
       3ULL,
       3,
       1500,
       0x82df0ebfa5a28671ULL,
       4,
       0.0,
       {{323, 0, 0, 1}, {647, 0, 0, 1}, {971, 0, 0, 1}, {1295, 0, 0, 1}}},
      {"LavaCrossingS9N1",
       861ULL,
       4ULL,
       3,
       1500,
       0xe8069e0973519caaULL,
       22,
       0.0,
       {{4, 0, 1, 0},    {71, 0, 1, 0},  {75, 0, 1, 0},  {117, 0, 1, 0},  {227, 0, 1, 0},
        {234, 0, 1, 0},  {261, 0, 1, 0}, {282, 0, 1, 0}, {300, 0, 1, 0},  {303, 0, 1, 0},
        {315, 0, 1, 0},  {491, 0, 1, 0}, {507, 0, 1, 0}, {539, 0, 1, 0},  {583, 0, 1, 0},
        {680, 0, 1, 0},  {800, 0, 1, 0}, {926, 0, 1, 0}, {1085, 0, 1, 0}, {1189, 0, 1, 0},
        {1266, 0, 1, 0}, {1387, 0, 1, 0}}},
      {"LavaCrossingS9N2",
       860ULL,
       5ULL,
       3,
       1500,
       0x4b8bca52894bcaafULL,
       50,
       0.0,
       {{0, 0, 1, 0},    {8, 0, 1, 0},    {19, 0, 1, 0},   {45, 0, 1, 0},   {84, 0, 1, 0},
        {96, 0, 1, 0},   {121, 0, 1, 0},  {157, 0, 1, 0},  {193, 0, 1, 0},  {216, 0, 1, 0},
        {217, 0, 1, 0},  {218, 0, 1, 0},  {241, 0, 1, 0},  {344, 0, 1, 0},  {453, 0, 1, 0},
        {488, 0, 1, 0},  {511, 0, 1, 0},  {521, 0, 1, 0},  {545, 0, 1, 0},  {595, 0, 1, 0},
        {654, 0, 1, 0},  {660, 0, 1, 0},  {661, 0, 1, 0},  {705, 0, 1, 0},  {706, 0, 1, 0},
        {714, 0, 1, 0},  {831, 0, 1, 0},  {848, 0, 1, 0},  {849, 0, 1, 0},  {854, 0, 1, 0},
        {866, 0, 1, 0},  {888, 0, 1, 0},  {929, 0, 1, 0},  {951, 0, 1, 0},  {953, 0, 1, 0},
        {977, 0, 1, 0},  {996, 0, 1, 0},  {1018, 0, 1, 0}, {1064, 0, 1, 0}, {1147, 0, 1, 0},
        {1178, 0, 1, 0}, {1202, 0, 1, 0}, {1324, 0, 1, 0}, {1340, 0, 1, 0}, {1406, 0, 1, 0},
        {1438, 0, 1, 0}, {1457, 0, 1, 0}, {1460, 0, 1, 0}, {1477, 0, 1, 0}, {1490, 0, 1, 0}}},
      {"LavaCrossingS9N3",
       7ULL,
       6ULL,
       7,
       1500,
       0xe575d62910dc653eULL,
       31,
       0.0,
       {{63, 0, 1, 0},   {110, 0, 1, 0},  {157, 0, 1, 0},  {267, 0, 1, 0},  {268, 0, 1, 0},
        {306, 0, 1, 0},  {372, 0, 1, 0},  {375, 0, 1, 0},  {395, 0, 1, 0},  {449, 0, 1, 0},
        {492, 0, 1, 0},  {508, 0, 1, 0},  {558, 0, 1, 0},  {646, 0, 1, 0},  {734, 0, 1, 0},
        {750, 0, 1, 0},  {757, 0, 1, 0},  {805, 0, 1, 0},  {825, 0, 1, 0},  {1062, 0, 1, 0},
        {1067, 0, 1, 0}, {1072, 0, 1, 0}, {1092, 0, 1, 0}, {1123, 0, 1, 0}, {1140, 0, 1, 0},
        {1239, 0, 1, 0}, {1336, 0, 1, 0}, {1348, 0, 1, 0}, {1371, 0, 1, 0}, {1375, 0, 1, 0},
        {1420, 0, 1, 0}}},
  };
  return *rollouts;
}

uint64_t Fnv(uint64_t h, const std::vector<uint8_t>& bytes) {
  for (uint8_t b : bytes) {
    h ^= b;
    h *= 0x100000001B3ULL;
  }
  return h;
}

TEST(CrossingRollout, MatchesLiteralPythonPortStepByStep) {
  for (const auto& g : Rollouts()) {
    Runner r(Options(g.name, g.num_actions));
    NumpyGenerator actions(g.action_seed);  // == np.random.default_rng(action_seed)
    r.Reset(g.env_seed);
    uint64_t h = Fnv(0xCBF29CE484222325ULL, r.obs);
    std::vector<std::array<int64_t, 4>> ends;
    double total = 0.0;
    for (int t = 0; t < g.steps; ++t) {
      const auto s = r.Step(actions.Integers(0, g.num_actions));
      h = Fnv(h, r.obs);
      total += s.reward;
      if (s.done()) {
        ends.push_back({t, std::llround(s.reward * 1e6), s.terminated, s.truncated});
        r.Reset();
        h = Fnv(h, r.obs);
      }
    }
    EXPECT_EQ(ends, g.ends) << g.name;
    EXPECT_EQ(static_cast<int>(ends.size()), g.episodes) << g.name;
    EXPECT_DOUBLE_EQ(total, g.total_reward) << g.name;
    EXPECT_EQ(h, g.obs_hash) << g.name;
  }
}

TEST(CrossingEnvTest, CachedViewsFollowLayoutChanges) {
  // Fixed layout: views cached across resets stay right; stream: each new layout recomputes.
  for (int64_t layout_seed : {int64_t{-1}, int64_t{861}}) {
    Runner r(Options("SimpleCrossingS9N3", 3, layout_seed));
    Rng actions(11);
    r.Reset(4);
    for (int t = 0; t < 5000; ++t) {
      const auto s = r.Step(static_cast<int64_t>(actions.Below(3)));
      if (s.done() || t % 97 == 0) r.Reset();
      std::vector<uint8_t> direct(kViewEncodingSize);
      r.env.grid().EncodeAgentView(r.env.agent_x(), r.env.agent_y(), r.env.agent_dir(), direct);
      ASSERT_EQ(r.obs, direct) << "layout seed " << layout_seed << " t " << t;
    }
  }
}

TEST(CrossingEnvTest, CheckpointRoundTripMidEpisode) {
  Runner a(Options("LavaCrossingS9N3"));
  a.Reset(3);
  a.Step(1);
  a.Step(2);
  a.Step(2);
  const nlohmann::json state = a.env.GetState();
  Runner b(Options("LavaCrossingS9N3"));
  b.Reset(777);
  b.env.SetState(nlohmann::json::parse(state.dump()));
  EXPECT_EQ(b.env.grid().ToStrings(), a.env.grid().ToStrings());
  EXPECT_EQ(b.env.step_count(), 3);
  const int64_t rest[] = {0, 2, 2, 1, 2};
  for (int64_t act : rest) {
    const auto sa = a.Step(act);
    const auto sb = b.Step(act);
    EXPECT_EQ(a.obs, b.obs);
    EXPECT_EQ(sa.reward, sb.reward);
    EXPECT_EQ(sa.done(), sb.done());
  }
  for (int k = 0; k < 3; ++k) {  // the RNG state came along: later layouts agree
    a.Reset();
    b.Reset();
    EXPECT_EQ(a.env.grid().ToStrings(), b.env.grid().ToStrings());
  }
  nlohmann::json bad = state;
  bad["dir"] = 7;
  EXPECT_THROW(b.env.SetState(bad), RuntimeFailure);
  bad = state;
  bad.erase("rng");
  EXPECT_THROW(b.env.SetState(bad), RuntimeFailure);
}

TEST(CrossingRegistry, RegisteredWithSchemaAndErrors) {
  ASSERT_TRUE(env::EnvironmentRegistry::Global().Contains("minigrid"));
  const auto& type = env::EnvironmentRegistry::Global().Get("minigrid", "environment");
  EXPECT_EQ(type.action_kind, "discrete");
  const Json defaults = type.default_config();
  EXPECT_EQ(defaults["name"], "SimpleCrossingS9N1");
  EXPECT_EQ(defaults["num_actions"], 7);
  EXPECT_EQ(defaults["fixed_layout_seed"], -1);
  EXPECT_EQ(defaults["max_steps"], 0);
  bool has_layout_seed_flag = false;
  for (const auto& o : type.cli_options) {
    has_layout_seed_flag |= o.flag == "--layout-seed" && o.config_key == "fixed_layout_seed";
  }
  EXPECT_TRUE(has_layout_seed_flag);

  auto env = env::MakeEnvironment("minigrid", Json{{"name", "LavaCrossingS9N1"}});
  EXPECT_EQ(env->action_space().n, 7);
  EXPECT_THROW(env::MakeEnvironment("minigrid", Json{{"name", "LavaCrossingS11N5"}}), ConfigError);
  EXPECT_THROW(env::MakeEnvironment("minigrid", Json{{"num_actions", 5}}), ConfigError);
  EXPECT_THROW(env::MakeEnvironment("minigrid", Json{{"fixed_layout_seed", -2}}), ConfigError);
  EXPECT_THROW(env::MakeEnvironment("minigrid", Json{{"max_steps", -1}}), ConfigError);
  EXPECT_THROW(env::MakeEnvironment("minigrid", Json{{"size", 9}}), ConfigError);
  EXPECT_THROW(env::MakeEnvironment("minigrid", Json{{"num_actions", "three"}}), ConfigError);
  EXPECT_THROW(CrossingEnv(Options("Nope")), ConfigError);
  EXPECT_THROW(CrossingEnv(Options("SimpleCrossingS9N1", 4)), ConfigError);
  try {
    env::MakeEnvironment("minigrid", Json{{"name", "Bad"}});
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("LavaCrossingS9N2"), std::string::npos) << e.what();
  }
}

TEST(CrossingRegistry, ShippedMg10ConfigsBuildTheGoldenLayouts) {
  const auto& type = env::EnvironmentRegistry::Global().Get("minigrid", "environment");
  ASSERT_EQ(type.shipped_configs.size(), 10U);
  for (const auto& file : type.shipped_configs) {
    const Json config =
        LoadYamlFile(std::string(NEUROMOD_SOURCE_DIR) + "/configs/envs/minigrid/" + file);
    auto env = type.factory(config);
    EXPECT_EQ(env->action_space().n, 3) << file;
    std::vector<uint8_t> obs(147);
    env->Reset(0, env::AsBytes(obs));
    const Json d = env->Describe();
    bool matched = false;
    for (const auto& g : Goldens()) {
      if (g.name == d["variant"].get<std::string>() &&
          static_cast<int64_t>(g.seed) == d["fixed_layout_seed"].get<int64_t>()) {
        EXPECT_EQ(d["layout"].get<Layout>(), g.first) << file;
        matched = true;
      }
    }
    EXPECT_TRUE(matched) << file;
  }
}

}  // namespace crossing_test
}  // namespace
}  // namespace neuromod::minigrid

namespace neuromod::minigrid {
namespace {
namespace crossing_test {

// Replays `actions` from a reset; returns the episode's return and whether it reached the goal.
std::pair<double, bool> Replay(CrossingEnv& env, const std::vector<int64_t>& actions) {
  std::vector<std::byte> obs(env.observation_space().bytes());
  env.Reset(0, obs);
  double total = 0.0;
  for (int64_t a : actions) {
    const env::StepResult r = env.Step(env::Action::Discrete(a), obs);
    total += r.reward;
    if (r.terminated) return {total, env.state_name() == "goal"};
  }
  return {total, false};
}

TEST(CrossingOptimalActions, ShortestPathsOnHandCheckedLayouts) {
  // SimpleCrossingS9N1 seed 861: the gap is on the top row, so 6 × forward, right, 6 × forward.
  CrossingOptions s1;
  s1.name = "SimpleCrossingS9N1";
  s1.num_actions = 3;
  s1.fixed_layout_seed = 861;
  CrossingEnv simple(s1);
  const std::vector<int64_t> expected = {2, 2, 2, 2, 2, 2, 1, 2, 2, 2, 2, 2, 2};
  EXPECT_EQ(simple.OptimalActions(), expected);
  const auto [ret, reached] = Replay(simple, expected);
  EXPECT_TRUE(reached);
  EXPECT_DOUBLE_EQ(ret, 1.0 - 0.9 * 13.0 / 324.0);
  EXPECT_EQ(simple.Describe()["optimal_actions"].size(), 13u);

  // LavaCrossingS9N2 seed 860 (lava column x = 2 and row y = 2, gaps at (2, 6) and (1, 2)):
  // right, 5 × forward down column 1, left, 6 × forward along row 6, right, forward = 15 steps.
  CrossingOptions l2;
  l2.name = "LavaCrossingS9N2";
  l2.num_actions = 3;
  l2.fixed_layout_seed = 860;
  CrossingEnv lava(l2);
  const std::vector<int64_t> path = lava.OptimalActions();
  EXPECT_EQ(path.size(), 15u);
  EXPECT_TRUE(Replay(lava, path).second);

  // Without a fixed layout, Describe() has no single optimal path to offer.
  s1.fixed_layout_seed = -1;
  EXPECT_FALSE(CrossingEnv(s1).Describe().contains("optimal_actions"));
}

}  // namespace crossing_test
}  // namespace
}  // namespace neuromod::minigrid
