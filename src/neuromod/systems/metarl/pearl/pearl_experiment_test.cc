// The "pearl" experiment kind: the built-in experiments resolve to Table 4.3's settings, bad
// configs are ConfigErrors naming the key, a run resumed from a checkpoint ends byte-identical to
// an uninterrupted one (spn and npn), a NaN stops the run with the last good checkpoint kept,
// and the report compares the policies.
#include "neuromod/systems/metarl/pearl/pearl_experiment.h"

#include <gtest/gtest.h>
#include <torch/cuda.h>

#include <algorithm>
#include <atomic>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "neuromod/core/config_io.h"
#include "neuromod/core/error.h"
#include "neuromod/env/registry.h"
#include "neuromod/nn/libtorch.h"
#include "neuromod/systems/metarl/pearl/pearl_run.h"

namespace neuromod::metarl {
namespace {
namespace pearl_experiment_test {
namespace fs = std::filesystem;

Json Builtin(const std::string& name) {
  Json tree =
      LoadYamlFile(std::string(NEUROMOD_SOURCE_DIR) + "/configs/experiments/" + name + ".yaml");
  return tree;
}

std::string Slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A point-robot experiment small enough for a unit test (seconds).
PearlExperimentOptions Tiny(int64_t iterations) {
  Json tree = Builtin("pearl-point-robot");
  tree["iterations"] = iterations;
  tree["meta_test_trajectories"] = 3;
  tree["pearl"] = {{"num_train_tasks", 3},
                   {"num_eval_tasks", 2},
                   {"net_size", 16},
                   {"encoder_size", 16},
                   {"nm_size", 4},
                   {"meta_batch", 2},
                   {"batch_size", 8},
                   {"embedding_batch_size", 8},
                   {"embedding_mini_batch_size", 8},
                   {"num_initial_steps", 20},
                   {"num_tasks_sample", 1},
                   {"num_steps_prior", 20},
                   {"num_extra_rl_steps_posterior", 20},
                   {"num_train_steps_per_itr", 3},
                   {"num_steps_per_eval", 40},
                   {"max_path_length", 20}};
  Json resolved = ResolvePearlExperiment(tree);
  resolved.erase("resolved_methods");
  return PearlExperimentSchema().Parse(resolved);
}

TEST(PearlExperiment, BuiltinsResolveToTable43) {
  struct Expect {
    const char* name;
    int64_t train, test, initial, prior, extra, nm;
  };
  for (const Expect& e : {Expect{"pearl-point-robot", 40, 40, 1000, 400, 600, 4},
                          Expect{"pearl-cheetah-dir", 2, 2, 2000, 1000, 1000, 32},
                          Expect{"pearl-cheetah-vel", 100, 30, 2000, 400, 600, 32}}) {
    const Json tree = Builtin(e.name);
    if (tree["preset"] != "point-robot" &&
        !env::EnvironmentRegistry::Global().Contains("cheetah-dir")) {
      continue;  // built without MuJoCo
    }
    const Json r = ResolvePearlExperiment(tree);
    EXPECT_EQ(r["iterations"], 500) << e.name;
    EXPECT_EQ(r["methods"], Json::array({"spn", "npn"}));
    const Json& npn = r["resolved_methods"]["npn"];
    EXPECT_EQ(npn["policy"], "npn");
    EXPECT_EQ(npn["num_iterations"], 500);
    EXPECT_EQ(npn["num_train_tasks"], e.train) << e.name;
    EXPECT_EQ(npn["num_eval_tasks"], e.test) << e.name;
    EXPECT_EQ(npn["num_initial_steps"], e.initial) << e.name;
    EXPECT_EQ(npn["num_steps_prior"], e.prior) << e.name;
    EXPECT_EQ(npn["num_steps_posterior"], 0) << e.name;
    EXPECT_EQ(npn["num_extra_rl_steps_posterior"], e.extra) << e.name;
    EXPECT_EQ(npn["reward_scale"], 5.0) << e.name;
    EXPECT_EQ(npn["latent_size"], 5) << e.name;
    EXPECT_EQ(npn["net_size"], 300) << e.name;
    EXPECT_EQ(npn["encoder_size"], 200) << e.name;
    EXPECT_EQ(npn["nm_size"], e.nm) << e.name;
    EXPECT_EQ(r["resolved_methods"]["spn"]["policy"], "spn");
    EXPECT_FALSE(r["pearl"].contains("policy"));
  }
}

void ExpectConfigError(Json tree, const std::string& needle) {
  try {
    ResolvePearlExperiment(tree);
    ADD_FAILURE() << "no error; expected one naming " << needle;
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(PearlExperiment, BadConfigsNameTheKey) {
  Json t = Builtin("pearl-point-robot");
  t["methods"] = Json::array({"spn", "nm"});
  ExpectConfigError(t, "methods");
  t = Builtin("pearl-point-robot");
  t["pearl"] = {{"policy", "npn"}};
  ExpectConfigError(t, "pearl.policy");
  t = Builtin("pearl-point-robot");
  t["pearl"] = {{"num_iterations", 3}};
  ExpectConfigError(t, "iterations");
  t = Builtin("pearl-point-robot");
  t["pearl"] = {{"batch_size", 0}};
  ExpectConfigError(t, "pearl.batch_size");
  t = Builtin("pearl-point-robot");
  t["preset"] = "humanoid-dir";
  ExpectConfigError(t, "preset");
  t = Builtin("pearl-point-robot");
  t["iterations"] = 0;
  ExpectConfigError(t, "iterations");
  t = Builtin("pearl-point-robot");
  t["pearl"] = {{"device", "gpu"}};
  ExpectConfigError(t, "pearl.device");
  if (!torch::cuda::is_available()) {  // a CPU LibTorch (this project's Debian build) refuses cuda
    t = Builtin("pearl-point-robot");
    t["pearl"] = {{"device", "cuda"}};
    ExpectConfigError(t, "pearl.device': 'cuda'");
  }
  if (env::EnvironmentRegistry::Global().Contains("cheetah-dir")) {
    t = Builtin("pearl-cheetah-dir");
    t["pearl"] = {{"env_config", {{"task_set", "pearl"}, {"frame_skip", -1}}}};
    ExpectConfigError(t, "frame_skip");
    t = Builtin("pearl-cheetah-vel");
    t["pearl"] = {{"env_config", {{"task_set", "pearl-v2"}}}};
    ExpectConfigError(t, "task_set");
  }
}

struct Files {
  std::string train, eval, meta_test, posterior;
  Json summary;
};

Files RunTo(const fs::path& dir, const PearlExperimentOptions& x, const std::string& policy,
            int64_t stop_after, int threads = 1) {
  PearlRunSpec spec;
  spec.threads = threads;
  spec.experiment = &x;
  spec.policy = policy;
  spec.seed = 4;
  spec.dir = dir.string();
  spec.stop_after_iterations = stop_after;
  PearlRunOutcome outcome = ExecutePearlRun(spec);
  if (stop_after > 0) {
    EXPECT_EQ(outcome.status, experiment::RunStatus::kFailed);  // the test hook's "kill"
    const Json state = Json::parse(Slurp(dir / "checkpoint" / "state.json"));
    EXPECT_EQ(state["iteration"], stop_after);
    // The resumed process runs only the remaining iterations (it continues, not restarts).
    std::atomic<int64_t> iterations{0};
    spec.iterations_done = &iterations;
    spec.resume = true;
    spec.stop_after_iterations = 0;
    outcome = ExecutePearlRun(spec);
    EXPECT_EQ(iterations.load(), x.iterations - stop_after);
  }
  EXPECT_EQ(outcome.status, experiment::RunStatus::kCompleted) << outcome.message;
  Files f{Slurp(dir / "train.csv"), Slurp(dir / "eval.csv"), Slurp(dir / "meta_test.csv"),
          Slurp(dir / "posterior.csv"), Json::parse(Slurp(dir / "summary.json"))};
  return f;
}

TEST(PearlRun, ResumedRunIsByteIdenticalToAnUninterruptedOne) {
  const PearlExperimentOptions x = Tiny(3);
  for (const std::string policy : {"spn", "npn"}) {
    const fs::path root = fs::temp_directory_path() / ("pearl_resume_" + policy);
    fs::remove_all(root);
    const Files straight = RunTo(root / "straight", x, policy, 0);
    const Files resumed = RunTo(root / "resumed", x, policy, 1);
    EXPECT_EQ(straight.train, resumed.train) << policy;
    EXPECT_EQ(straight.eval, resumed.eval) << policy;
    EXPECT_EQ(straight.meta_test, resumed.meta_test) << policy;
    EXPECT_EQ(straight.posterior, resumed.posterior) << policy;
    EXPECT_EQ(straight.summary["final_test_return"], resumed.summary["final_test_return"]);
    EXPECT_EQ(straight.summary["meta_test"], resumed.summary["meta_test"]);
    EXPECT_EQ(straight.summary["env_steps"], resumed.summary["env_steps"]);
    // 3 iterations: 4 train rows (header + 3), an eval row per iteration, 2 test tasks × 3
    // trajectories in the meta-test.
    EXPECT_EQ(std::count(straight.train.begin(), straight.train.end(), '\n'), 4);
    EXPECT_EQ(std::count(straight.eval.begin(), straight.eval.end(), '\n'), 4);
    EXPECT_EQ(std::count(straight.meta_test.begin(), straight.meta_test.end(), '\n'), 7);
    EXPECT_EQ(straight.summary["meta_test"].size(), 3u);
    EXPECT_EQ(straight.summary["method"], policy);
    EXPECT_TRUE(fs::exists(root / "straight" / "checkpoint" / "MANIFEST.json"));
    // timing.csv: wall and thread-CPU seconds per iteration; training takes CPU time.
    std::istringstream timing(Slurp(root / "straight" / "timing.csv"));
    std::string header, row;
    std::getline(timing, header);
    EXPECT_EQ(header,
              "iteration,seconds_sample,seconds_train,seconds_eval,cpu_seconds_sample,"
              "cpu_seconds_train");
    while (std::getline(timing, row)) {
      EXPECT_GT(std::stod(row.substr(row.rfind(',') + 1)), 0.0) << row;
    }
    fs::remove_all(root);
  }
}

TEST(PearlRun, TwoComputeThreadsGiveTheSameBitsAsOne) {
  // The fast engine's networks side by side (pearl/fast/pearl_step.h): every output the same.
  const PearlExperimentOptions x = Tiny(2);
  for (const std::string policy : {"spn", "npn"}) {
    const fs::path root = fs::temp_directory_path() / ("pearl_threads_" + policy);
    fs::remove_all(root);
    const Files one = RunTo(root / "one", x, policy, 0, 1);
    const Files two = RunTo(root / "two", x, policy, 0, 2);
    EXPECT_EQ(one.train, two.train) << policy;
    EXPECT_EQ(one.eval, two.eval) << policy;
    EXPECT_EQ(one.meta_test, two.meta_test) << policy;
    EXPECT_EQ(one.posterior, two.posterior) << policy;
    fs::remove_all(root);
  }
}

TEST(PearlRun, NaNStopsTheRunKeepingTheLastGoodCheckpoint) {
  const PearlExperimentOptions x = Tiny(3);
  const fs::path dir = fs::temp_directory_path() / "pearl_nan";
  fs::remove_all(dir);
  PearlRunSpec spec;
  spec.experiment = &x;
  spec.policy = "npn";
  spec.dir = dir.string();
  spec.poison_after_iterations = 2;
  const PearlRunOutcome outcome = ExecutePearlRun(spec);
  EXPECT_EQ(outcome.status, experiment::RunStatus::kFailed);
  EXPECT_NE(outcome.message.find("NaN"), std::string::npos) << outcome.message;
  EXPECT_NE(outcome.message.find("after iteration 1"), std::string::npos) << outcome.message;
  const Json state = Json::parse(Slurp(dir / "checkpoint" / "state.json"));
  EXPECT_EQ(state["iteration"], 1);
  EXPECT_FALSE(fs::exists(dir / "summary.json"));
  fs::remove_all(dir);
}

}  // namespace pearl_experiment_test
}  // namespace
}  // namespace neuromod::metarl
