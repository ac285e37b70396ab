// Kill and resume through the `neuromod` binary (docs/cli.md: Ctrl-C/SIGTERM checkpoint, exit
// 130/143, `--resume` continues): a short `pearl-point-robot` and a short `metarl-cheetah-dir`
// run are stopped once their first checkpoint exists, resumed, and every output must equal that
// of an uninterrupted run, timing columns aside. The cheetah case is skipped without MuJoCo.
#include <gtest/gtest.h>
#include <signal.h>

#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "testing/cli.h"

namespace {
namespace resume_cli_test {
namespace fs = std::filesystem;
using neuromod::testing::Cli;
using neuromod::testing::InterruptWhenExists;
using neuromod::testing::Json;
using neuromod::testing::Result;
using neuromod::testing::TempDir;

std::string Read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The first `fields` comma-separated fields of every line (the timing columns come last).
std::string LeadingFields(const std::string& csv, int fields) {
  std::istringstream in(csv);
  std::string line, out;
  while (std::getline(in, line)) {
    size_t end = 0;
    for (int f = 0; f < fields && end != std::string::npos; ++f) {
      end = line.find(',', f == 0 ? 0 : end + 1);
    }
    out += line.substr(0, end) + '\n';
  }
  return out;
}

Json SummaryWithoutTiming(const fs::path& run) {
  Json s = Json::parse(Read(run / "summary.json"));
  for (const char* key : {"wall_seconds", "timing", "seconds", "env_steps_per_second"}) {
    s.erase(key);
  }
  return s;
}

std::vector<std::string> Split(const std::string& args) {
  std::istringstream in(args);
  std::vector<std::string> out;
  for (std::string a; in >> a;) out.push_back(a);
  return out;
}

// Runs `args` straight into `a`; runs it into `b`, stops it with `signal` once `checkpoint`
// (relative to the run directory) exists, and resumes it.
void RunStoppedAndResumed(const std::string& args, const fs::path& a, const fs::path& b,
                          const std::string& run, const std::string& checkpoint, int signal) {
  const Result straight = Cli(args + " --out " + a.string());
  ASSERT_EQ(straight.status, 0) << straight.err;
  const int stopped =
      InterruptWhenExists(Split(args + " --out " + b.string()), b / run / checkpoint, signal);
  ASSERT_EQ(stopped, 128 + signal) << "the run was not stopped by the signal";
  ASSERT_TRUE(fs::exists(b / run / checkpoint));
  EXPECT_FALSE(fs::exists(b / run / "summary.json"));  // stopped before the end
  const Result resumed = Cli(args + " --resume --out " + b.string());
  ASSERT_EQ(resumed.status, 0) << resumed.err;
}

TEST(ResumeCli, PearlPointRobotStoppedBySigintEndsAsTheUninterruptedRun) {
  const fs::path a = TempDir("resume_pearl_straight"), b = TempDir("resume_pearl_stopped");
  // pearl_cli_test's miniature settings, 6 iterations with a checkpoint after each.
  const std::string args =
      "run pearl-point-robot --iterations 6 --policy npn --seeds 1 --threads 1 --quiet"
      " --set checkpoint_every=1 --set pearl.num_train_tasks=3 --set pearl.num_eval_tasks=2"
      " --set pearl.net_size=16 --set pearl.encoder_size=16 --set pearl.meta_batch=2"
      " --set pearl.batch_size=8 --set pearl.embedding_batch_size=8"
      " --set pearl.embedding_mini_batch_size=8 --set pearl.num_initial_steps=20"
      " --set pearl.num_tasks_sample=1 --set pearl.num_steps_prior=20"
      " --set pearl.num_extra_rl_steps_posterior=20 --set pearl.num_train_steps_per_itr=20"
      " --set pearl.num_steps_per_eval=40 --set pearl.max_path_length=20"
      " --set meta_test_trajectories=3";
  RunStoppedAndResumed(args, a, b, "npn/seed0", "checkpoint/state.json", SIGINT);
  const fs::path ra = a / "npn" / "seed0", rb = b / "npn" / "seed0";
  for (const char* file : {"train.csv", "eval.csv", "meta_test.csv"}) {
    EXPECT_EQ(Read(ra / file), Read(rb / file)) << file;
  }
  EXPECT_EQ(LeadingFields(Read(ra / "timing.csv"), 1), LeadingFields(Read(rb / "timing.csv"), 1));
  EXPECT_EQ(SummaryWithoutTiming(ra), SummaryWithoutTiming(rb));
  fs::remove_all(a);
  fs::remove_all(b);
}

TEST(ResumeCli, MetaRlCheetahDirStoppedBySigtermEndsAsTheUninterruptedRun) {
  if (Cli("list").out.find("environment cheetah-dir") == std::string::npos) {
    GTEST_SKIP() << "built without MuJoCo: no cheetah-dir environment";
  }
  const fs::path a = TempDir("resume_cavia_straight"), b = TempDir("resume_cavia_stopped");
  // metarl-cheetah-dir with a small network and 2 tasks × 2 trajectories of 200 steps.
  const std::string args =
      "run metarl-cheetah-dir --iterations 4 --policy npn --seeds 1 --threads 1 --quiet"
      " --set meta_batch=2 --set batch=2 --set test_tasks=2 --set test_batch=2"
      " --set test_every=2 --set checkpoint_interval=1 --set policy.hidden_size=16"
      " --set policy.nm_size=4 --set policy.context_size=3 --set analysis.trajectories=2";
  RunStoppedAndResumed(args, a, b, "npn/seed0", "checkpoint/MANIFEST.json", SIGTERM);
  const fs::path ra = a / "npn" / "seed0", rb = b / "npn" / "seed0";
  // train.csv: the 11 columns before the per-phase seconds.
  EXPECT_EQ(LeadingFields(Read(ra / "train.csv"), 11), LeadingFields(Read(rb / "train.csv"), 11));
  EXPECT_EQ(Read(ra / "meta_test.csv"), Read(rb / "meta_test.csv"));
  EXPECT_EQ(Read(ra / "analysis.json"), Read(rb / "analysis.json"));
  EXPECT_EQ(SummaryWithoutTiming(ra), SummaryWithoutTiming(rb));
  fs::remove_all(a);
  fs::remove_all(b);
}

}  // namespace resume_cli_test
}  // namespace
