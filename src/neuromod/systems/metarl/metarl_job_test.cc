// One meta-RL run into its directory: the files the contract names, and a run killed between
// checkpoints and resumed ending bit-identical to an uninterrupted one.
#include "neuromod/systems/metarl/metarl_job.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "neuromod/core/config_io.h"
#include "neuromod/core/files.h"
#include "neuromod/systems/metarl/run_files.h"
#include "testing/metarl_fixtures.h"

namespace neuromod::metarl {
namespace {
namespace metarl_job_test {
namespace fs = std::filesystem;

// The shared small configuration, with a smaller CKA analysis.
MetaRlConfig SmallCtConfig() {
  MetaRlConfig c = testing::SmallCtMetaRlConfig();
  c.analysis.trajectories = 2;
  return c;
}

std::string TempDir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("metarl_job_test_" + name);
  fs::remove_all(dir);
  return dir.string();
}

// train.csv without its timing columns (the last seven: sampling_s .. iteration_s).
std::string TrainCsvWithoutTimings(const std::string& path) {
  std::istringstream in(ReadFile(path));
  std::ostringstream out;
  std::string line;
  while (std::getline(in, line)) {
    for (int k = 0; k < 7; ++k) line = line.substr(0, line.rfind(','));
    out << line << '\n';
  }
  return out.str();
}

MetaRlJobSpec Spec(const MetaRlConfig& config, const std::string& dir) {
  MetaRlJobSpec spec;
  spec.experiment = "test";
  spec.config = &config;
  spec.policy = PolicyKind::kNpn;
  spec.seed = 3;
  spec.dir = dir;
  return spec;
}

TEST(MetaRlJob, KilledAndResumedRunEqualsTheUninterruptedOne) {
  const MetaRlConfig config = SmallCtConfig();
  const std::string a = TempDir("a"), b = TempDir("b");
  const MetaRlJobOutcome full = RunMetaRlJob(Spec(config, a));
  ASSERT_EQ(full.status, experiment::RunStatus::kCompleted) << full.message;
  for (const char* f : {"config.yaml", "train.csv", "meta_test.csv", "summary.json",
                        "analysis.json", "checkpoint/state.json", "checkpoint/theta.bin"}) {
    EXPECT_TRUE(fs::exists(fs::path(a) / f)) << f;
  }
  const Json summary = full.summary;
  EXPECT_EQ(summary["method"], "npn");
  EXPECT_EQ(summary["seed"], 3);
  ASSERT_EQ(summary["meta_test"].size(), 5u);  // updates 0..4
  EXPECT_EQ(summary["meta_test"][4]["update"], 4);
  EXPECT_GT(summary["num_parameters"].get<int64_t>(), 0);
  EXPECT_GT(summary["env_steps"].get<int64_t>(), 0);
  // meta_test.csv: tests after iterations 0, 2, 4, then final and best, 5 rows each.
  const std::string meta_test = ReadFile(a + "/meta_test.csv");
  EXPECT_EQ(std::count(meta_test.begin(), meta_test.end(), '\n'), 1 + 5 * 5);
  EXPECT_NE(meta_test.find("\n6,final,4,"), std::string::npos) << meta_test;

  // Killed after iteration 4 (the last checkpoint is after iteration 3), then resumed.
  MetaRlJobSpec killed = Spec(config, b);
  killed.stop_after_iterations = 4;
  EXPECT_EQ(RunMetaRlJob(killed).status, experiment::RunStatus::kInterrupted);
  EXPECT_FALSE(fs::exists(b + "/summary.json"));
  MetaRlJobSpec resumed = Spec(config, b);
  resumed.resume = true;
  const MetaRlJobOutcome rest = RunMetaRlJob(resumed);
  ASSERT_EQ(rest.status, experiment::RunStatus::kCompleted) << rest.message;
  EXPECT_EQ(ReadFile(b + "/meta_test.csv"), meta_test);
  EXPECT_EQ(TrainCsvWithoutTimings(b + "/train.csv"), TrainCsvWithoutTimings(a + "/train.csv"));
  EXPECT_EQ(ReadFile(b + "/checkpoint/theta.bin"), ReadFile(a + "/checkpoint/theta.bin"));
  EXPECT_EQ(ReadFile(b + "/analysis.json"), ReadFile(a + "/analysis.json"));
  EXPECT_EQ(rest.summary["meta_test"], summary["meta_test"]);
  EXPECT_EQ(rest.summary["meta_test_best"], summary["meta_test_best"]);
  EXPECT_EQ(rest.summary["env_steps"], summary["env_steps"]);

  // Resuming a finished run changes nothing; eval-only repeats the final meta-test.
  EXPECT_EQ(RunMetaRlJob(resumed).status, experiment::RunStatus::kCompleted);
  EXPECT_EQ(ReadFile(b + "/meta_test.csv"), meta_test);
  MetaRlJobSpec eval = Spec(config, b);
  eval.eval_only = true;
  const MetaRlJobOutcome evaluated = RunMetaRlJob(eval);
  ASSERT_EQ(evaluated.status, experiment::RunStatus::kCompleted) << evaluated.message;
  EXPECT_EQ(evaluated.summary["meta_test"], summary["meta_test"]);
  fs::remove_all(a);
  fs::remove_all(b);
}

TEST(MetaRlJob, ACheckpointOfAnotherPolicyIsRefusedByName) {
  const MetaRlConfig config = SmallCtConfig();
  const std::string dir = TempDir("other");
  MetaRlJobSpec spn = Spec(config, dir);
  spn.policy = PolicyKind::kSpn;
  spn.stop_after_iterations = 4;
  RunMetaRlJob(spn);
  MetaRlJobSpec npn = Spec(config, dir);
  npn.resume = true;
  try {
    RunMetaRlJob(npn);
    ADD_FAILURE() << "no error";
  } catch (const RuntimeFailure& e) {
    EXPECT_NE(std::string(e.what()).find("policy"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

TEST(MetaRlJob, ACheckpointWithANonFiniteParameterIsRefusedByFile) {
  const std::string dir = TempDir("nan");
  fs::create_directories(dir);
  const std::string path = dir + "/theta.bin";
  std::vector<float> theta = {0.5f, -1.0f, std::numeric_limits<float>::infinity()};
  WriteFileAtomic(
      path, std::string(reinterpret_cast<const char*>(theta.data()), theta.size() * sizeof(float)));
  try {
    ReadParameters(path, 3);
    ADD_FAILURE() << "no error";
  } catch (const RuntimeFailure& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("non-finite parameter (index 2)"), std::string::npos)
        << e.what();
  }
  theta[2] = 2.0f;
  WriteFileAtomic(
      path, std::string(reinterpret_cast<const char*>(theta.data()), theta.size() * sizeof(float)));
  EXPECT_EQ(ReadParameters(path, 3), theta);
  fs::remove_all(dir);
}

}  // namespace metarl_job_test
}  // namespace
}  // namespace neuromod::metarl
