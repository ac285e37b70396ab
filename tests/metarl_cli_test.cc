// The meta-RL experiments through the CLI (docs/cli.md): a short meta-training run of two
// policies, its run directory and report, thread-count independence, --resume, and the bad-input
// exits (status 2 with the offending key or value named).
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "testing/cli.h"

namespace {
namespace metarl_cli_test {
namespace fs = std::filesystem;
using neuromod::testing::Cli;
using neuromod::testing::Json;
using neuromod::testing::ReadText;
using neuromod::testing::Result;

// A seconds-long version of metarl-ct-d2: 2 iterations of 2 tasks × 3 trajectories, a small
// network, a meta-test after every iteration.
const std::string kSmall =
    "metarl-ct-d2 --iterations 2 --set meta_batch=2 --set batch=3 --set test_tasks=2 "
    "--set test_batch=3 --set test_every=1 --set checkpoint_interval=1 "
    "--set policy.hidden_size=16 --set policy.nm_size=3 --set analysis.trajectories=2 "
    "--quiet --seeds 2 --policy spn,npn";

TEST(MetaRlCli, ShortMetaTrainingRunWritesTheContractsFilesAndReport) {
  const fs::path out = neuromod::testing::TempDir("metarl_short");
  const Result run = Cli("run " + kSmall + " --threads 2 --out " + out.string());
  ASSERT_EQ(run.status, 0) << run.err;
  EXPECT_TRUE(fs::exists(out / "experiment.yaml"));
  for (const char* policy : {"spn", "npn"}) {
    for (const char* seed : {"seed0", "seed1"}) {
      const fs::path dir = out / policy / seed;
      for (const char* f : {"config.yaml", "train.csv", "meta_test.csv", "summary.json",
                            "analysis.json", "checkpoint/MANIFEST.json"}) {
        EXPECT_TRUE(fs::exists(dir / f)) << dir / f;
      }
      const Json summary = Json::parse(ReadText(dir / "summary.json"));
      EXPECT_EQ(summary["experiment"], "metarl-ct-d2");
      EXPECT_EQ(summary["method"], policy);
      ASSERT_EQ(summary["meta_test"].size(), 5u);
      for (const auto& e : summary["meta_test"]) {
        EXPECT_GE(e["success_rate"].get<double>(), 0.0);
        EXPECT_LE(e["success_rate"].get<double>(), 1.0);
      }
      EXPECT_GT(summary["num_parameters"].get<int64_t>(), 0);
      EXPECT_EQ(summary["iterations"], 2);
    }
  }
  const Json spn = Json::parse(ReadText(out / "spn/seed0/summary.json"));
  const Json npn = Json::parse(ReadText(out / "npn/seed0/summary.json"));
  // d2: observation 17 + context 5 = 22 inputs, hidden 16, 3 actions. SPN: (22·16 + 16) +
  // (16·16 + 16) + (16·3 + 3) = 368 + 272 + 51 = 691. The NPN adds per layer W_g (in × 3 + 3)
  // and W_m (3 × 16 + 16): (22·3 + 3 + 64) + (16·3 + 3 + 64) = 133 + 115 = 248, so 939.
  EXPECT_EQ(spn["num_parameters"], 691);
  EXPECT_EQ(npn["num_parameters"], 939);
  // The run's report: table policy × update step, significance, plots.
  EXPECT_NE(run.out.find("| npn |"), std::string::npos) << run.out;
  const Result report = Cli("report " + out.string());
  ASSERT_EQ(report.status, 0) << report.err;
  EXPECT_NE(report.out.find("update 4"), std::string::npos) << report.out;
  EXPECT_NE(report.out.find("Significance against spn"), std::string::npos) << report.out;
  EXPECT_NE(report.out.find("| npn | 0 | 4 | 1 | gate |"), std::string::npos) << report.out;
  // The learning curves' summary: each seed's mean over its training meta-tests after the
  // last update (meta_test.csv), averaged over the seeds.
  {
    const auto at = report.out.find("Meta-test during training after 4 updates");
    ASSERT_NE(at, std::string::npos) << report.out;
    double sum = 0.0;
    for (const char* seed : {"seed0", "seed1"}) {
      std::istringstream csv(ReadText(out / "npn" / seed / "meta_test.csv"));
      std::string line;
      std::getline(csv, line);  // iteration,checkpoint,update,mean_return,success_rate,...
      double total = 0.0;
      int n = 0;
      while (std::getline(csv, line)) {
        std::vector<std::string> f;
        std::stringstream cells(line);
        for (std::string c; std::getline(cells, c, ',');) f.push_back(c);
        if (f.size() < 5 || f[1] != "training" || f[2] != "4") continue;
        total += std::stod(f[3]);
        ++n;
      }
      ASSERT_EQ(n, 2) << seed;  // a meta-test after each of the 2 iterations
      sum += total / n;
    }
    char expected[64];
    std::snprintf(expected, sizeof(expected), "| npn | %.3f", sum / 2);
    const auto row = report.out.find("| npn |", at);
    ASSERT_NE(row, std::string::npos);
    EXPECT_EQ(report.out.substr(row, std::string(expected).size()), expected) << report.out;
    EXPECT_NE(report.out.find("Significance of the means over training against spn", at),
              std::string::npos);
  }
  EXPECT_TRUE(fs::exists(out / "report.md"));
  for (const char* png :
       {"meta_test_return.png", "meta_test_success.png", "meta_training_return.png",
        "cka_npn_layer1_gate_update0.png", "cka_npn_layer2_output_update4.png",
        "cka_spn_layer1_output_update4.png"}) {
    EXPECT_TRUE(fs::exists(out / "plots" / png)) << png;
  }

  // One thread gives the same numbers; the parameter counts are printed without --quiet.
  const fs::path one = neuromod::testing::TempDir("metarl_one_thread");
  std::string verbose = kSmall;
  verbose.replace(verbose.find("--quiet "), 8, "");
  const Result single = Cli("run " + verbose + " --threads 1 --out " + one.string());
  ASSERT_EQ(single.status, 0) << single.err;
  EXPECT_NE(single.err.find("policy npn has 939 parameters"), std::string::npos) << single.err;
  for (const char* run_dir : {"spn/seed0", "spn/seed1", "npn/seed0", "npn/seed1"}) {
    EXPECT_EQ(ReadText(one / run_dir / "meta_test.csv"), ReadText(out / run_dir / "meta_test.csv"))
        << run_dir;
  }
  // A finished directory is refused without --resume; --resume leaves it as it is.
  const Result again = Cli("run " + kSmall + " --out " + out.string());
  EXPECT_EQ(again.status, 2);
  const std::string before = ReadText(out / "npn/seed1/meta_test.csv");
  const Result resumed = Cli("run " + kSmall + " --resume --out " + out.string());
  ASSERT_EQ(resumed.status, 0) << resumed.err;
  EXPECT_EQ(ReadText(out / "npn/seed1/meta_test.csv"), before);
  fs::remove_all(out);
  fs::remove_all(one);
}

TEST(MetaRlCli, BadInputExitsWithStatus2AndNamesTheProblem) {
  const fs::path out = neuromod::testing::TempDir("metarl_bad");
  const Result policy = Cli("run metarl-ct-d2 --policy npn,lstm --out " + out.string());
  EXPECT_EQ(policy.status, 2);
  EXPECT_NE(policy.err.find("lstm"), std::string::npos) << policy.err;
  EXPECT_NE(policy.err.find("spn-wide"), std::string::npos) << policy.err;
  const Result size = Cli("run metarl-nav2d --set batch=-4 --out " + out.string());
  EXPECT_EQ(size.status, 2);
  EXPECT_NE(size.err.find("batch"), std::string::npos) << size.err;
  const Result hidden = Cli("run metarl-ct-d3 --set policy.hidden_size=-1 --out " + out.string());
  EXPECT_EQ(hidden.status, 2);
  EXPECT_NE(hidden.err.find("policy.hidden_size"), std::string::npos) << hidden.err;
  const Result iterations = Cli("run metarl-ct-d2 --iterations -3 --out " + out.string());
  EXPECT_EQ(iterations.status, 2);
  EXPECT_NE(iterations.err.find("--iterations"), std::string::npos) << iterations.err;
  const Result algo = Cli("run metarl-ct-d2 --algo reptile --out " + out.string());
  EXPECT_EQ(algo.status, 2);
  EXPECT_NE(algo.err.find("algorithm"), std::string::npos) << algo.err;
  const Result curriculum = Cli("run ct8 --algo maml --out " + out.string());
  EXPECT_EQ(curriculum.status, 2);
  EXPECT_NE(curriculum.err.find("--algo does not apply"), std::string::npos) << curriculum.err;
  EXPECT_FALSE(fs::exists(out));  // nothing written before the config is valid
  // A Box action outside its bounds on `neuromod env`.
  const Result outside = Cli("env nav2d --actions '0.05;-0.2' --jsonl");
  EXPECT_EQ(outside.status, 2);
  EXPECT_NE(outside.err.find("element 1"), std::string::npos) << outside.err;
  // The policies are listed.
  const Result list = Cli("list");
  EXPECT_NE(list.out.find("policy spn-deep"), std::string::npos) << list.out;
  EXPECT_NE(list.out.find("experiment metarl-ct-d4"), std::string::npos) << list.out;
}

}  // namespace metarl_cli_test
}  // namespace
