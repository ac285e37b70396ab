// The command line as a hostile user meets it: every bad input of the hardening issue gets a
// clear error and exit status 2 before anything is written; runtime failures exit 1 and say what
// was kept; --force never empties a folder neuromod did not make; --resume refuses a changed
// configuration; Ctrl-C checkpoints and the resumed run ends where an uninterrupted one does.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <thread>

#include "testing/cli.h"

namespace {
namespace cli_hardening_test {
namespace fs = std::filesystem;
using neuromod::testing::Cli;
using neuromod::testing::Json;
using neuromod::testing::ReadText;
using neuromod::testing::Result;
using neuromod::testing::TempDir;

// A short CT8 run command: 2 iterations of 512 steps per task, checkpoints every iteration.
std::string ShortCt8(const std::string& methods, const fs::path& out,
                     const std::string& extra = "") {
  return "run ct8 --method " + methods + " --seed 0 --steps-per-task 1024 --quiet --threads 1 " +
         "--set checkpoint_interval=1 --out " + out.string() + " " + extra;
}

void ExpectUsageErrorWritesNothing(const std::string& args, const std::string& fragment,
                                   const fs::path& out) {
  const Result r = Cli(args);
  EXPECT_EQ(r.status, 2) << args << "\n" << r.err;
  EXPECT_NE(r.err.find(fragment), std::string::npos) << args << "\n" << r.err;
  EXPECT_FALSE(fs::exists(out)) << args << " created " << out;
  EXPECT_EQ(r.err.find("internal check"), std::string::npos) << r.err;
}

TEST(CliHardening, BadValuesAreRefusedBeforeAnythingIsWritten) {
  const fs::path out = TempDir("hard_values");
  const std::string run = "run ct8 --method mask-blc --seed 0 --quiet --out " + out.string();
  ExpectUsageErrorWritesNothing(run + " --set agent.ppo.gamma=1.5", "agent.ppo.gamma", out);
  ExpectUsageErrorWritesNothing(run + " --set agent.ppo.hidden_sizes=[]", "hidden_sizes", out);
  ExpectUsageErrorWritesNothing(run + " --set agent.ppo.hidden_sizes=[0]", "hidden_sizes", out);
  ExpectUsageErrorWritesNothing(run + " --set agent.ppo.rollout_length=1e8", "rollout_length", out);
  ExpectUsageErrorWritesNothing(run + " --set agent.mask_type=bogus", "mask_type", out);
  ExpectUsageErrorWritesNothing(run + " --set agent.ppo.learning_rate=.inf", "finite", out);
  ExpectUsageErrorWritesNothing(run + " --set agent.ppo.learning_rate=.nan", "learning_rate", out);
  ExpectUsageErrorWritesNothing(run + " --set eval_episodes=4294967297", "eval_episodes", out);
  ExpectUsageErrorWritesNothing(run + " --set num_workers=4294967300", "num_workers", out);
  ExpectUsageErrorWritesNothing(run + " --set steps_per_task=1e400", "steps_per_task", out);
  ExpectUsageErrorWritesNothing(run + " --set analysis_task=100", "analysis_task", out);
  // Tasks must be whole numbers of iterations (4 workers × 128 steps = 512).
  ExpectUsageErrorWritesNothing(run + " --steps-per-task 1000", "multiple of 512", out);
  ExpectUsageErrorWritesNothing(
      "run ct8 --method mask-blc --seed 18446744073709551616 --out " + out.string(), "--seed", out);
  ExpectUsageErrorWritesNothing("run ct8 --method '' --out " + out.string(), "--method", out);
  ExpectUsageErrorWritesNothing("run ct8 --method mask-blc,mask-blc --out " + out.string(), "twice",
                                out);
  ExpectUsageErrorWritesNothing("run ct8 --iterations 5 --out " + out.string(), "--iterations",
                                out);
  ExpectUsageErrorWritesNothing("run ct8 --generations 5 --out " + out.string(), "--generations",
                                out);
  ExpectUsageErrorWritesNothing("run ct8 --seeds 0 --out " + out.string(), "--seeds", out);
}

TEST(CliHardening, MalformedConfigFilesAndEnvironmentInput) {
  const fs::path dir = TempDir("hard_files");
  fs::create_directories(dir);
  // A directory given as a config file.
  const Result as_dir = Cli("env ctgraph --info --config " + dir.string());
  EXPECT_EQ(as_dir.status, 2);
  EXPECT_NE(as_dir.err.find("directory"), std::string::npos) << as_dir.err;
  // Duplicate YAML keys.
  std::ofstream(dir / "dup.yaml") << "graph_shape:\n  depth: 2\n  depth: 3\n";
  const Result dup = Cli("env ctgraph --info --config " + (dir / "dup.yaml").string());
  EXPECT_EQ(dup.status, 2);
  EXPECT_NE(dup.err.find("duplicate key 'depth'"), std::string::npos) << dup.err;
  // Seeds never wrap.
  const Result negative = Cli("env ctgraph --info --seed -1");
  EXPECT_EQ(negative.status, 2);
  EXPECT_NE(negative.err.find("--seed"), std::string::npos) << negative.err;
  // Two tasks of one name would give two eval.csv columns of that name.
  std::ofstream(dir / "twins.yaml")
      << "experiment: twins\nkind: curriculum\nlabel_dim: 2\nsteps_per_task: 512\n"
         "tasks:\n  - {name: same, env: ctgraph, config: {goal: 0}, label: 0}\n"
         "  - {name: same, env: ctgraph, config: {goal: 1}, label: 1}\n";
  const fs::path out = dir / "out";
  const Result twins = Cli("run " + (dir / "twins.yaml").string() + " --out " + out.string());
  EXPECT_EQ(twins.status, 2);
  EXPECT_NE(twins.err.find("unique"), std::string::npos) << twins.err;
  EXPECT_FALSE(fs::exists(out));
  // Box actions are checked against their bounds on the command line.
  const Result outside = Cli("env nav2d --actions '0.05;0.5' --jsonl");
  EXPECT_EQ(outside.status, 2);
  EXPECT_NE(outside.err.find("element 1"), std::string::npos) << outside.err;
  const Result box = Cli("env nav2d --actions '0.1;0.05,[1]' --jsonl");
  EXPECT_EQ(box.status, 2) << box.out;
  const Result steps = Cli("env nav2d --actions '[[0.1,0.05],[0,-0.1]]' --jsonl");
  ASSERT_EQ(steps.status, 0) << steps.err;
  const auto lines = neuromod::testing::JsonLines(steps.out);
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[1]["action"].size(), 2u);
  fs::remove_all(dir);
}

TEST(CliHardening, ForceOnlyReplacesNeuromodRunDirectories) {
  const fs::path dir = TempDir("hard_force");
  fs::create_directories(dir / "sub");
  std::ofstream(dir / "precious.txt") << "keep me";
  std::ofstream(dir / "sub" / "thesis.tex") << "keep me too";
  const Result r = Cli(ShortCt8("ppo", dir, "--force"));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("holds no neuromod run"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::exists(dir / "precious.txt"));
  EXPECT_TRUE(fs::exists(dir / "sub" / "thesis.tex"));
  EXPECT_EQ(Cli(ShortCt8("ppo", dir, "--resume")).status, 2);  // not a run either
  fs::remove_all(dir);
}

TEST(CliHardening, RuntimeFailureExitsOneAndSaysWhatWasKept) {
  const fs::path out = TempDir("hard_nan");
  // A learning rate of 1e30 steps the parameters to infinity in the first update: no
  // checkpoint exists yet, and mask-ri (its own override keeps the default rate) finishes.
  const Result r =
      Cli(ShortCt8("ppo,mask-ri", out, "--set method_overrides.ppo.ppo.learning_rate=1e30"));
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_NE(r.err.find("run failed: ppo seed 0"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("no checkpoint was written"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("not finite"), std::string::npos) << r.err;
  // The report of the partly failed run says which run has no summary.
  EXPECT_NE(r.out.find("| mask-ri |"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("ppo/seed0 (failed"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(out / "ppo" / "seed0" / "status.json"));
  fs::remove_all(out);
}

TEST(CliHardening, ResumeRefusesAChangedConfiguration) {
  const fs::path out = TempDir("hard_resume_cfg");
  ASSERT_EQ(Cli(ShortCt8("mask-ri", out)).status, 0);
  const std::string before = ReadText(out / "experiment.yaml");
  const Result steps =
      Cli("run ct8 --method mask-ri --seed 0 --steps-per-task 2048 --quiet "
          "--set checkpoint_interval=1 --resume --out " +
          out.string());
  EXPECT_EQ(steps.status, 2);
  EXPECT_NE(steps.err.find("steps_per_task"), std::string::npos) << steps.err;
  // How often checkpoints are written is not part of the comparison (results do not depend on it).
  EXPECT_EQ(steps.err.find("checkpoint_interval"), std::string::npos) << steps.err;
  const Result set = Cli(ShortCt8("mask-ri", out, "--resume --set agent.ppo.entropy_weight=0.2"));
  EXPECT_EQ(set.status, 2);
  EXPECT_NE(set.err.find("entropy_weight"), std::string::npos) << set.err;
  EXPECT_EQ(ReadText(out / "experiment.yaml"), before);  // not rewritten
  EXPECT_EQ(Cli(ShortCt8("mask-ri", out, "--resume")).status, 0);
  EXPECT_EQ(Cli(ShortCt8("mask-ri", out, "--resume --set checkpoint_interval=3")).status, 0);
  // The run finished with the old value: a change would leave its summary describing another
  // configuration than experiment.yaml, so it is refused; an unfinished run continues with it.
  const std::string change = "--resume --allow-config-change --set agent.ppo.entropy_weight=0.2";
  const Result finished = Cli(ShortCt8("mask-ri", out, change));
  EXPECT_EQ(finished.status, 2);
  EXPECT_NE(finished.err.find("mask-ri/seed0"), std::string::npos) << finished.err;
  fs::remove(out / "mask-ri" / "seed0" / "summary.json");
  EXPECT_EQ(Cli(ShortCt8("mask-ri", out, change)).status, 0);
  fs::remove_all(out);
}

// Bit-for-bit files of a run, timing aside.
Json SummaryWithoutTiming(const fs::path& run) {
  Json s = Json::parse(ReadText(run / "summary.json"));
  s.erase("wall_seconds");
  s.erase("timing");
  return s;
}

TEST(CliHardening, CorruptCheckpointsAreNamedNotCrashedOn) {
  const fs::path out = TempDir("hard_corrupt");
  const fs::path run = out / "mask-blc" / "seed0";
  ASSERT_EQ(Cli(ShortCt8("mask-blc", out)).status, 0);
  fs::remove(run / "summary.json");
  // One flipped byte in the agent's parameters.
  const fs::path agent = run / "checkpoint" / "agent" / "agent.pt";
  const std::string original = ReadText(agent);
  std::string bytes = original;
  ASSERT_GT(bytes.size(), 2000u);
  bytes[bytes.size() / 2] ^= 0x10;
  std::ofstream(agent, std::ios::binary) << bytes;
  const Result flipped = Cli(ShortCt8("mask-blc", out, "--resume"));
  EXPECT_EQ(flipped.status, 1);
  EXPECT_NE(flipped.err.find("agent.pt"), std::string::npos) << flipped.err;
  EXPECT_NE(flipped.err.find("checksum"), std::string::npos) << flipped.err;
  std::ofstream(agent, std::ios::binary) << original;
  // Garbage instead of state.json.
  std::ofstream(run / "checkpoint" / "state.json") << "{not json";
  const Result garbage = Cli(ShortCt8("mask-blc", out, "--resume"));
  EXPECT_EQ(garbage.status, 1);
  EXPECT_NE(garbage.err.find("state.json"), std::string::npos) << garbage.err;
  EXPECT_EQ(garbage.err.find("Exception raised"), std::string::npos) << garbage.err;
  fs::remove_all(out);
}

TEST(CliHardening, ResumeAndEvalOnlyReproduceTheUninterruptedRun) {
  // The hardening issue's reproduction: a finished mask-blc run with its summary deleted is
  // resumed from its final checkpoint (after the last task boundary) and must report the same
  // figures; eval-only on the same checkpoint must reproduce the final evaluation.
  const fs::path a = TempDir("hard_straight");
  const fs::path r = TempDir("hard_resumed");
  ASSERT_EQ(Cli(ShortCt8("mask-blc", a)).status, 0);
  fs::copy(a, r, fs::copy_options::recursive);
  const fs::path run_a = a / "mask-blc" / "seed0", run_r = r / "mask-blc" / "seed0";
  fs::remove(run_r / "summary.json");
  std::ofstream(run_r / "eval.csv.neuromod-tmp.4242") << "left by a killed writer";
  const Result resumed = Cli(ShortCt8("mask-blc", r, "--resume"));
  ASSERT_EQ(resumed.status, 0) << resumed.err;
  EXPECT_FALSE(fs::exists(run_r / "eval.csv.neuromod-tmp.4242"));
  EXPECT_EQ(SummaryWithoutTiming(run_a), SummaryWithoutTiming(run_r));
  EXPECT_EQ(ReadText(run_a / "eval.csv"), ReadText(run_r / "eval.csv"));
  EXPECT_EQ(ReadText(run_a / "analysis.json"), ReadText(run_r / "analysis.json"));
  const Result eval = Cli(ShortCt8("mask-blc", r, "--eval-only"));
  ASSERT_EQ(eval.status, 0) << eval.err;
  const Json e = Json::parse(ReadText(run_r / "eval_only.json"));
  EXPECT_EQ(e["eval"], SummaryWithoutTiming(run_a)["final_eval"]);
  fs::remove_all(a);
  fs::remove_all(r);
}

TEST(CliHardening, CtrlCCheckpointsAndTheResumedRunEndsIdentically) {
  const fs::path a = TempDir("hard_sig_straight");
  const fs::path b = TempDir("hard_sig_stopped");
  const std::string args =
      "run ct8 --method mask-lc --seed 0 --steps-per-task 4096 --quiet "
      "--threads 1 --out ";
  ASSERT_EQ(Cli(args + a.string()).status, 0);
  // Start the same run and interrupt it once its first checkpoint exists.
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    const std::string out = b.string();
    ::execl(NEUROMOD_CLI_PATH, NEUROMOD_CLI_PATH, "run", "ct8", "--method", "mask-lc", "--seed",
            "0", "--steps-per-task", "4096", "--quiet", "--threads", "1", "--set",
            "checkpoint_interval=1", "--out", out.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  const fs::path state = b / "mask-lc" / "seed0" / "checkpoint" / "state.json";
  for (int i = 0; i < 600 && !fs::exists(state); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ::kill(child, SIGINT);
  int raw = 0;
  ::waitpid(child, &raw, 0);
  ASSERT_TRUE(WIFEXITED(raw));
  EXPECT_EQ(WEXITSTATUS(raw), 130);
  EXPECT_FALSE(fs::exists(b / "mask-lc" / "seed0" / "summary.json"));
  const Result resumed = Cli(args + b.string() + " --set checkpoint_interval=1 --resume");
  ASSERT_EQ(resumed.status, 0) << resumed.err;
  EXPECT_EQ(ReadText(a / "mask-lc" / "seed0" / "eval.csv"),
            ReadText(b / "mask-lc" / "seed0" / "eval.csv"));
  EXPECT_EQ(ReadText(a / "mask-lc" / "seed0" / "train.csv"),
            ReadText(b / "mask-lc" / "seed0" / "train.csv"));
  fs::remove_all(a);
  fs::remove_all(b);
}

}  // namespace cli_hardening_test
}  // namespace
