// PENN-A through the command line (thesis Ch. 3; docs/cli.md `neuromod run` / `report`): a
// short penna-ct-d2 run writes the contract's run directory and reports on it; a run stopped
// after some generations and resumed ends bit-identically to the uninterrupted one; bad input
// exits 2 before anything is written; a diverging autoencoder fails with exit 1 and says what
// was kept; `mpirun -np 2` through the CLI equals the single-process run; a short
// penna-compare-ct-d2 (Figs. 3.4/3.5) runs its five methods and reports them.
//
// A CLI start costs seconds (loading LibTorch) while the short runs themselves cost little, so
// the suite starts every invocation once, up front, on background threads (at most kParallel
// processes at a time; dependent invocations run in order within one chain), and the tests
// share the runs: the uninterrupted 2-seed run is both the contract check and the reference of
// the resume checks.
#include <gtest/gtest.h>

#include <cstdlib>
#include <functional>
#include <future>
#include <map>
#include <semaphore>
#include <sstream>
#include <string>
#include <vector>

#include "neuromod/evolution/communicator.h"
#include "testing/cli.h"

namespace {
namespace penna_cli_test {
namespace fs = std::filesystem;
using neuromod::testing::Json;
using neuromod::testing::ReadText;
using neuromod::testing::Result;
using neuromod::testing::TempDir;

constexpr int kParallel = 4;
std::counting_semaphore<kParallel>& Slots() {
  static std::counting_semaphore<kParallel> slots(kParallel);
  return slots;
}
// neuromod::testing::Cli holding one of the kParallel slots.
Result Cli(const std::string& args) {
  Slots().acquire();
  Result r = neuromod::testing::Cli(args);
  Slots().release();
  return r;
}
Result Shell(const std::string& command) {
  Slots().acquire();
  Result r;
  r.status = std::system(command.c_str());
  Slots().release();
  return r;
}

// 2 trials × 100 episodes, one AE epoch per generation; population 20 unless `population`.
std::string ShortRun(const fs::path& out, const std::string& extra = "",
                     const std::string& population = "20") {
  return "run penna-ct-d2 --population " + population +
         " --set trials=2 --set autoencoder.epochs=1 --quiet --out " + out.string() + " " + extra;
}

// generations.csv without the timing columns (the last five).
std::string CsvWithoutTiming(const fs::path& csv) {
  std::istringstream in(ReadText(csv));
  std::string line, out;
  while (std::getline(in, line)) {
    size_t cut = line.size();
    for (int k = 0; k < 5; ++k) cut = line.rfind(',', cut - 1);
    out += line.substr(0, cut) + "\n";
  }
  return out;
}

Json SummaryWithoutTiming(const fs::path& run) {
  Json s = Json::parse(ReadText(run / "summary.json"));
  for (const char* k :
       {"wall_seconds", "timing", "time_split", "episodes_per_second", "generations_per_second"}) {
    s.erase(k);
  }
  return s;
}

struct BadCase {
  std::string options, fragment;
};
const std::vector<BadCase>& BadCases() {
  static const std::vector<BadCase> cases = {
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
  };
  return cases;
}

// The short comparison: every method for seconds, 2 seeds.
std::string CompareRun(const fs::path& out, const std::string& extra = "") {
  return "run penna-compare-ct-d2 --quiet --seeds 2 --threads 1 --out " + out.string() +
         " --set penna.generations=2 --set penna.population=20 --set penna.trials=2"
         " --set penna.autoencoder.epochs=1 --set maml.iterations=2 --set cavia.iterations=2"
         " --set maml.meta_batch=4 --set cavia.meta_batch=4 --set maml.batch=10"
         " --set cavia.batch=10 --set eval_every=1 --set eval_trials=2 --set rl2.episodes=3000"
         " --set rl2.streams=4 --set rl2.rollout_steps=64 --set rl2.log_every=500 " +
         extra;
}

// Every invocation of the suite, started once.
struct Runs {
  fs::path whole = TempDir("penna_whole"), halves = TempDir("penna_straight"),
           stopped = TempDir("penna_stopped"), nan = TempDir("penna_nan"),
           one = TempDir("penna_one"), two = TempDir("penna_two"),
           compare = TempDir("penna_compare"), missing = TempDir("penna_missing");
  std::vector<fs::path> bad;
  // The uninterrupted run (2 seeds, 4 generations, 1 thread), its report, and resuming it.
  std::shared_future<std::vector<Result>> whole_chain;
  // Two invocations of 2 generations each.
  std::shared_future<std::vector<Result>> halves_chain;
  // Stopped after 1 generation, resumed, refused on a changed config, resumed to the end.
  std::shared_future<std::vector<Result>> stopped_chain;
  bool stopped_had_summary = true, stopped_had_checkpoint = false;  // after the first stop
  std::vector<std::shared_future<Result>> bad_runs;
  std::shared_future<Result> missing_report;
  std::shared_future<Result> nan_run;
  std::shared_future<std::vector<Result>> mpi_chain;
  // The comparison, its report, a bad comparison config, and --resume of the finished run.
  std::shared_future<std::vector<Result>> compare_chain;

  template <class F>
  static auto Start(F f) {
    return std::async(std::launch::async, std::move(f)).share();
  }

  Runs() {
    whole_chain = Start([this] {
      std::vector<Result> r;
      r.push_back(Cli(ShortRun(whole, "--generations 4 --seeds 2 --threads 1")));
      fs::remove_all(whole / "plots");
      fs::remove(whole / "report.md");
      r.push_back(Cli("report " + whole.string()));
      r.push_back(Cli(ShortRun(whole, "--generations 4 --seeds 2 --threads 1 --resume")));
      return r;
    });
    halves_chain = Start([this] {
      const std::string options = "--generations 4 --threads 2 --set stop_after_generations=2";
      std::vector<Result> r;
      r.push_back(Cli(ShortRun(halves, options)));
      r.push_back(Cli(ShortRun(halves, options + " --resume")));
      return r;
    });
    stopped_chain = Start([this] {
      const std::string options = "--generations 4 --threads 2";
      std::vector<Result> r;
      r.push_back(Cli(ShortRun(stopped, options + " --set stop_after_generations=1")));
      stopped_had_summary = fs::exists(stopped / "penna" / "seed0" / "summary.json");
      stopped_had_checkpoint =
          fs::exists(stopped / "penna" / "seed0" / "checkpoint" / "state.json");
      r.push_back(Cli(ShortRun(stopped, options + " --set stop_after_generations=1 --resume")));
      r.push_back(Cli(ShortRun(stopped, options + " --resume")));  // changed config: refused
      r.push_back(Cli(ShortRun(stopped, options + " --set stop_after_generations=0 --resume "
                                                  "--allow-config-change")));
      return r;
    });
    for (size_t i = 0; i < BadCases().size(); ++i) {
      bad.push_back(TempDir("penna_bad" + std::to_string(i)));
      const BadCase& c = BadCases()[i];
      // Short settings, so that a case wrongly accepted costs seconds, not a full run.
      const std::string args =
          "run penna-ct-d2 --quiet --set trials=1 --set autoencoder.epochs=1 --out " +
          bad.back().string() + " " + c.options +
          (c.options.find("--generations") == std::string::npos ? " --generations 1" : "");
      bad_runs.push_back(Start([args] { return Cli(args); }));
    }
    missing_report = Start([this] { return Cli("report " + missing.string()); });
    nan_run = Start([this] {
      return Cli(ShortRun(nan, "--generations 3 --set autoencoder.learning_rate=1e30"));
    });
    if (neuromod::evolution::MpiAvailable() &&
        std::system("command -v mpirun > /dev/null 2>&1") == 0) {
      mpi_chain = Start([this] {
        // 23 individuals: unequal blocks of 11 and 12.
        const std::string options = "--generations 3 --threads 1";
        std::vector<Result> r;
        r.push_back(Cli(ShortRun(one, options, "23")));
        r.push_back(Shell(
            "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 mpirun --oversubscribe "
            "--bind-to none -np 2 " +
            std::string(NEUROMOD_CLI_PATH) + " " + ShortRun(two, options, "23") + " > " +
            two.string() + ".log 2>&1"));
        return r;
      });
    }
    compare_chain = Start([this] {
      std::vector<Result> r;
      r.push_back(Cli(CompareRun(compare)));
      fs::remove_all(compare / "plots");
      fs::remove(compare / "report.md");
      r.push_back(Cli("report " + compare.string()));
      const fs::path bad_compare = compare.string() + "_bad";
      r.push_back(Cli(CompareRun(bad_compare, "--set adapt_every=7")));
      r.push_back(Cli(CompareRun(compare, "--resume")));
      return r;
    });
  }

  ~Runs() {
    for (const fs::path& p : {whole, halves, stopped, nan, one, two, compare, missing}) {
      fs::remove_all(p);
    }
    fs::remove(two.string() + ".log");
    fs::remove_all(compare.string() + "_bad");
    for (const auto& p : bad) fs::remove_all(p);
  }
};

class PennaCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { runs_ = new Runs(); }
  static void TearDownTestSuite() {
    // Every chain must end before its directories go.
    runs_->whole_chain.wait();
    runs_->halves_chain.wait();
    runs_->stopped_chain.wait();
    for (auto& f : runs_->bad_runs) f.wait();
    runs_->missing_report.wait();
    runs_->nan_run.wait();
    if (runs_->mpi_chain.valid()) runs_->mpi_chain.wait();
    runs_->compare_chain.wait();
    delete runs_;
    runs_ = nullptr;
  }
  static Runs* runs_;
};
Runs* PennaCli::runs_ = nullptr;

TEST_F(PennaCli, ShortRunWritesTheContractsRunDirectoryAndReports) {
  const fs::path out = runs_->whole;
  const std::vector<Result>& chain = runs_->whole_chain.get();
  const Result& r = chain[0];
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
    const Json s = Json::parse(ReadText(run / "summary.json"));
    EXPECT_EQ(s["experiment"], "penna-ct-d2");
    EXPECT_EQ(s["method"], "penna");
    EXPECT_EQ(s["seed"], seed);
    EXPECT_EQ(s["evolution_seed"], 1001 + seed);
    ASSERT_EQ(s["best_fitness"].size(), 4u);
    ASSERT_EQ(s["mean_fitness"].size(), 4u);
    // 4 leaves, 100 episodes, one switch: 100 − 3/2 − 4/2 (docs/penna.md).
    EXPECT_DOUBLE_EQ(s["optimal_fitness"].get<double>(), 96.5);
    EXPECT_DOUBLE_EQ(s["target_fitness"].get<double>(), 0.9 * 96.5);
    EXPECT_EQ(s["episodes"], 4 * 20 * 2 * 100);  // generations × population × trials × episodes
    EXPECT_GE(s["env_steps"].get<int64_t>(), 2 * s["episodes"].get<int64_t>());  // ≥ 2 per episode
    EXPECT_GT(s["wall_seconds"].get<double>(), 0.0);
    // generations.csv agrees with the summary, and the ranks of its statistics are sane.
    std::istringstream csv(ReadText(run / "generations.csv"));
    std::string line;
    std::getline(csv, line);
    EXPECT_EQ(line.rfind("generation,best_fitness,mean_fitness,median_fitness,worst_fitness", 0),
              0u);
    int64_t steps = 0;
    for (int g = 0; g < 4; ++g) {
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
      EXPECT_EQ(std::isnan(v[7]), g == 3);  // the AE trains after every generation but the last
      steps += static_cast<int64_t>(v[9]);
    }
    EXPECT_EQ(steps, s["env_steps"].get<int64_t>());
    const Json best = Json::parse(ReadText(run / "best_genome.json"));
    EXPECT_EQ(best["generation"], 3);
    EXPECT_EQ(best["fitness"], s["best_fitness"][3]);
    EXPECT_EQ(best["genome"]["num_inputs"], 16);
  }
  // neuromod report on it (plots and report.md of the run removed first).
  const Result& report = chain[1];
  ASSERT_EQ(report.status, 0) << report.err;
  EXPECT_NE(report.out.find("Seeds that reached it"), std::string::npos) << report.out;
  EXPECT_NE(report.out.find("| penna |"), std::string::npos) << report.out;
  EXPECT_NE(report.out.find("96.50"), std::string::npos) << report.out;  // optimal, both seeds
  EXPECT_NE(report.out.find("Network analysis"), std::string::npos) << report.out;
  EXPECT_TRUE(fs::exists(out / "report.md"));
  for (const char* p :
       {"fitness_per_generation.png", "fitness_vs_episodes.png", "neuron_activation_per_step.png",
        "evolved_network.png", "reward_per_episode_trials.png"}) {
    EXPECT_GT(fs::file_size(out / "plots" / p), 1000u) << p;
  }
  // The goal-switching record is the re-evaluation's: its rewards average to the fitness the
  // analysis reports, over its 32 trials × 100 episodes.
  EXPECT_NE(report.out.find("Goal switching"), std::string::npos) << report.out;
  EXPECT_NE(report.out.find("| task | segments | goal found |"), std::string::npos);
  {
    std::istringstream in(ReadText(out / "plots" / "behaviour.csv"));
    std::string line;
    std::getline(in, line);
    EXPECT_EQ(line, "trial,episode,goal,reward,final_state");
    double total = 0.0;
    int rows = 0;
    while (std::getline(in, line)) {
      std::vector<std::string> f;
      std::stringstream fields(line);
      for (std::string x; std::getline(fields, x, ',');) f.push_back(x);
      ASSERT_EQ(f.size(), 5u) << line;
      EXPECT_NE(f[4], "home") << line;  // the state the episode ended from, not the return home
      total += std::stod(f[3]);
      ++rows;
    }
    EXPECT_EQ(rows, 32 * 100);
    const auto at = report.out.find("trials: fitness ");
    ASSERT_NE(at, std::string::npos) << report.out;
    EXPECT_NEAR(std::stod(report.out.substr(at + 16)), total / 32, 1e-3);  // printed to 6 digits
  }
  // tools/penna_genome_stats.py reads the checkpoint's genome file (evolution/genome_io.h): its
  // count of standard and modulatory neurons in the last generation's best genome is
  // best_genome.json's.
  {
    const fs::path run = out / "penna" / "seed0";
    const Result stats = neuromod::testing::RunCommand(
        "python3 " + std::string(NEUROMOD_SOURCE_DIR) + "/tools/penna_genome_stats.py " +
        run.string() + " --every 1");
    ASSERT_EQ(stats.status, 0) << stats.out << stats.err;
    const std::string& text = stats.out;
    const Json genome = Json::parse(ReadText(run / "best_genome.json"))["genome"];
    const auto& types = genome["types"];
    int standard = 0, modulatory = 0;
    for (size_t i = genome["num_inputs"].get<size_t>() + 1; i < types.size(); ++i) {
      (types[i] == "modulatory" ? modulatory : standard) += 1;
    }
    const std::string row =
        "| 3 | " + std::to_string(standard) + " | " + std::to_string(modulatory) + " | ";
    EXPECT_NE(text.find(row), std::string::npos) << row << "\n" << text;
  }
  // One input row per observation id (CT-graph depth 2: 5 images × 3 leaf variants).
  {
    std::istringstream in(ReadText(out / "plots" / "network_inputs.csv"));
    std::string line;
    int rows = -1;
    while (std::getline(in, line)) ++rows;
    EXPECT_EQ(rows, 15);
  }
  // A finished run resumes to itself.
  EXPECT_EQ(chain[2].status, 0) << chain[2].err;
}

TEST_F(PennaCli, StoppedAndResumedRunEqualsTheUninterruptedOne) {
  // Two invocations of 2 generations each (the same options: no config change).
  const std::vector<Result>& halves = runs_->halves_chain.get();
  EXPECT_EQ(halves[0].status, 130) << halves[0].err;
  ASSERT_EQ(halves[1].status, 0) << halves[1].err;
  // The uninterrupted run used 1 thread, the stopped ones 2 (results do not depend on threads).
  ASSERT_EQ(runs_->whole_chain.get()[0].status, 0);
  const fs::path run_a = runs_->halves / "penna" / "seed0";
  const fs::path run_b = runs_->stopped / "penna" / "seed0";
  const fs::path run_c = runs_->whole / "penna" / "seed0";
  // Stopped after 1 generation, resumed twice.
  const std::vector<Result>& stopped = runs_->stopped_chain.get();
  EXPECT_EQ(stopped[0].status, 130) << stopped[0].err;
  EXPECT_NE(stopped[0].err.find("checkpoint kept"), std::string::npos) << stopped[0].err;
  EXPECT_FALSE(runs_->stopped_had_summary);
  EXPECT_TRUE(runs_->stopped_had_checkpoint);
  EXPECT_EQ(stopped[1].status, 130) << stopped[1].err;
  // A changed configuration is refused on resume.
  EXPECT_EQ(stopped[2].status, 2) << stopped[2].err;
  ASSERT_EQ(stopped[3].status, 0) << stopped[3].err;
  for (const fs::path& run : {run_a, run_b}) {
    EXPECT_EQ(CsvWithoutTiming(run / "generations.csv"),
              CsvWithoutTiming(run_c / "generations.csv"));
    EXPECT_EQ(SummaryWithoutTiming(run), SummaryWithoutTiming(run_c));
    EXPECT_EQ(ReadText(run / "best_genome.json"), ReadText(run_c / "best_genome.json"));
    EXPECT_EQ(ReadText(run / "checkpoint" / "population.bin"),
              ReadText(run_c / "checkpoint" / "population.bin"));
    EXPECT_EQ(ReadText(run / "checkpoint" / "autoencoder.pt").size(),
              ReadText(run_c / "checkpoint" / "autoencoder.pt").size());
  }
}

TEST_F(PennaCli, BadInputExitsTwoBeforeAnythingIsWritten) {
  for (size_t i = 0; i < BadCases().size(); ++i) {
    const BadCase& c = BadCases()[i];
    const Result& r = runs_->bad_runs[i].get();
    EXPECT_EQ(r.status, 2) << c.options << "\n" << r.err;
    EXPECT_NE(r.err.find(c.fragment), std::string::npos) << c.options << "\n" << r.err;
    EXPECT_FALSE(fs::exists(runs_->bad[i])) << c.options;
  }
  EXPECT_EQ(runs_->missing_report.get().status, 2);
}

TEST_F(PennaCli, DivergingAutoencoderFailsWithExitOneAndSaysWhatWasKept) {
  const fs::path out = runs_->nan;
  const Result& r = runs_->nan_run.get();
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_NE(r.err.find("not finite"), std::string::npos) << r.err;
  const Json status = Json::parse(ReadText(out / "penna" / "seed0" / "status.json"));
  EXPECT_EQ(status["status"], "failed");
  EXPECT_NE(status["message"].get<std::string>().find("checkpoint"), std::string::npos);
  EXPECT_FALSE(fs::exists(out / "penna" / "seed0" / "summary.json"));
}

TEST_F(PennaCli, TwoMpiRanksThroughTheCliEqualOneProcess) {
  if (!neuromod::evolution::MpiAvailable()) GTEST_SKIP() << "built without MPI";
  if (!runs_->mpi_chain.valid()) GTEST_SKIP() << "no mpirun";
  const std::vector<Result>& r = runs_->mpi_chain.get();
  ASSERT_EQ(r[0].status, 0) << r[0].err;
  ASSERT_EQ(r[1].status, 0) << ReadText(runs_->two.string() + ".log");
  const fs::path a = runs_->one / "penna" / "seed0", b = runs_->two / "penna" / "seed0";
  EXPECT_EQ(CsvWithoutTiming(a / "generations.csv"), CsvWithoutTiming(b / "generations.csv"));
  EXPECT_EQ(SummaryWithoutTiming(a), SummaryWithoutTiming(b));
  EXPECT_EQ(ReadText(a / "checkpoint" / "population.bin"),
            ReadText(b / "checkpoint" / "population.bin"));
}

TEST_F(PennaCli, ShortComparisonRunsEveryMethodAndReports) {
  const std::vector<Result>& r = runs_->compare_chain.get();
  ASSERT_EQ(r[0].status, 0) << r[0].err;
  const fs::path out = runs_->compare;
  for (const char* method : {"penna", "maml", "cavia", "rl2", "rl2-extra"}) {
    for (int seed : {0, 1}) {
      const fs::path run = out / method / ("seed" + std::to_string(seed));
      const Json s = Json::parse(ReadText(run / "compare.json"));
      EXPECT_EQ(s["method"], method);
      EXPECT_EQ(s["seed"], seed);
      EXPECT_DOUBLE_EQ(s["optimal_trial_reward"].get<double>(), 96.5);  // as PENN-A's optimum
      EXPECT_GT(s["env_steps"].get<int64_t>(), 0);
      // curve.csv: increasing episode counts; trial rewards within [−40, 100] (crash −0.4 at
      // worst in each of 100 episodes; at most one reward per episode).
      std::istringstream csv(ReadText(run / "curve.csv"));
      std::string line;
      std::getline(csv, line);
      EXPECT_EQ(line, "episodes,trial_reward,seconds");
      int64_t previous = 0, points = 0;
      while (std::getline(csv, line)) {
        std::istringstream cells(line);
        std::string e, reward;
        std::getline(cells, e, ',');
        std::getline(cells, reward, ',');
        EXPECT_GT(std::stoll(e), previous) << run;
        previous = std::stoll(e);
        EXPECT_GE(std::stod(reward), -40.0 - 1e-9) << run;
        EXPECT_LE(std::stod(reward), 100.0) << run;
        ++points;
      }
      EXPECT_GE(points, 2) << run;
      EXPECT_EQ(previous, s["training_episodes"].get<int64_t>());
    }
  }
  // MAML/CAVIA: 2 iterations of 4 tasks × 10 trajectories, pre and post update.
  EXPECT_EQ(Json::parse(ReadText(out / "maml" / "seed0" / "compare.json"))["training_episodes"],
            160);
  // The report (its plots and report.md removed first) names every method and the optimum.
  ASSERT_EQ(r[1].status, 0) << r[1].err;
  for (const char* label :
       {"| PENN-A |", "| MAML |", "| CAVIA |", "| RL2 |", "| RL2 + extra input |", "0.9650"}) {
    EXPECT_NE(r[1].out.find(label), std::string::npos) << label << "\n" << r[1].out;
  }
  EXPECT_GT(fs::file_size(out / "plots" / "compare_reward_per_episode.png"), 1000u);
  // A block length that does not divide the trial: exit 2, nothing written.
  EXPECT_EQ(r[2].status, 2) << r[2].err;
  EXPECT_NE(r[2].err.find("adapt_every"), std::string::npos) << r[2].err;
  EXPECT_FALSE(fs::exists(out.string() + "_bad"));
  // --resume keeps the finished method runs.
  EXPECT_EQ(r[3].status, 0) << r[3].err;
}

}  // namespace penna_cli_test
}  // namespace
