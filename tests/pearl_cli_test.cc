// `neuromod run pearl-point-robot` end to end through the CLI on a miniature configuration:
// the contract's run directory for both policies, `--resume` of a finished directory, the
// report (table, significance, plots) and bad input (exit 2, nothing written).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "testing/cli.h"

namespace neuromod {
namespace {
namespace pearl_cli_test {
using testing::Cli;
using testing::Json;
using testing::Result;
using testing::TempDir;
namespace fs = std::filesystem;

// Minutes → a second: tiny networks, a few transitions and gradient steps per iteration.
const std::string kTiny =
    " --set pearl.num_train_tasks=3 --set pearl.num_eval_tasks=2 --set pearl.net_size=16"
    " --set pearl.encoder_size=16 --set pearl.meta_batch=2 --set pearl.batch_size=8"
    " --set pearl.embedding_batch_size=8 --set pearl.embedding_mini_batch_size=8"
    " --set pearl.num_initial_steps=20 --set pearl.num_tasks_sample=1"
    " --set pearl.num_steps_prior=20 --set pearl.num_extra_rl_steps_posterior=20"
    " --set pearl.num_train_steps_per_itr=2 --set pearl.num_steps_per_eval=40"
    " --set pearl.max_path_length=20 --set meta_test_trajectories=3";

// posterior.csv of a tiny point-robot run (2 test tasks, latent 5, 20-step trajectories): the
// goal of each task is one of the task set's, the oracle's return is that of stepping straight
// to it (recomputed here: each coordinate moves by at most 0.1 per step, reward −distance after
// the move), and the posterior's variances are positive.
void ExpectPosteriorCsv(const fs::path& path) {
  std::ifstream in(path);
  ASSERT_TRUE(in) << path;
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line,
            "task,goal_x,goal_y,oracle_return,mu_0,mu_1,mu_2,mu_3,mu_4,var_0,var_1,var_2,var_3,"
            "var_4");
  int rows = 0;
  while (std::getline(in, line)) {
    std::vector<double> v;
    std::stringstream fields(line);
    for (std::string f; std::getline(fields, f, ',');) v.push_back(std::stod(f));
    ASSERT_EQ(v.size(), 14u) << line;
    const double gx = v[1], gy = v[2];
    EXPECT_LE(std::abs(gx), 0.5);
    EXPECT_LE(std::abs(gy), 0.5);
    double x = 0.0, y = 0.0, oracle = 0.0;
    for (int t = 0; t < 20; ++t) {
      x += std::clamp(gx - x, -0.1, 0.1);
      y += std::clamp(gy - y, -0.1, 0.1);
      oracle -= std::hypot(x - gx, y - gy);
    }
    EXPECT_NEAR(v[3], oracle, 1e-5) << line;
    EXPECT_LT(v[3], 0.0);
    for (int d = 0; d < 5; ++d) EXPECT_GT(v[9 + d], 0.0) << line;
    ++rows;
  }
  EXPECT_EQ(rows, 2);
}

TEST(PearlCli, OneIterationRunWritesTheContractOutputsAndReports) {
  const fs::path dir = TempDir("pearl");
  const std::string args = "run pearl-point-robot --iterations 1 --seeds 2 --threads 1 --quiet" +
                           kTiny + " --out " + dir.string();
  const Result r = Cli(args);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("| spn | "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("| npn | "), std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(dir / "experiment.yaml"));
  for (const std::string policy : {"spn", "npn"}) {
    for (const std::string seed : {"seed0", "seed1"}) {
      const fs::path run = dir / policy / seed;
      std::ifstream in(run / "summary.json");
      const Json s = Json::parse(in);
      for (const char* key : {"experiment", "method", "seed", "wall_seconds", "env_steps",
                              "final_test_return", "meta_test", "iterations"}) {
        EXPECT_TRUE(s.contains(key)) << policy << " lacks " << key;
      }
      EXPECT_EQ(s["method"], policy);
      EXPECT_EQ(s["iterations"], 1);
      EXPECT_EQ(s["meta_test"].size(), 3u);
      // 3 training tasks × 20 initial steps, then 20 prior + 20 extra steps for one task.
      EXPECT_EQ(s["env_steps"], 3 * 20 + 20 + 20);
      ExpectPosteriorCsv(run / "posterior.csv");
      for (const char* file :
           {"config.yaml", "train.csv", "eval.csv", "meta_test.csv", "timing.csv",
            "checkpoint/state.json", "checkpoint/learner.pt", "checkpoint/buffers.bin"}) {
        EXPECT_TRUE(fs::exists(run / file)) << run / file;
      }
    }
  }
  EXPECT_TRUE(fs::exists(dir / "report.md"));
  EXPECT_TRUE(fs::exists(dir / "plots" / "pearl_test_return.png"));
  EXPECT_TRUE(fs::exists(dir / "plots" / "pearl_meta_test.png"));
  EXPECT_TRUE(fs::exists(dir / "plots" / "pearl_posterior.png"));
  // A finished directory: refused without --resume; --resume leaves the results as they are.
  std::ifstream before_in(dir / "npn" / "seed1" / "meta_test.csv");
  const std::string before((std::istreambuf_iterator<char>(before_in)), {});
  EXPECT_EQ(Cli(args).status, 2);
  EXPECT_EQ(Cli(args + " --resume").status, 0);
  std::ifstream after_in(dir / "npn" / "seed1" / "meta_test.csv");
  EXPECT_EQ(before, std::string((std::istreambuf_iterator<char>(after_in)), {}));
  const Result report = Cli("report " + dir.string() + " --no-plots");
  ASSERT_EQ(report.status, 0) << report.err;
  EXPECT_NE(report.out.find("Against spn"), std::string::npos) << report.out;
  EXPECT_NE(report.out.find("Goal inference"), std::string::npos) << report.out;
  EXPECT_NE(report.out.find("| Method | Prior z (trajectory 0) | Posterior z (last trajectory) | "
                            "Oracle | Goal from μ (LOO R²) | Seeds |"),
            std::string::npos)
      << report.out;
  // A reference policy asked for by name that has no run is refused, not silently dropped.
  const Result unknown = Cli("report " + dir.string() + " --no-plots --against nosuch");
  EXPECT_EQ(unknown.status, 2) << unknown.out;
  EXPECT_NE(unknown.err.find("--against 'nosuch'"), std::string::npos) << unknown.err;
  fs::remove_all(dir);
}

TEST(PearlCli, BadInputIsAUsageErrorAndWritesNothing) {
  const fs::path dir = TempDir("pearl_bad");
  struct Case {
    std::string args, needle;
  };
  const std::vector<Case> cases = {
      {"--policy nm", "nm"},
      {"--set pearl.policy=npn", "pearl.policy"},
      {"--set pearl.batch_size=0", "pearl.batch_size"},
      {"--set pearl.bogus=1", "bogus"},
      {"--iterations 0", "iterations"},
      {"--steps-per-task 100", "--steps-per-task"},
      {"--device gpu", "pearl.device"},  // the shortcut sets pearl.device (cpu or cuda)
  };
  for (const auto& c : cases) {
    const Result r = Cli("run pearl-point-robot --quiet " + c.args + " --out " + dir.string());
    EXPECT_EQ(r.status, 2) << c.args << ": " << r.err;
    EXPECT_NE(r.err.find(c.needle), std::string::npos) << c.args << ": " << r.err;
    EXPECT_FALSE(fs::exists(dir)) << c.args;
  }
  // The cheetah's environment config is checked before anything runs (MuJoCo builds only).
  const Result list = Cli("list");
  if (list.out.find("cheetah-dir") != std::string::npos) {
    const Result r = Cli(
        "run pearl-cheetah-dir --quiet --set pearl.env_config.frame_skip=-1 --out " + dir.string());
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_NE(r.err.find("frame_skip"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir));
  }
}

}  // namespace pearl_cli_test
}  // namespace
}  // namespace neuromod
