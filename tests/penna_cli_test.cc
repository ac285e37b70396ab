// PENN-A through the command line (thesis Ch. 3; CONTRACT.md `neuromod run` / `report`): a
// short penna-ct-d2 run writes the contract's run directory and reports on it; a run stopped
// after some generations and resumed ends bit-identically to the uninterrupted one; bad input
// exits 2 before anything is written; a diverging autoencoder fails with exit 1 and says what
// was kept; `mpirun -np 2` through the CLI equals the single-process run.
#include <gtest/gtest.h>

#include <cstdlib>

#include "neuromod/evolution/communicator.h"
#include "testing/cli.h"

namespace {
namespace fs = std::filesystem;
using neuromod::testing::Cli;
using neuromod::testing::Json;
using neuromod::testing::Result;
using neuromod::testing::TempDir;

std::string Read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// 2 trials × 100 episodes, one AE epoch per generation; population 20 unless `population`.
std::string ShortRun(const fs::path& out, const std::string& extra = "",
                     const std::string& population = "20") {
  return "run penna-ct-d2 --population " + population +
         " --set trials=2 --set autoencoder.epochs=1 --quiet --out " + out.string() + " " + extra;
}

// generations.csv without the timing columns (the last five).
std::string CsvWithoutTiming(const fs::path& csv) {
  std::istringstream in(Read(csv));
  std::string line, out;
  while (std::getline(in, line)) {
    size_t cut = line.size();
    for (int k = 0; k < 5; ++k) cut = line.rfind(',', cut - 1);
    out += line.substr(0, cut) + "\n";
  }
  return out;
}

Json SummaryWithoutTiming(const fs::path& run) {
  Json s = Json::parse(Read(run / "summary.json"));
  for (const char* k :
       {"wall_seconds", "timing", "time_split", "episodes_per_second", "generations_per_second"}) {
    s.erase(k);
  }
  return s;
}

TEST(PennaCli, ShortRunWritesTheContractsRunDirectoryAndReports) {
  const fs::path out = TempDir("penna_e2e");
  const Result r = Cli(ShortRun(out, "--generations 2 --seeds 2 --threads 2"));
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("| penna |"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(out / "experiment.yaml"));
  for (int seed : {0, 1}) {
    const fs::path run = out / "penna" / ("seed" + std::to_string(seed));
    for (const char* f : {"config.yaml", "generations.csv", "summary.json", "best_genome.json",
                          "checkpoint/state.json", "checkpoint/population.bin",
                          "checkpoint/autoencoder.pt", "checkpoint/MANIFEST.json"}) {
      EXPECT_TRUE(fs::exists(run / f)) << run / f;
    }
    const Json s = Json::parse(Read(run / "summary.json"));
    EXPECT_EQ(s["experiment"], "penna-ct-d2");
    EXPECT_EQ(s["method"], "penna");
    EXPECT_EQ(s["seed"], seed);
    EXPECT_EQ(s["evolution_seed"], 1001 + seed);
    ASSERT_EQ(s["best_fitness"].size(), 2u);
    ASSERT_EQ(s["mean_fitness"].size(), 2u);
    // 4 leaves, 100 episodes, one switch: 100 − 3/2 − 4/2 (docs/penna.md).
    EXPECT_DOUBLE_EQ(s["optimal_fitness"].get<double>(), 96.5);
    EXPECT_DOUBLE_EQ(s["target_fitness"].get<double>(), 0.9 * 96.5);
    EXPECT_EQ(s["episodes"], 2 * 20 * 2 * 100);  // generations × population × trials × episodes
    EXPECT_GE(s["env_steps"].get<int64_t>(), 2 * s["episodes"].get<int64_t>());  // ≥ 2 per episode
    EXPECT_GT(s["wall_seconds"].get<double>(), 0.0);
    // generations.csv agrees with the summary, and the ranks of its statistics are sane.
    std::istringstream csv(Read(run / "generations.csv"));
    std::string line;
    std::getline(csv, line);
    EXPECT_EQ(line.rfind("generation,best_fitness,mean_fitness,median_fitness,worst_fitness", 0),
              0u);
    int64_t steps = 0;
    for (int g = 0; g < 2; ++g) {
      ASSERT_TRUE(std::getline(csv, line));
      std::vector<double> v;
      std::istringstream cells(line);
      for (std::string c; std::getline(cells, c, ',');)
        v.push_back(c == "nan" ? NAN : std::stod(c));
      ASSERT_EQ(v.size(), 15u);
      EXPECT_EQ(v[0], g);
      EXPECT_EQ(v[1], s["best_fitness"][g].get<double>());
      EXPECT_EQ(v[2], s["mean_fitness"][g].get<double>());
      EXPECT_LE(v[4], v[3]);  // worst ≤ median ≤ best
      EXPECT_LE(v[3], v[1]);
      EXPECT_EQ(std::isnan(v[7]), g == 1);  // the AE trains after every generation but the last
      steps += static_cast<int64_t>(v[9]);
    }
    EXPECT_EQ(steps, s["env_steps"].get<int64_t>());
    const Json best = Json::parse(Read(run / "best_genome.json"));
    EXPECT_EQ(best["generation"], 1);
    EXPECT_EQ(best["fitness"], s["best_fitness"][1]);
    EXPECT_EQ(best["genome"]["num_inputs"], 16);
  }
  // neuromod report on it.
  fs::remove_all(out / "plots");
  fs::remove(out / "report.md");
  const Result report = Cli("report " + out.string());
  ASSERT_EQ(report.status, 0) << report.err;
  EXPECT_NE(report.out.find("Seeds that reached it"), std::string::npos) << report.out;
  EXPECT_NE(report.out.find("| penna |"), std::string::npos) << report.out;
  EXPECT_NE(report.out.find("96.50"), std::string::npos) << report.out;  // optimal, both seeds
  EXPECT_NE(report.out.find("Network analysis"), std::string::npos) << report.out;
  EXPECT_TRUE(fs::exists(out / "report.md"));
  for (const char* p : {"fitness_per_generation.png", "fitness_vs_episodes.png",
                        "neuron_activation_per_step.png", "evolved_network.png"}) {
    EXPECT_GT(fs::file_size(out / "plots" / p), 1000u) << p;
  }
  fs::remove_all(out);
}

TEST(PennaCli, StoppedAndResumedRunEqualsTheUninterruptedOne) {
  const fs::path a = TempDir("penna_straight");
  const fs::path b = TempDir("penna_stopped");
  // Two invocations of 2 generations each (the same options: no config change).
  const std::string halves = "--generations 4 --threads 2 --set stop_after_generations=2";
  EXPECT_EQ(Cli(ShortRun(a, halves)).status, 130);
  ASSERT_EQ(Cli(ShortRun(a, halves + " --resume")).status, 0);
  const fs::path run_a = a / "penna" / "seed0";
  const fs::path run_b = b / "penna" / "seed0";
  // The same run in one invocation with 1 thread (results do not depend on threads).
  const fs::path c = TempDir("penna_whole");
  ASSERT_EQ(Cli(ShortRun(c, "--generations 4 --threads 1")).status, 0);
  const fs::path run_c = c / "penna" / "seed0";
  // Stopped after 1 generation, resumed twice.
  const Result stopped =
      Cli(ShortRun(b, "--generations 4 --threads 2 --set stop_after_generations=1"));
  EXPECT_EQ(stopped.status, 130) << stopped.err;
  EXPECT_NE(stopped.err.find("checkpoint kept"), std::string::npos) << stopped.err;
  EXPECT_FALSE(fs::exists(run_b / "summary.json"));
  EXPECT_TRUE(fs::exists(run_b / "checkpoint" / "state.json"));
  EXPECT_EQ(Cli(ShortRun(b, "--generations 4 --threads 2 --set stop_after_generations=1 --resume"))
                .status,
            130);
  // A changed configuration is refused on resume.
  EXPECT_EQ(Cli(ShortRun(b, "--generations 4 --threads 2 --resume")).status, 2);
  const Result resumed =
      Cli(ShortRun(b,
                   "--generations 4 --threads 2 --set stop_after_generations=0 --resume "
                   "--allow-config-change"));
  ASSERT_EQ(resumed.status, 0) << resumed.err;
  for (const fs::path& run : {run_a, run_b}) {
    EXPECT_EQ(CsvWithoutTiming(run / "generations.csv"),
              CsvWithoutTiming(run_c / "generations.csv"));
    EXPECT_EQ(SummaryWithoutTiming(run), SummaryWithoutTiming(run_c));
    EXPECT_EQ(Read(run / "best_genome.json"), Read(run_c / "best_genome.json"));
    EXPECT_EQ(Read(run / "checkpoint" / "population.bin"),
              Read(run_c / "checkpoint" / "population.bin"));
    EXPECT_EQ(Read(run / "checkpoint" / "autoencoder.pt").size(),
              Read(run_c / "checkpoint" / "autoencoder.pt").size());
  }
  // A finished run resumes to itself.
  EXPECT_EQ(Cli(ShortRun(c, "--generations 4 --threads 1 --resume")).status, 0);
  fs::remove_all(a);
  fs::remove_all(b);
  fs::remove_all(c);
}

TEST(PennaCli, BadInputExitsTwoBeforeAnythingIsWritten) {
  const fs::path out = TempDir("penna_bad");
  struct Case {
    std::string options, fragment;
  };
  for (const Case& c : std::vector<Case>{
           {"--population 4", "population"},  // below a tournament segment of 5
           {"--generations -1", "--generations"},
           {"--generations 0", "--generations"},
           {"--set generations=-3", "generations"},
           {"--set bogus=1", "bogus"},
           {"--set ga.topology.bogus=1", "bogus"},
           {"--set autoencoder.kind=conv", "conv"},  // 12×12 grey CT-graph images
           {"--set env_config=ctgraph/none.yaml", "env_config"},
           {"--set episodes=2", "episodes"},  // the switch range would start before episode 0
           {"--set tasks=5 --set switch_rule=segments", "tasks"},
           {"--set tasks=3", "tasks"},  // the CT-graph rule has one switch
           {"--set noise=-1", "noise"},
           {"--set methods=[ppo]", "methods"},
           {"--steps-per-task 512", "--steps-per-task"},
       }) {
    // Short settings, so that a case wrongly accepted costs seconds, not a full run.
    const Result r =
        Cli("run penna-ct-d2 --quiet --set trials=1 --set autoencoder.epochs=1 --out " +
            out.string() + " " + c.options +
            (c.options.find("--generations") == std::string::npos ? " --generations 1" : ""));
    EXPECT_EQ(r.status, 2) << c.options << "\n" << r.err;
    EXPECT_NE(r.err.find(c.fragment), std::string::npos) << c.options << "\n" << r.err;
    EXPECT_FALSE(fs::exists(out)) << c.options;
    fs::remove_all(out);
  }
  const Result report = Cli("report " + out.string());
  EXPECT_EQ(report.status, 2);
}

TEST(PennaCli, DivergingAutoencoderFailsWithExitOneAndSaysWhatWasKept) {
  const fs::path out = TempDir("penna_nan");
  const Result r = Cli(ShortRun(out, "--generations 3 --set autoencoder.learning_rate=1e30"));
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_NE(r.err.find("not finite"), std::string::npos) << r.err;
  const Json status = Json::parse(Read(out / "penna" / "seed0" / "status.json"));
  EXPECT_EQ(status["status"], "failed");
  EXPECT_NE(status["message"].get<std::string>().find("checkpoint"), std::string::npos);
  EXPECT_FALSE(fs::exists(out / "penna" / "seed0" / "summary.json"));
  fs::remove_all(out);
}

TEST(PennaCli, TwoMpiRanksThroughTheCliEqualOneProcess) {
  if (!neuromod::evolution::MpiAvailable()) GTEST_SKIP() << "built without MPI";
  if (std::system("command -v mpirun > /dev/null 2>&1") != 0) GTEST_SKIP() << "no mpirun";
  const fs::path one = TempDir("penna_one");
  const fs::path two = TempDir("penna_two");
  // 23 individuals: unequal blocks of 11 and 12.
  const std::string options = "--generations 3 --threads 1";
  ASSERT_EQ(Cli(ShortRun(one, options, "23")).status, 0);
  const std::string command =
      "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 mpirun --oversubscribe "
      "--bind-to none -np 2 " +
      std::string(NEUROMOD_CLI_PATH) + " " + ShortRun(two, options, "23") + " > " + two.string() +
      ".log 2>&1";
  ASSERT_EQ(std::system(command.c_str()), 0) << Read(two.string() + ".log");
  const fs::path a = one / "penna" / "seed0", b = two / "penna" / "seed0";
  EXPECT_EQ(CsvWithoutTiming(a / "generations.csv"), CsvWithoutTiming(b / "generations.csv"));
  EXPECT_EQ(SummaryWithoutTiming(a), SummaryWithoutTiming(b));
  EXPECT_EQ(Read(a / "checkpoint" / "population.bin"), Read(b / "checkpoint" / "population.bin"));
  fs::remove_all(one);
  fs::remove_all(two);
  fs::remove(two.string() + ".log");
}

}  // namespace
