// The hostile-input issue's cases through the command line: YAML aliases and endless files exit
// 2 naming the file or key (never a signal); --force and --resume never remove a file neuromod did
// not write; checkpoints only load into the network and the run they belong to; kinds without
// --eval-only refuse it; and the validation gaps that used to exit 0 exit 2.
#include <gtest/gtest.h>

#include <chrono>
#include <fstream>

#include "testing/cli.h"

namespace {
namespace cli_hostile_input_test {
namespace fs = std::filesystem;
using neuromod::testing::Cli;
using neuromod::testing::ReadText;
using neuromod::testing::Result;
using neuromod::testing::TempDir;

// Two PPO iterations per task (4 workers x 128 steps), checkpoints every iteration.
std::string ShortCt8(const std::string& extra, const fs::path& out) {
  return "run ct8 --steps-per-task 1024 --quiet --threads 1 --set checkpoint_interval=1 --out " +
         out.string() + " " + extra;
}

void ExpectRefused(const Result& r, int status, const std::string& fragment,
                   const std::string& what) {
  EXPECT_EQ(r.status, status) << what << "\n" << r.err;
  EXPECT_NE(r.err.find(fragment), std::string::npos) << what << "\n" << r.err;
  EXPECT_EQ(r.err.find("[json.exception"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("internal check"), std::string::npos) << r.err;
}

TEST(CliHostileInput, YamlAliasesAndEndlessFilesExitTwo) {
  const fs::path dir = TempDir("hostile_yaml");
  fs::create_directories(dir);
  const fs::path out = dir / "out";
  ExpectRefused(Cli("run ct8 --set 'x=&a [*a]' --out " + out.string()), 2, "--set x",
                "cyclic --set");
  ExpectRefused(Cli("env ctgraph --info --set 'graph_shape.depth=&a [*a, *a]'"), 2, "nested deeper",
                "cyclic env --set");
  std::string bomb = "a: &a [x, x, x, x, x, x, x, x, x]\n";
  for (char c = 'b'; c <= 'i'; ++c) {
    const std::string p(1, static_cast<char>(c - 1));
    bomb += std::string(1, c) + ": &" + c + " [*" + p + ", *" + p + ", *" + p + ", *" + p + ", *" +
            p + ", *" + p + ", *" + p + ", *" + p + ", *" + p + "]\n";
  }
  std::ofstream(dir / "bomb.yaml") << bomb;
  std::ofstream(dir / "cycle.yaml") << "experiment: x\nkind: curriculum\ntasks: &t [*t]\n";
  const auto t0 = std::chrono::steady_clock::now();
  ExpectRefused(Cli("env ctgraph --info --config " + (dir / "bomb.yaml").string()), 2, "bomb.yaml",
                "alias bomb");
  ExpectRefused(Cli("run " + (dir / "cycle.yaml").string() + " --out " + out.string()), 2,
                "cycle.yaml", "cyclic experiment file");
  if (fs::exists("/dev/zero")) {
    ExpectRefused(Cli("env ctgraph --info --config /dev/zero"), 2, "/dev/zero", "/dev/zero");
  }
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 30.0);
  // `report` on a run directory whose experiment.yaml is cyclic.
  fs::create_directories(dir / "run");
  std::ofstream(dir / "run" / "experiment.yaml") << "kind: &k [*k]\n";
  ExpectRefused(Cli("report " + (dir / "run").string()), 2, "experiment.yaml", "cyclic report");
  EXPECT_FALSE(fs::exists(out));
  fs::remove_all(dir);
}

TEST(CliHostileInput, ForceAndResumeNeverRemoveUserFiles) {
  const fs::path dir = TempDir("hostile_force");
  // A user's folder with their own experiment.yaml (a copy of a shipped config) and notes.
  fs::create_directories(dir / "mine");
  fs::copy_file(NEUROMOD_SOURCE_DIR "/configs/experiments/ct8.yaml",
                dir / "mine" / "experiment.yaml");
  std::ofstream(dir / "mine" / "notes.txt") << "precious";
  ExpectRefused(Cli(ShortCt8("--method mask-ri --seed 0 --force", dir / "mine")), 2,
                "holds no neuromod run", "--force on a user folder");
  ExpectRefused(Cli(ShortCt8("--method mask-ri --seed 0 --resume", dir / "mine")), 2,
                "holds no neuromod run", "--resume on a user folder");
  EXPECT_EQ(ReadText(dir / "mine" / "notes.txt"), "precious");
  EXPECT_TRUE(fs::exists(dir / "mine" / "experiment.yaml"));

  // A real run: --force refuses while a user file sits beside the run output.
  const fs::path run = dir / "run";
  ASSERT_EQ(Cli(ShortCt8("--method mask-ri --seed 0", run)).status, 0);
  EXPECT_TRUE(fs::exists(run / ".neuromod-run"));
  std::ofstream(run / "my-analysis.ipynb") << "precious";
  ExpectRefused(Cli(ShortCt8("--method mask-ri --seed 0 --force", run)), 2, "my-analysis.ipynb",
                "--force beside a user file");
  EXPECT_TRUE(fs::exists(run / "mask-ri" / "seed0" / "summary.json"));
  // --resume removes neuromod's own stale temporaries only.
  const fs::path seed0 = run / "mask-ri" / "seed0";
  fs::remove(seed0 / "summary.json");
  std::ofstream(seed0 / "eval.csv.neuromod-tmp.4242") << "left by a killed writer";
  std::ofstream(seed0 / "mine.tmp.123") << "precious";
  std::ofstream(seed0 / "eval.csv.tmp.77") << "an older version's, or the user's";
  ASSERT_EQ(Cli(ShortCt8("--method mask-ri --seed 0 --resume", run)).status, 0);
  EXPECT_FALSE(fs::exists(seed0 / "eval.csv.neuromod-tmp.4242"));
  EXPECT_TRUE(fs::exists(seed0 / "mine.tmp.123"));
  EXPECT_TRUE(fs::exists(seed0 / "eval.csv.tmp.77"));
  // Once the user file is gone --force replaces the run.
  fs::remove(run / "my-analysis.ipynb");
  ASSERT_EQ(Cli(ShortCt8("--method mask-ri --seed 0 --force", run)).status, 0);
  EXPECT_FALSE(fs::exists(seed0 / "mine.tmp.123"));  // inside the run's own folders
  // A run directory from before the marker existed is still recognised.
  fs::remove(run / ".neuromod-run");
  fs::remove(seed0 / "summary.json");
  EXPECT_EQ(Cli(ShortCt8("--method mask-ri --seed 0 --resume", run)).status, 0);
  fs::remove(run / ".neuromod-run");
  EXPECT_EQ(Cli(ShortCt8("--method mask-ri --seed 0 --force", run)).status, 0);
  fs::remove_all(dir);
}

TEST(CliHostileInput, CheckpointsOnlyLoadIntoTheirNetworkAndRun) {
  const fs::path dir = TempDir("hostile_ckpt");
  ASSERT_EQ(Cli(ShortCt8("--method mask-ri --seeds 2", dir)).status, 0);
  ExpectRefused(Cli(ShortCt8("--method mask-ri --seed 0 --eval-only "
                             "--set agent.ppo.hidden_sizes=[400,400,400]",
                             dir)),
                2, "hidden_sizes", "--eval-only with other hidden sizes");
  ExpectRefused(Cli(ShortCt8("--method mask-ri --seed 0 --eval-only --set label_dim=9", dir)), 2,
                "label_dim", "--eval-only with another label size");
  const fs::path s0 = dir / "mask-ri" / "seed0", s1 = dir / "mask-ri" / "seed1";
  fs::remove(s0 / "summary.json");
  ExpectRefused(Cli(ShortCt8("--method mask-ri --seed 0 --resume --allow-config-change "
                             "--set agent.ppo.hidden_sizes=[64]",
                             dir)),
                2, "hidden_sizes", "--resume --allow-config-change with other hidden sizes");
  // Finished runs keep the configuration they finished with.
  ExpectRefused(Cli(ShortCt8("--method mask-ri --seed 0 --resume --allow-config-change "
                             "--set agent.ppo.entropy_weight=0.2",
                             dir)),
                2, "mask-ri/seed1", "--allow-config-change over a finished run");
  // Seed 1's checkpoint in seed 0's folder, and mask-ri's in a mask-lc folder.
  fs::rename(s0 / "checkpoint", dir / "c0");
  fs::copy(s1 / "checkpoint", s0 / "checkpoint", fs::copy_options::recursive);
  ExpectRefused(Cli(ShortCt8("--method mask-ri --seed 0 --eval-only", dir)), 1, "'seed'",
                "--eval-only on another seed's checkpoint");
  ExpectRefused(Cli(ShortCt8("--method mask-ri --seed 0 --resume", dir)), 1, "'seed'",
                "--resume on another seed's checkpoint");
  fs::create_directories(dir / "mask-lc" / "seed0");
  fs::copy(dir / "c0", dir / "mask-lc" / "seed0" / "checkpoint", fs::copy_options::recursive);
  ExpectRefused(Cli(ShortCt8("--method mask-lc --seed 0 --eval-only", dir)), 1, "'method'",
                "--eval-only on another method's checkpoint");
  fs::remove_all(dir);
}

TEST(CliHostileInput, KindsWithoutEvalOnlyRefuseIt) {
  const fs::path out = TempDir("hostile_eval");
  for (const std::string experiment : {"penna-ct-d2", "penna-compare-ct-d2", "pearl-point-robot"}) {
    ExpectRefused(Cli("run " + experiment + " --eval-only --out " + out.string()), 2,
                  "--eval-only does not apply", experiment);
  }
  EXPECT_FALSE(fs::exists(out));
}

TEST(CliHostileInput, ValidationGapsExitTwo) {
  const fs::path dir = TempDir("hostile_values");
  fs::create_directories(dir);
  const fs::path out = dir / "out";
  std::ofstream(dir / "wrap.yaml")
      << "experiment: wrap\nkind: curriculum\nlabel_dim: 2\nsteps_per_task: 512\n"
         "tasks:\n  - {name: a, env: ctgraph, config: {goal: 0}, label: -4294967296}\n";
  ExpectRefused(Cli("run " + (dir / "wrap.yaml").string() + " --out " + out.string()), 2,
                "-4294967296", "label wrap");
  ExpectRefused(Cli("env ctgraph --info --set graph_shape=5"), 2, "graph_shape", "scalar section");
  ExpectRefused(Cli("run ct8 --set 'methods=[]' --out " + out.string()), 2, "methods",
                "no methods");
  ExpectRefused(Cli("run ct8 --set 'methods=[ppo, ppo]' --out " + out.string()), 2, "twice",
                "duplicate methods");
  ExpectRefused(Cli("run ct8 --set against=nosuch --out " + out.string()), 2, "against",
                "unknown against");
  for (const std::string flag : {"--seed", "--threads", "--out", "--seeds"}) {
    ExpectRefused(Cli("run ct8 --method ppo " + flag + " '' --out " + out.string()), 2, flag,
                  flag + " ''");
  }
  ExpectRefused(Cli("run metarl-nav2d --algo '' --out " + out.string()), 2, "--algo", "--algo ''");
  ExpectRefused(Cli("env ctgraph --info --seed ''"), 2, "--seed", "env --seed ''");
  ExpectRefused(Cli("bench env --seconds nan"), 2, "--seconds", "bench nan");
  ExpectRefused(Cli("bench env --env nosuch"), 2, "nosuch", "bench unknown env");
  std::ofstream(dir / "list.yaml") << "[1, 2]\n";
  ExpectRefused(Cli("env ctgraph --info --config " + (dir / "list.yaml").string()), 2, "mapping",
                "config list");
  EXPECT_FALSE(fs::exists(out));
  fs::remove_all(dir);
}

TEST(CliHostileInput, ReportRefusesRepeatedForeignAndUnknownInput) {
  // A folder given twice, a folder without runs, an --against without runs, a seed twice.
  const fs::path dir = TempDir("hostile_report");
  const fs::path run = dir / "run";
  ASSERT_EQ(Cli(ShortCt8("--method mask-ri --seed 0", run)).status, 0);
  ExpectRefused(Cli("report --no-plots " + run.string() + " " + run.string()), 2, "twice",
                "report D D");
  fs::create_directories(dir / "user");
  ExpectRefused(Cli("report --no-plots " + run.string() + " " + (dir / "user").string()), 2, "user",
                "report D USERDIR");
  ExpectRefused(Cli("report --no-plots --against nosuch " + run.string()), 2, "nosuch",
                "report --against nosuch");
  fs::copy(run, dir / "copy", fs::copy_options::recursive);
  ExpectRefused(Cli("report --no-plots " + run.string() + " " + (dir / "copy").string()), 2,
                "appears twice", "the same seed in two folders");
  EXPECT_EQ(Cli("report --no-plots " + run.string()).status, 0);
  fs::remove_all(dir);
}

}  // namespace cli_hostile_input_test
}  // namespace
