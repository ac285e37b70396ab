#include "neuromod/evolution/schedule.h"

#include <gtest/gtest.h>

#include <set>

#include "neuromod/core/error.h"

namespace neuromod::evolution {
namespace {
namespace schedule_test {

TEST(Schedule, CtGraphSwitchIsUniformIn35To65) {
  ScheduleOptions o;  // 4 trials, 100 episodes, 2 tasks, 4 goals
  EXPECT_EQ(SwitchRange(o, 0), std::make_pair(35, 65));
  ScheduleOptions few = o;
  few.episodes = 10;  // m = 2: [int(5 − 2), int(5 + 3)) = [3, 8)
  EXPECT_EQ(SwitchRange(few, 0), std::make_pair(3, 7));
  Rng rng(3);
  std::set<int> switches;
  for (int i = 0; i < 200; ++i) {
    const auto schedule = DrawSchedule(o, rng);
    ASSERT_EQ(schedule.size(), 4u);
    for (const auto& trial : schedule) {
      ASSERT_EQ(trial.goals.size(), 2u);
      ASSERT_EQ(trial.switches.size(), 1u);
      EXPECT_NE(trial.goals[0], trial.goals[1]);
      EXPECT_GE(trial.goals[0], 0);
      EXPECT_LT(trial.goals[1], 4);
      switches.insert(trial.switches[0]);
    }
  }
  EXPECT_EQ(*switches.begin(), 35);
  EXPECT_EQ(*switches.rbegin(), 65);
  EXPECT_EQ(switches.size(), 31u);
}

TEST(Schedule, SegmentRuleForThreeTasks) {
  // T-maze: 50 episodes, 3 tasks: seg = 16, m = 5 → [11, 21] and [27, 37].
  ScheduleOptions o{8, 50, 3, 4, SwitchRule::kSegments};
  EXPECT_EQ(SwitchRange(o, 0), std::make_pair(11, 21));
  EXPECT_EQ(SwitchRange(o, 1), std::make_pair(27, 37));
  Rng rng(1);
  for (const auto& trial : DrawSchedule(o, rng)) {
    ASSERT_EQ(trial.goals.size(), 3u);
    EXPECT_NE(trial.goals[0], trial.goals[1]);
    EXPECT_NE(trial.goals[1], trial.goals[2]);
    EXPECT_LT(trial.switches[0], trial.switches[1]);
  }
  EXPECT_THROW(ValidateScheduleOptions({4, 4, 3, 4, SwitchRule::kSegments}), UsageError);
  EXPECT_THROW(ValidateScheduleOptions({0, 100, 2, 4, SwitchRule::kCtGraph}), UsageError);
  // 30 episodes under the CT-graph rule: m = 15, switches in [0, 30], as the reference.
  EXPECT_EQ(SwitchRange({4, 30, 2, 4, SwitchRule::kCtGraph}, 0), std::make_pair(0, 30));
  EXPECT_NO_THROW(ValidateScheduleOptions({4, 30, 2, 4, SwitchRule::kCtGraph}));
  EXPECT_NO_THROW(ValidateScheduleOptions(o));
}

TEST(OptimalFitness, HandDerivedValues) {
  // d2, switch at 50: first 50 episodes Σ min(i,4)/4 = 0.25+0.5+0.75+47 = 48.5; then one miss
  // and Σ_{i=1..49} min(i,3)/3 = 1/3+2/3+47 = 48: 96.5 = 100 − 4 + 0.5.
  EXPECT_DOUBLE_EQ(OptimalTrialReward({{0, 1}, {50}}, 100, 4), 96.5);
  // Any switch in 35..65 gives the same when both searches fit.
  EXPECT_DOUBLE_EQ(OptimalTrialReward({{0, 1}, {35}}, 100, 4), 96.5);
  // d3 (8 leaves): (1+…+7)/8 + 43 = 46.5, then (1+…+6)/7 + 43 = 46: 92.5.
  EXPECT_DOUBLE_EQ(OptimalTrialReward({{0, 1}, {50}}, 100, 8), 92.5);
  // T-maze, 50 episodes, switches 16 and 33: 14.5 + 15 + 15 = 44.5.
  EXPECT_DOUBLE_EQ(OptimalTrialReward({{0, 1, 2}, {16, 33}}, 50, 4), 44.5);
  // A segment too short for the search: 2 episodes of 4 candidates: 0.25 + 0.5.
  EXPECT_DOUBLE_EQ(OptimalTrialReward({{0}, {}}, 2, 4), 0.75);
  // A switch at episode 0 (short CT-graph trials allow it) leaves only the second task: 10
  // episodes of a first search, 0.25 + 0.5 + 0.75 + 7 = 8.5.
  EXPECT_DOUBLE_EQ(OptimalTrialReward({{0, 1}, {0}}, 10, 4), 8.5);
  // The mean over trials, scaled by the goal reward.
  EXPECT_DOUBLE_EQ(OptimalFitness({{{0, 1}, {50}}, {{0, 1}, {50}}}, 100, 8, 2.0), 185.0);
}

}  // namespace schedule_test
}  // namespace
}  // namespace neuromod::evolution
