#include "neuromod/core/spin_team.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>
#include <vector>

namespace neuromod {
namespace {
namespace spin_team_test {

TEST(Partition, ContiguousAlignedAndComplete) {
  // 100 over 3 parts at multiples of 16: cuts at 100·1/3 = 33 → 32 and 100·2/3 = 66 → 64.
  EXPECT_EQ(Partition(100, 0, 3, 16), (std::pair<int64_t, int64_t>{0, 32}));
  EXPECT_EQ(Partition(100, 1, 3, 16), (std::pair<int64_t, int64_t>{32, 64}));
  EXPECT_EQ(Partition(100, 2, 3, 16), (std::pair<int64_t, int64_t>{64, 100}));
  // Fewer elements than parts: empty parts, the last takes the rest.
  EXPECT_EQ(Partition(2, 0, 4), (std::pair<int64_t, int64_t>{0, 0}));
  EXPECT_EQ(Partition(2, 3, 4), (std::pair<int64_t, int64_t>{1, 2}));
  for (int parts : {1, 2, 3, 7}) {
    int64_t next = 0;
    for (int m = 0; m < parts; ++m) {
      const auto [b, e] = Partition(1001, m, parts, 8);
      EXPECT_EQ(b, next);
      EXPECT_LE(b, e);
      EXPECT_TRUE(b % 8 == 0 || b == 1001);
      next = e;
    }
    EXPECT_EQ(next, 1001);
  }
}

TEST(SpinTeam, EveryMemberRunsOncePerCall) {
  for (int size : {1, 2, 3}) {
    SpinTeam team(size);
    EXPECT_EQ(team.size(), size);
    std::vector<std::atomic<int>> hits(static_cast<size_t>(size));
    for (int call = 0; call < 2000; ++call) {
      team.Run([&](int member, int parts) {
        EXPECT_EQ(parts, size);
        hits[static_cast<size_t>(member)].fetch_add(1);
      });
    }
    for (auto& h : hits) EXPECT_EQ(h.load(), 2000);
  }
}

TEST(SpinTeam, ResultsOfEveryMemberAreVisibleAfterRun) {
  SpinTeam team(2);
  std::vector<int64_t> v(4096, 0);
  for (int round = 1; round <= 50; ++round) {
    team.Run([&](int member, int parts) {
      const auto [b, e] = Partition(static_cast<int64_t>(v.size()), member, parts, 16);
      for (int64_t k = b; k < e; ++k) v[static_cast<size_t>(k)] += k;
    });
    int64_t sum = 0;
    for (int64_t x : v) sum += x;
    ASSERT_EQ(sum, round * (4095 * 4096 / 2));
  }
}

TEST(SpinTeam, SleepingHelpersWakeUp) {
  SpinTeam team(3);
  std::atomic<int> hits{0};
  for (int call = 0; call < 5; ++call) {
    // Longer than the helpers spin before they sleep.
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    team.Run([&](int, int) { hits.fetch_add(1); });
  }
  EXPECT_EQ(hits.load(), 15);
}

}  // namespace spin_team_test
}  // namespace
}  // namespace neuromod
