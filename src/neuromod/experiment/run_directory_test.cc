#include "neuromod/experiment/run_directory.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "neuromod/core/config_io.h"
#include "neuromod/core/error.h"

namespace neuromod::experiment {
namespace {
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
  std::ofstream(dir / "eval.csv") << "x";
  EXPECT_THROW(PrepareRunDirectory(dir.string(), ExistingDirectory::kRefuse), UsageError);
  PrepareRunDirectory(dir.string(), ExistingDirectory::kResume);
  EXPECT_TRUE(fs::exists(dir / "eval.csv"));
  PrepareRunDirectory(dir.string(), ExistingDirectory::kReplace);
  EXPECT_FALSE(fs::exists(dir / "eval.csv"));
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

TEST(RunDirectory, StaleTemporariesAreRemoved) {
  const fs::path dir = Fresh("c");
  fs::create_directories(dir / "m" / "seed0");
  std::ofstream(dir / "m" / "seed0" / "eval.csv.tmp.12345") << "x";
  std::ofstream(dir / "m" / "seed0" / "eval.csv") << "keep";
  std::ofstream(dir / "notes.tmp.txt") << "keep";
  EXPECT_EQ(RemoveStaleTemporaries(dir.string()), 1);
  EXPECT_TRUE(fs::exists(dir / "m" / "seed0" / "eval.csv"));
  EXPECT_TRUE(fs::exists(dir / "notes.tmp.txt"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace neuromod::experiment
