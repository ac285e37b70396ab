// CAVIA on Half-Cheetah through the CLI (issue 11): short `metarl-cheetah-dir` and
// `metarl-cheetah-vel` runs of both policies with a Gaussian head on the 6 motors, their run
// directories, the report with the CKA heatmaps, bad cheetah configs (exit 2, nothing written),
// and `neuromod list` naming each policy once. The runs are skipped without MuJoCo.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "testing/cli.h"

namespace {
namespace metarl_cheetah_cli_test {
namespace fs = std::filesystem;
using neuromod::testing::Cli;
using neuromod::testing::Json;
using neuromod::testing::Result;
using neuromod::testing::TempDir;

std::string Read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

bool CheetahBuilt() { return Cli("list").out.find("environment cheetah-dir") != std::string::npos; }

// One iteration of 2 tasks × 2 trajectories (200 steps), a meta-test of 2 × 2, small networks.
std::string Small(const std::string& experiment) {
  return "run " + experiment +
         " --iterations 1 --seeds 1 --policy spn,npn --threads 1 --quiet --set meta_batch=2"
         " --set batch=2 --set test_tasks=2 --set test_batch=2 --set policy.hidden_size=16"
         " --set policy.nm_size=4 --set policy.context_size=3 --set analysis.tasks=3"
         " --set analysis.trajectories=2";
}

TEST(MetaRlCheetahCli, DirectionRunWritesTheRunDirectoryAndTheCkaReport) {
  if (!CheetahBuilt()) GTEST_SKIP() << "built without MuJoCo: no cheetah-dir environment";
  const fs::path out = TempDir("cavia_cheetah_dir");
  const Result run = Cli(Small("metarl-cheetah-dir") + " --out " + out.string());
  ASSERT_EQ(run.status, 0) << run.err;
  for (const char* policy : {"spn", "npn"}) {
    const fs::path dir = out / policy / "seed0";
    for (const char* f : {"config.yaml", "train.csv", "meta_test.csv", "summary.json",
                          "analysis.json", "checkpoint/MANIFEST.json"}) {
      EXPECT_TRUE(fs::exists(dir / f)) << dir / f;
    }
    const Json s = Json::parse(Read(dir / "summary.json"));
    EXPECT_EQ(s["experiment"], "metarl-cheetah-dir");
    // 2 tasks × 2 trajectories × 200 steps (never terminated), before and after the inner step.
    EXPECT_EQ(s["env_steps"], 1600);
    ASSERT_EQ(s["meta_test"].size(), 5u);
    // The final meta-test per task: its mean over the (equally sized) tasks is the table's.
    const Json& tasks = s["meta_test_tasks"];
    ASSERT_EQ(tasks.size(), 2u);
    for (size_t k = 0; k < 5; ++k) {
      const double mean =
          (tasks[0]["mean_return"][k].get<double>() + tasks[1]["mean_return"][k].get<double>()) /
          2.0;
      EXPECT_NEAR(mean, s["meta_test"][k]["mean_return"].get<double>(), 1e-9) << k;
    }
    EXPECT_TRUE(tasks[0]["task"].contains("direction")) << tasks.dump();
    // The CKA analysis compares the two directions (2 tasks, whatever analysis.tasks says), at
    // the 5 update steps, 200 steps × 2 trajectories per task.
    const Json a = Json::parse(Read(dir / "analysis.json"));
    EXPECT_EQ(a["tasks"], 2);
    EXPECT_EQ(a["updates"], 5);
    EXPECT_EQ(a["samples"], 400);
  }
  // 20 observations + 3 context = 23 inputs, hidden 16, a Gaussian head on 6 motors with a
  // state-independent log σ (6). SPN: (23·16 + 16) + (16·16 + 16) + (16·6 + 6) + 6 = 384 + 272
  // + 102 + 6 = 764. The NPN adds per layer W_g (in·4 + 4) and W_m (4·16 + 16 = 80):
  // (92 + 4 + 80) + (64 + 4 + 80) = 176 + 148 = 324, so 1088.
  EXPECT_EQ(Json::parse(Read(out / "spn/seed0/summary.json"))["num_parameters"], 764);
  EXPECT_EQ(Json::parse(Read(out / "npn/seed0/summary.json"))["num_parameters"], 1088);
  const Result report = Cli("report " + out.string());
  ASSERT_EQ(report.status, 0) << report.err;
  EXPECT_NE(report.out.find("| npn | 0 | 2 | 1 | gate |"), std::string::npos) << report.out;
  EXPECT_NE(report.out.find("comparable level of meta-test return"), std::string::npos);
  for (const char* png :
       {"meta_test_return.png", "cka_spn_layer2_output_update4.png",
        "cka_npn_layer1_gate_update0.png", "cka_npn_layer2_modulators_update4.png"}) {
    EXPECT_TRUE(fs::exists(out / "plots" / png)) << png;
  }
  fs::remove_all(out);
}

TEST(MetaRlCheetahCli, VelocityRunAnalysesTheRequestedNumberOfTargets) {
  if (!CheetahBuilt()) GTEST_SKIP() << "built without MuJoCo: no cheetah-vel environment";
  const fs::path out = TempDir("cavia_cheetah_vel");
  const Result run = Cli(Small("metarl-cheetah-vel") + " --set env_config.max_episode_steps=50" +
                         " --out " + out.string());
  ASSERT_EQ(run.status, 0) << run.err;
  const Json s = Json::parse(Read(out / "npn/seed0/summary.json"));
  EXPECT_EQ(s["env_steps"], 2 * 2 * 50 * 2);  // the shortened horizon
  // No success criterion for velocity tasks.
  for (const auto& e : s["meta_test"]) EXPECT_EQ(e["success_rate"], 0.0);
  const Json a = Json::parse(Read(out / "npn/seed0/analysis.json"));
  EXPECT_EQ(a["tasks"], 3);      // analysis.tasks targets
  EXPECT_EQ(a["samples"], 100);  // 50 steps × 2 trajectories
  const Result report = Cli("report " + out.string() + " --no-plots");
  ASSERT_EQ(report.status, 0) << report.err;
  EXPECT_NE(report.out.find("| npn | 0 | 3 | 1 | gate |"), std::string::npos) << report.out;
  fs::remove_all(out);
}

TEST(MetaRlCheetahCli, BadCheetahConfigsAreUsageErrorsAndWriteNothing) {
  if (!CheetahBuilt()) GTEST_SKIP() << "built without MuJoCo: no cheetah environments";
  const fs::path out = TempDir("cavia_cheetah_bad");
  struct Case {
    std::string args, needle;
  };
  for (const Case& c :
       {Case{"metarl-cheetah-dir --set env_config.frame_skip=-1", "frame_skip"},
        Case{"metarl-cheetah-vel --set env_config.task_set=pearl", "task_set"},
        Case{"metarl-cheetah-dir --set env_config.direction=2", "direction"},
        Case{"metarl-cheetah-vel --set env_config.velocity_low=3", "velocity_low"}}) {
    const Result r = Cli("run " + c.args + " --quiet --out " + out.string());
    EXPECT_EQ(r.status, 2) << c.args << ": " << r.err;
    EXPECT_NE(r.err.find(c.needle), std::string::npos) << c.args << ": " << r.err;
    EXPECT_FALSE(fs::exists(out)) << c.args;
  }
}

TEST(MetaRlCheetahCli, ListNamesEachPolicyOnceWithTheKindsThatDefineIt) {
  const std::string list = Cli("list").out;
  for (const std::string policy : {"spn", "npn"}) {
    const std::string prefix = "policy " + policy + " — ";
    const size_t first = list.find("\n" + prefix);
    ASSERT_NE(first, std::string::npos) << list;
    EXPECT_EQ(list.find("\n" + prefix, first + 1), std::string::npos) << policy << " twice";
    const std::string line = list.substr(first + 1, list.find('\n', first + 1) - first - 1);
    EXPECT_NE(line.find("[metarl] "), std::string::npos) << line;
    EXPECT_NE(line.find("[pearl] "), std::string::npos) << line;
  }
  EXPECT_NE(list.find("\npolicy spn-wide — meta-RL"), std::string::npos) << list;  // one kind
  EXPECT_NE(list.find("experiment metarl-cheetah-dir — "), std::string::npos);
  EXPECT_NE(list.find("experiment metarl-cheetah-vel — "), std::string::npos);
}

}  // namespace metarl_cheetah_cli_test
}  // namespace
