#include "neuromod/core/parallel.h"

#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>
#include <vector>

namespace neuromod {
namespace {
namespace parallel_test {

TEST(ThreadPool, RunsEveryIndexOnce) {
  for (int threads : {1, 2, 3}) {
    ThreadPool pool(threads);
    std::vector<int> hits(1000, 0);
    pool.ParallelFor(1000, [&](int64_t i, int worker) {
      EXPECT_GE(worker, 0);
      EXPECT_LT(worker, threads);
      ++hits[static_cast<size_t>(i)];
    });
    for (int h : hits) EXPECT_EQ(h, 1);
  }
}

TEST(ThreadPool, ResultsByIndexDoNotDependOnThreads) {
  auto run = [](int threads) {
    ThreadPool pool(threads);
    std::vector<double> out(257);
    pool.ParallelFor(257, [&](int64_t i, int) { out[static_cast<size_t>(i)] = 1.0 / (i + 1); });
    return out;
  };
  EXPECT_EQ(run(1), run(2));
  EXPECT_EQ(run(1), run(4));
}

TEST(ThreadPool, IsReusableAndHandlesEmptyRanges) {
  ThreadPool pool(2);
  pool.ParallelFor(0, [](int64_t, int) { FAIL(); });
  std::atomic<int> sum{0};
  for (int round = 0; round < 50; ++round) {
    pool.ParallelFor(10, [&](int64_t i, int) { sum += static_cast<int>(i); });
  }
  EXPECT_EQ(sum.load(), 50 * 45);
}

TEST(ThreadPool, RethrowsTheLowestFailedIndexAndStaysUsable) {
  ThreadPool pool(2);
  try {
    pool.ParallelFor(100, [](int64_t i, int) {
      if (i == 3 || i == 7) throw std::runtime_error("item " + std::to_string(i));
    });
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    // Items are handed out in order, so 3 has started whenever 7 has; the lowest failure wins.
    EXPECT_STREQ(e.what(), "item 3");
  }
  ThreadPool single(1);
  try {
    single.ParallelFor(100, [](int64_t i, int) {
      if (i == 3 || i == 7) throw std::runtime_error("item " + std::to_string(i));
    });
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "item 3");
  }
  int count = 0;
  single.ParallelFor(5, [&](int64_t, int) { ++count; });
  EXPECT_EQ(count, 5);
}

TEST(ThreadPool, NestedCallsRunInline) {
  ThreadPool pool(2);
  std::atomic<int> inner{0};
  pool.ParallelFor(4, [&](int64_t, int) {
    pool.ParallelFor(3, [&](int64_t, int worker) {
      EXPECT_EQ(worker, 0);
      ++inner;
    });
  });
  EXPECT_EQ(inner.load(), 12);
}

TEST(ThreadPool, TicksWhileWaiting) {
  ThreadPool pool(1);
  std::atomic<int> ticks{0};
  ThreadPool::ForOptions options;
  options.tick = std::chrono::milliseconds(1);
  options.on_tick = [&] { ++ticks; };
  pool.ParallelFor(
      1, [](int64_t, int) { std::this_thread::sleep_for(std::chrono::milliseconds(30)); }, options);
  EXPECT_GT(ticks.load(), 0);
}

}  // namespace parallel_test
}  // namespace
}  // namespace neuromod
