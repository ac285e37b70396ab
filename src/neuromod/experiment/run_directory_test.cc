#include "neuromod/experiment/run_directory.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "neuromod/core/config_io.h"
#include "neuromod/core/error.h"
#include "neuromod/experiment/experiment.h"

namespace neuromod::experiment {
namespace {
namespace run_directory_test {
namespace fs = std::filesystem;

fs::path Fresh(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("neuromod_rundir_" + name);
  fs::remove_all(p);
  return p;
}

TEST(RunDirectory, RefusesResumesAndReplacesOnlyRunDirectories) {
  const fs::path dir = Fresh("a");
  PrepareRunDirectory(dir.string(), ExistingDirectory::kRefuse);  // new: created and marked
  EXPECT_TRUE(IsRunDirectory(dir.string()));
  fs::create_directories(dir / "ppo" / "seed0");
  std::ofstream(dir / "ppo" / "seed0" / "eval.csv") << "x";
  EXPECT_THROW(PrepareRunDirectory(dir.string(), ExistingDirectory::kRefuse), UsageError);
  PrepareRunDirectory(dir.string(), ExistingDirectory::kResume);
  EXPECT_TRUE(fs::exists(dir / "ppo" / "seed0" / "eval.csv"));
  PrepareRunDirectory(dir.string(), ExistingDirectory::kReplace);
  EXPECT_FALSE(fs::exists(dir / "ppo"));
  EXPECT_TRUE(IsRunDirectory(dir.string()));
  // A folder of someone else's files is never emptied, nor resumed in.
  const fs::path other = Fresh("b");
  fs::create_directories(other / "sub");
  std::ofstream(other / "sub" / "thesis.tex") << "precious";
  EXPECT_THROW(PrepareRunDirectory(other.string(), ExistingDirectory::kReplace), UsageError);
  EXPECT_THROW(PrepareRunDirectory(other.string(), ExistingDirectory::kResume), UsageError);
  EXPECT_TRUE(fs::exists(other / "sub" / "thesis.tex"));
  fs::remove_all(dir);
  fs::remove_all(other);
}

TEST(RunDirectory, ConfigDifferencesNameEveryChangedKey) {
  const Json a = ParseYaml("x: 1\nagent: {ppo: {gamma: 0.99, lr: 1}}\nlist: [1, 2]\nm: [a]\n");
  const Json b = ParseYaml("x: 1.0\nagent: {ppo: {gamma: 0.9, eps: 1}}\nlist: [1, 3]\nm: [b]\n");
  EXPECT_EQ(ConfigDifferences(a, b, {"m"}),
            (std::vector<std::string>{"agent.ppo.eps", "agent.ppo.gamma", "agent.ppo.lr", "list"}));
  EXPECT_TRUE(ConfigDifferences(a, a).empty());
}

TEST(RunDirectory, OnlyNeuromodsOwnTemporariesAreRemoved) {
  const fs::path dir = Fresh("c");
  fs::create_directories(dir / "m" / "seed0" / "checkpoint");
  std::ofstream(dir / "m" / "seed0" / "eval.csv.neuromod-tmp.12345") << "x";
  std::ofstream(dir / "m" / "seed0" / "checkpoint" / "state.json.neuromod-tmp.7") << "x";
  std::ofstream(dir / "m" / "seed0" / "eval.csv") << "keep";
  std::ofstream(dir / "m" / "seed0" / "notes.tmp.1") << "a user's";
  std::ofstream(dir / "m" / "seed0" / "eval.csv.tmp.99") << "a user's, or an old version's";
  std::ofstream(dir / "notes.tmp.txt") << "keep";
  EXPECT_EQ(RemoveStaleTemporaries(dir.string()), 2);
  EXPECT_TRUE(fs::exists(dir / "m" / "seed0" / "eval.csv"));
  EXPECT_TRUE(fs::exists(dir / "m" / "seed0" / "notes.tmp.1"));
  EXPECT_TRUE(fs::exists(dir / "m" / "seed0" / "eval.csv.tmp.99"));
  EXPECT_TRUE(fs::exists(dir / "notes.tmp.txt"));
  fs::remove_all(dir);
}

TEST(RunDirectory, AUsersExperimentYamlDoesNotMakeARunDirectory) {
  const fs::path dir = Fresh("d");
  fs::create_directories(dir);
  std::ofstream(dir / "experiment.yaml") << "kind: curriculum\nmethods: [ppo]\n";
  std::ofstream(dir / "draft.md") << "precious";
  EXPECT_FALSE(IsRunDirectory(dir.string()));
  EXPECT_THROW(PrepareRunDirectory(dir.string(), ExistingDirectory::kReplace), UsageError);
  EXPECT_TRUE(fs::exists(dir / "draft.md"));
  // Only the config: still not a run (no <method>/seed<k>/ output).
  fs::remove(dir / "draft.md");
  EXPECT_FALSE(IsRunDirectory(dir.string()));
  // A run from before the marker: experiment.yaml, a method folder of seeds, report and plots.
  fs::create_directories(dir / "ppo" / "seed0");
  fs::create_directories(dir / "plots");
  std::ofstream(dir / "report.md") << "table";
  EXPECT_TRUE(IsRunDirectory(dir.string()));
  // ... but not with a stranger beside it, nor when the method folder holds other things.
  std::ofstream(dir / "ppo" / "thesis.tex") << "precious";
  EXPECT_FALSE(IsRunDirectory(dir.string()));
  fs::remove(dir / "ppo" / "thesis.tex");
  PrepareRunDirectory(dir.string(), ExistingDirectory::kReplace);
  EXPECT_FALSE(fs::exists(dir / "ppo"));
  EXPECT_TRUE(fs::exists(dir / kRunMarker));
  fs::remove_all(dir);
}

TEST(RunDirectory, ForceRefusesWhileForeignEntriesSitBesideARun) {
  const fs::path dir = Fresh("e");
  PrepareRunDirectory(dir.string(), ExistingDirectory::kRefuse);
  fs::create_directories(dir / "ppo" / "seed0");
  std::ofstream(dir / "ppo" / "seed0" / "eval.csv") << "x";
  std::ofstream(dir / "experiment.yaml") << "kind: curriculum\nmethods: [ppo]\n";
  std::ofstream(dir / "my notes.txt") << "precious";
  fs::create_directories(dir / "data");
  try {
    PrepareRunDirectory(dir.string(), ExistingDirectory::kReplace);
    ADD_FAILURE() << "replaced";
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("data, my notes.txt"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(fs::exists(dir / "ppo" / "seed0" / "eval.csv"));
  EXPECT_TRUE(fs::exists(dir / "my notes.txt"));
  fs::remove_all(dir / "data");
  fs::remove(dir / "my notes.txt");
  PrepareRunDirectory(dir.string(), ExistingDirectory::kReplace);
  EXPECT_FALSE(fs::exists(dir / "ppo"));
  fs::remove_all(dir);
}

TEST(RunDirectory, NetworkKeyChangesMatchPatternsAndSections) {
  const std::vector<std::string> patterns = {"label_dim", "resolved_methods.*.ppo.hidden_sizes"};
  EXPECT_EQ(
      NetworkKeyChanges({"resolved_methods.ppo.ppo.hidden_sizes", "resolved_methods.ppo.ppo.gamma",
                         "label_dim", "eval_episodes", "resolved_methods.ppo"},
                        patterns),
      (std::vector<std::string>{"resolved_methods.ppo.ppo.hidden_sizes", "label_dim",
                                "resolved_methods.ppo"}));
  EXPECT_TRUE(NetworkKeyChanges({"steps_per_task"}, patterns).empty());
}

TEST(RunDirectory, ConfigRootOfReadsTheRunFlowsKey) {
  EXPECT_EQ(ConfigRootOf(Json{{"_config_root", "/opt/configs"}, {"seed", 1}}), "/opt/configs");
  EXPECT_EQ(ConfigRootOf(Json{{"seed", 1}}), ".");
  EXPECT_EQ(ConfigRootOf(Json()), ".");
  EXPECT_EQ(ConfigRootOf(Json::array({1, 2})), ".");
}

}  // namespace run_directory_test
}  // namespace
}  // namespace neuromod::experiment
