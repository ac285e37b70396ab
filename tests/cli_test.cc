// End-to-end tests of the `neuromod` command line against the contract (docs/cli.md):
// exit statuses, JSON outputs, and the clear error for every kind of bad input.
#include "testing/cli.h"

#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

namespace {
namespace cli_test {
namespace fs = std::filesystem;
using Json = nlohmann::json;
using neuromod::testing::Cli;
using neuromod::testing::JsonLines;
using neuromod::testing::Result;
using neuromod::testing::TempDir;

TEST(Cli, VersionAndHelp) {
  EXPECT_EQ(Cli("--version").status, 0);
  const Result help = Cli("--help");
  EXPECT_EQ(help.status, 0);
  EXPECT_NE(help.out.find("report"), std::string::npos);
  EXPECT_EQ(Cli("env ctgraph --help").status, 0);
  EXPECT_EQ(Cli("run --help").status, 0);
  EXPECT_EQ(Cli("no-such-command").status, 2);
}

TEST(Cli, ListShowsEnvironmentsMethodsAndExperiments) {
  const Result r = Cli("list");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("environment ctgraph — "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("experiment ct8 — "), std::string::npos) << r.out;
}

TEST(Cli, CtgraphInfoFollowsTheContract) {
  const Result r = Cli("env ctgraph --info");
  ASSERT_EQ(r.status, 0) << r.err;
  const Json info = Json::parse(r.out);
  EXPECT_EQ(info["name"], "ctgraph");
  EXPECT_EQ(info["observation_shape"], Json::array({12, 12}));
  EXPECT_EQ(info["num_actions"], 3);
  EXPECT_TRUE(info["max_episode_steps"].is_null());
  EXPECT_EQ(info["depth"], 3);
  EXPECT_EQ(info["branching"], 2);
  EXPECT_EQ(info["num_leaves"], 8);
  EXPECT_EQ(info["optimal_actions"].size(), 9u);  // 1 free + 2d+1 controlled + 1 to end
  EXPECT_NEAR(info["p_random_success"].get<double>(), 1.0 / 2187.0, 1e-12);  // 1/3^7
}

TEST(Cli, OptimalActionsEarnTheRewardThenEndTheEpisodeAndAutoReset) {
  const Json info = Json::parse(Cli("env ctgraph --goal 5 --info").out);
  std::string actions;
  for (const auto& a : info["optimal_actions"]) actions += std::to_string(a.get<int>()) + ",";
  actions += "0";  // one more action starts a new episode
  const Result r = Cli("env ctgraph --goal 5 --actions " + actions + " --jsonl");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto lines = JsonLines(r.out);
  ASSERT_EQ(lines.size(), 10u);
  double total = 0;
  for (size_t i = 0; i < 9; ++i) {
    EXPECT_EQ(lines[i]["t"], static_cast<int>(i));
    total += lines[i]["reward"].get<double>();
    EXPECT_EQ(lines[i]["terminated"], i == 8);
    EXPECT_FALSE(lines[i]["truncated"].get<bool>());
  }
  EXPECT_DOUBLE_EQ(total, 1.0);
  EXPECT_EQ(lines[7]["state"], "end");
  EXPECT_DOUBLE_EQ(lines[7]["reward"].get<double>(), 1.0);
  EXPECT_EQ(lines[9]["t"], 0);  // auto-reset
  EXPECT_EQ(lines[9]["state"], "wait");
}

TEST(Cli, WithObsCarriesTheFlattenedObservation) {
  const auto lines = JsonLines(Cli("env ctgraph --actions 0 --jsonl --with-obs").out);
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_EQ(lines[0]["obs"].size(), 144u);
}

TEST(Cli, DumpAndRender) {
  const fs::path dir = TempDir("dump");
  fs::create_directories(dir);
  const Result r = Cli("env ctgraph --dump-observations " + (dir / "d.json").string() +
                       " --render " + (dir / "r.png").string());
  ASSERT_EQ(r.status, 0) << r.err;
  std::ifstream in(dir / "d.json");
  const Json dump = Json::parse(in);
  ASSERT_EQ(dump.size(), 18u);
  ASSERT_EQ(dump[0].size(), 12u);
  ASSERT_EQ(dump[0][0].size(), 12u);
  EXPECT_GT(fs::file_size(dir / "r.png"), 1000u);
  std::ifstream png(dir / "r.png", std::ios::binary);
  char magic[4];
  png.read(magic, 4);
  EXPECT_EQ(std::string(magic + 1, 3), "PNG");
  fs::remove_all(dir);
}

void ExpectUsageError(const std::string& args, const std::string& needle) {
  const Result r = Cli(args);
  EXPECT_EQ(r.status, 2) << args << "\nstdout: " << r.out << "\nstderr: " << r.err;
  EXPECT_NE(r.err.find(needle), std::string::npos) << args << "\nstderr: " << r.err;
}

TEST(Cli, BadInputIsAClearUsageError) {
  ExpectUsageError("env ctgraph --depth 0 --info", "graph_shape.depth");
  ExpectUsageError("env ctgraph --branching 1 --info", "graph_shape.branching_factor");
  ExpectUsageError("env ctgraph --goal 8 --info", "goal");
  ExpectUsageError("env ctgraph --set graph_shape.dpth=2 --info", "graph_shape.dpth");
  ExpectUsageError("env ctgraph --set graph_shape.dpth=2 --info", "depth");  // lists valid keys
  ExpectUsageError("env ctgraph --actions 0,x,1 --jsonl", "'x'");
  ExpectUsageError("env ctgraph --actions 0,7 --jsonl", "7");
  ExpectUsageError("env no-such-env --info", "no-such-env");
  ExpectUsageError("env ctgraph --config /no/such/file.yaml --info", "/no/such/file.yaml");
  ExpectUsageError("env ctgraph", "nothing to do");
  ExpectUsageError("run no-such-experiment", "no-such-experiment");
  ExpectUsageError("run ct8 --set bogus_key=1 --out /tmp/never", "bogus_key");
  ExpectUsageError("run ct8 --method no-such-method --out /tmp/never", "no-such-method");
  ExpectUsageError("run ct8 --steps-per-task 0", "steps-per-task");
}

TEST(Cli, RunRefusesANonEmptyOutputDirectory) {
  const fs::path dir = TempDir("refuse");
  fs::create_directories(dir);
  std::ofstream(dir / "keep.txt") << "precious";
  ExpectUsageError("run ct8 --method ppo --steps-per-task 512 --out " + dir.string(), "--resume");
  EXPECT_TRUE(fs::exists(dir / "keep.txt"));
  fs::remove_all(dir);
}

TEST(Cli, ShortCt8RunEndsWithTheTableAndWritesTheContractOutputs) {
  const fs::path dir = TempDir("ct8");
  const Result r =
      Cli("run ct8 --method mask-blc,ppo,ste --seed 0 --steps-per-task 1024 --quiet "
          "--out " +
          dir.string());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("| mask-blc | "), std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(dir / "experiment.yaml"));
  for (const std::string m : {"mask-blc", "ppo", "ste"}) {
    const fs::path run = dir / m / "seed0";
    std::ifstream in(run / "summary.json");
    const Json s = Json::parse(in);
    for (const char* key : {"experiment", "method", "seed", "wall_seconds", "env_steps",
                            "total_eval", "forward_transfer", "final_eval"}) {
      EXPECT_TRUE(s.contains(key)) << m << " lacks " << key;
    }
    EXPECT_EQ(s["env_steps"], 8 * 1024);
    EXPECT_EQ(s["final_eval"].size(), 8u);
    EXPECT_TRUE(fs::exists(run / "eval.csv"));
    EXPECT_TRUE(fs::exists(run / "train.csv"));
    EXPECT_TRUE(fs::exists(run / "checkpoint" / "state.json"));
    if (m != "ste") {
      EXPECT_EQ(s["forward_transfer"]["per_task"].size(), 8u) << m;
      EXPECT_EQ(s["forward_transfer_evaluation"]["per_task"].size(), 8u) << m;
    }
  }
  EXPECT_TRUE(fs::exists(dir / "report.md"));
  EXPECT_TRUE(fs::exists(dir / "plots" / "lifelong_evaluation.png"));
  // The trained masks reload for evaluation.
  const Result eval =
      Cli("run ct8 --method mask-blc --seed 0 --steps-per-task 1024 --eval-only "
          "--out " +
          dir.string());
  ASSERT_EQ(eval.status, 0) << eval.err;
  std::ifstream in(dir / "mask-blc" / "seed0" / "eval_only.json");
  const Json e = Json::parse(in);
  EXPECT_EQ(e["eval"].size(), 8u);
  // A crash between SaveCheckpoint's two renames leaves only checkpoint.old: still loadable.
  const fs::path seed_dir = dir / "mask-blc" / "seed0";
  fs::rename(seed_dir / "checkpoint", seed_dir / "checkpoint.old");
  const Result eval_old = Cli(
      "run ct8 --method mask-blc --seed 0 --steps-per-task 1024 --eval-only --out " + dir.string());
  EXPECT_EQ(eval_old.status, 0) << eval_old.err;
  fs::rename(seed_dir / "checkpoint.old", seed_dir / "checkpoint");
  // A finished directory is refused without --resume/--force; --resume leaves it as it is.
  EXPECT_EQ(Cli("run ct8 --method ppo --seed 0 --steps-per-task 1024 --out " + dir.string()).status,
            2);
  EXPECT_EQ(Cli("run ct8 --method mask-blc,ppo,ste --seed 0 --steps-per-task 1024 --quiet "
                "--resume --out " +
                dir.string())
                .status,
            0);
  const Result report = Cli("report " + dir.string() + " --no-plots");
  ASSERT_EQ(report.status, 0) << report.err;
  EXPECT_NE(report.out.find("| ppo | "), std::string::npos);
  EXPECT_EQ(Cli("report " + dir.string() + " --no-plots --forward-transfer evaluation").status, 0);
  // Tables 5.19–5.23: the per-task table, one column per CT8 task, on request only.
  EXPECT_EQ(report.out.find("Forward transfer per task"), std::string::npos);
  const Result per_task = Cli("report " + dir.string() + " --no-plots --per-task");
  ASSERT_EQ(per_task.status, 0) << per_task.err;
  EXPECT_NE(per_task.out.find("| Method | 1 | 2 | 3 | 4 | 5 | 6 | 7 | 8 | Avg |"),
            std::string::npos)
      << per_task.out;
  EXPECT_NE(per_task.out.find("| mask-blc | "), std::string::npos) << per_task.out;
  const Result bad_ft = Cli("report " + dir.string() + " --no-plots --forward-transfer eval");
  EXPECT_EQ(bad_ft.status, 2);
  EXPECT_NE(bad_ft.err.find("forward-transfer"), std::string::npos) << bad_ft.err;
  fs::remove_all(dir);
}

TEST(Cli, PerTaskForwardTransferIsRefusedForAMetaRlRun) {
  // A committed meta-RL run folder (docs/results.md, Fig. 4.6a), copied: report writes into it.
  const fs::path dir = TempDir("per_task_metarl");
  fs::copy(fs::path(NEUROMOD_SOURCE_DIR) / "results" / "metarl-ct-d2", dir,
           fs::copy_options::recursive);
  const Result r = Cli("report " + dir.string() + " --no-plots --per-task");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.err.find("--per-task"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("metarl"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("curriculum"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;  // no table without the one asked for
  // The same folder reports without the flag.
  EXPECT_EQ(Cli("report " + dir.string() + " --no-plots").status, 0);
  fs::remove_all(dir);
}

TEST(Cli, ShortMg10RunOnTheGridWorlds) {
  const fs::path dir = TempDir("mg10");
  const Result r = Cli(
      "run mg10 --method mask-blc,ste --seed 0 --steps-per-task 512 --quiet --out " + dir.string());
  ASSERT_EQ(r.status, 0) << r.err;
  std::ifstream in(dir / "mask-blc" / "seed0" / "summary.json");
  const Json s = Json::parse(in);
  EXPECT_EQ(s["env_steps"], 10 * 512);
  EXPECT_EQ(s["final_eval"].size(), 10u);
  EXPECT_EQ(s["forward_transfer"]["per_task"].size(), 10u);
  // MiniGrid's indices enter the network unscaled (configs/experiments/mg10.yaml).
  std::ifstream config(dir / "mask-blc" / "seed0" / "config.yaml");
  const std::string text((std::istreambuf_iterator<char>(config)),
                         std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("observation_scale: 1.0"), std::string::npos);
  // Fig. 5.8 on MG10: task 7 (the first lava world) along its shortest path, which ends on the
  // goal: turn right, 6 × forward down column 1, turn left, 6 × forward along the bottom row.
  std::ifstream probs(dir / "mask-blc" / "seed0" / "action_probabilities.json");
  const Json p = Json::parse(probs);
  EXPECT_EQ(p["task"], 6);
  ASSERT_EQ(p["steps"].size(), 14u);
  EXPECT_EQ(p["steps"][0]["optimal_action"], 1);
  EXPECT_EQ(p["steps"][0]["probabilities"].size(), 3u);
  fs::remove_all(dir);
}

}  // namespace cli_test
}  // namespace
