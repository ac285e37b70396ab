#include "neuromod/experiment/run_jobs.h"

#include <gtest/gtest.h>

#include <stdexcept>

#include "neuromod/experiment/interrupt.h"

namespace neuromod::experiment {
namespace {
namespace run_jobs_test {

TEST(RunJobs, PlansMethodMajorJobsWithTheirRunDirectories) {
  const auto jobs = PlanRunJobs("out", {"ppo", "mask-lc"}, {3, 7});
  ASSERT_EQ(jobs.size(), 4u);
  EXPECT_EQ(jobs[0].method, "ppo");
  EXPECT_EQ(jobs[0].seed, 3u);
  EXPECT_EQ(jobs[1].dir, "out/ppo/seed7");
  EXPECT_EQ(jobs[2].dir, "out/mask-lc/seed3");
  EXPECT_EQ(RunDirectoryOf("o", "npn", 0), "o/npn/seed0");
}

TEST(RunJobs, ResultsComeBackInJobOrderWhateverTheThreadCount) {
  const auto jobs = PlanRunJobs("o", {"a", "b", "c"}, {0, 1, 2});
  std::atomic<int64_t> done{0};
  JobProgress progress{"test", 9, &done, true};
  auto run = [&](const RunJob& job) {
    ++done;
    if (job.method == "b" && job.seed == 1) throw std::runtime_error("diverged at iteration 4");
    if (job.method == "c" && job.seed == 2) return JobResult{RunStatus::kInterrupted, "stopped"};
    return JobResult{};
  };
  for (int threads : {1, 2, 5}) {
    done = 0;
    const RunResults r = RunJobsSideBySide(jobs, threads, progress, run);
    ASSERT_EQ(r.runs.size(), 9u);
    EXPECT_EQ(done.load(), 9);
    for (size_t i = 0; i < jobs.size(); ++i) {
      EXPECT_EQ(r.runs[i].method, jobs[i].method);
      EXPECT_EQ(r.runs[i].seed, jobs[i].seed);
    }
    // One failure does not cancel the other runs; the exception's text is the message.
    EXPECT_EQ(r.runs[4].status, RunStatus::kFailed);
    EXPECT_EQ(r.runs[4].message, "diverged at iteration 4");
    EXPECT_EQ(r.runs[8].status, RunStatus::kInterrupted);
    EXPECT_EQ(r.runs[0].status, RunStatus::kCompleted);
    EXPECT_FALSE(r.all_completed());
    EXPECT_TRUE(r.any_interrupted());
  }
}

TEST(RunJobs, NothingStartsAfterAStopRequest) {
  RequestStop();
  int calls = 0;
  const RunResults r = RunJobsSideBySide(PlanRunJobs("o", {"a"}, {0, 1}), 2,
                                         {"t", 2, nullptr, true}, [&](const RunJob&) {
                                           ++calls;
                                           return JobResult{};
                                         });
  ClearStopRequest();
  EXPECT_EQ(calls, 0);
  ASSERT_EQ(r.runs.size(), 2u);
  EXPECT_EQ(r.runs[1].status, RunStatus::kInterrupted);
  EXPECT_EQ(r.runs[1].message, "not started before the stop");
  EXPECT_TRUE(r.runs[1].method == "a" && r.runs[1].seed == 1u);
}

}  // namespace run_jobs_test
}  // namespace
}  // namespace neuromod::experiment
