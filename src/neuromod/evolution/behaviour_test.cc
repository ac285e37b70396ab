#include "neuromod/evolution/behaviour.h"

#include <gtest/gtest.h>

#include "neuromod/core/error.h"

namespace neuromod::evolution {
namespace {
namespace behaviour_test {

// Two trials of 10 episodes, 3 tasks, switches before episodes 4 and 7.
std::vector<Trial> TwoTrials() { return {{{0, 1, 2}, {4, 7}}, {{3, 0, 1}, {4, 7}}}; }

TEST(Behaviour, SwitchingControllerFindsEveryGoal) {
  // Trial 0: search 2 episodes then exploit (task 1), after each switch one failure at the old
  // goal then the new one. Trial 1: found at once, then the same pattern.
  const std::vector<std::vector<double>> rewards = {{0, 1, 1, 1, 0, 1, 1, 0, 0, 1},
                                                    {1, 1, 1, 1, 0, 1, 1, 0, 1, 1}};
  const BehaviourSummary s = SummariseBehaviour(TwoTrials(), 10, rewards);
  ASSERT_EQ(s.tasks.size(), 3u);
  EXPECT_EQ(s.tasks[0].segments, 2);
  EXPECT_DOUBLE_EQ(s.tasks[0].found_share, 1.0);
  EXPECT_DOUBLE_EQ(s.tasks[0].episodes_to_goal, 1.5);      // 2 and 1
  EXPECT_DOUBLE_EQ(s.tasks[0].rewarded_share, 7.0 / 8.0);  // 3/4 and 4/4
  EXPECT_DOUBLE_EQ(s.tasks[0].exploit_share, 1.0);         // 2/2 and 3/3
  EXPECT_DOUBLE_EQ(s.tasks[1].episodes_to_goal, 2.0);
  EXPECT_DOUBLE_EQ(s.tasks[1].rewarded_share, 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(s.tasks[2].episodes_to_goal, 2.5);  // 3 and 2
  EXPECT_DOUBLE_EQ(s.tasks[2].rewarded_share, 0.5);    // 1/3 and 2/3
  EXPECT_DOUBLE_EQ(s.tasks[2].exploit_share, 1.0);     // nothing after the first in trial 0
  EXPECT_EQ(s.switches, 4);
  EXPECT_DOUBLE_EQ(s.switches_followed, 1.0);
}

TEST(Behaviour, FixedPathControllerIsRewardedOnlyWhereItsEndIsTheGoal) {
  // Rewarded only in trial 0's second task and trial 1's third (as if always at one end, with
  // noise); a crash counts as unrewarded, and a lost goal after finding it lowers the exploit
  // share.
  const std::vector<std::vector<double>> rewards = {{0, 0, 0, 0, 1, 1, 0, 0, 0, 0},
                                                    {-0.4, 0, 0, 0, 0, 0, 0, 1, 0, 1}};
  const BehaviourSummary s = SummariseBehaviour(TwoTrials(), 10, rewards);
  EXPECT_DOUBLE_EQ(s.tasks[0].found_share, 0.0);
  EXPECT_DOUBLE_EQ(s.tasks[0].episodes_to_goal, 0.0);
  EXPECT_DOUBLE_EQ(s.tasks[1].found_share, 0.5);
  EXPECT_DOUBLE_EQ(s.tasks[1].exploit_share, 0.5);  // episodes 5, 6 after 4: one rewarded
  EXPECT_DOUBLE_EQ(s.tasks[2].found_share, 0.5);
  EXPECT_DOUBLE_EQ(s.tasks[2].exploit_share, 0.5);  // episodes 8, 9 after 7: one rewarded
  EXPECT_DOUBLE_EQ(s.switches_followed, 0.5);
  const std::string table = BehaviourTable(s);
  EXPECT_NE(table.find("| 2 | 2 | 0.500 |"), std::string::npos) << table;
}

TEST(Behaviour, RejectsShapesThatDoNotFitTheSchedule) {
  EXPECT_THROW(SummariseBehaviour(TwoTrials(), 10, {{0, 0}}), UsageError);
  EXPECT_THROW(SummariseBehaviour(TwoTrials(), 10, {{0, 0}, {0, 0}}), UsageError);
}

}  // namespace behaviour_test
}  // namespace
}  // namespace neuromod::evolution
