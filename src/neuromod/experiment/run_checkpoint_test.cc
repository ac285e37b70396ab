#include "neuromod/experiment/run_checkpoint.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "neuromod/core/error.h"
#include "neuromod/core/files.h"

namespace neuromod::experiment {
namespace {
namespace run_checkpoint_test {
namespace fs = std::filesystem;

fs::path Fresh(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("neuromod_ckpt_" + name);
  fs::remove_all(p);
  return p;
}

void Payload(const std::string& dir, const std::string& text) {
  WriteFileAtomic(dir + "/model/weights.bin", text);
}

TEST(RunCheckpoint, SaveLoadAndSwapKeepOneCompleteCheckpoint) {
  const fs::path dir = Fresh("swap");
  RunCheckpoint c(dir.string());
  EXPECT_FALSE(c.Load().has_value());
  c.Save({{"generation", 1}}, [](const std::string& d) { Payload(d, "one"); });
  c.Save({{"generation", 2}}, [](const std::string& d) { Payload(d, "two"); });
  auto s = c.Load();
  ASSERT_TRUE(s.has_value());
  EXPECT_EQ(s->state["generation"], 2);
  EXPECT_EQ(ReadFile(s->dir + "/model/weights.bin"), "two");
  EXPECT_FALSE(fs::exists(dir / "checkpoint.old"));
  // A crash between the two renames leaves checkpoint.old only: it is found and verified.
  fs::rename(dir / "checkpoint", dir / "checkpoint.old");
  s = c.Load();
  ASSERT_TRUE(s.has_value());
  EXPECT_EQ(s->state["generation"], 2);
  fs::remove_all(dir);
}

TEST(RunCheckpoint, CorruptionIsNamed) {
  const fs::path dir = Fresh("corrupt");
  RunCheckpoint c(dir.string());
  c.Save({{"k", 1}}, [](const std::string& d) { Payload(d, "abcdef"); });
  const fs::path weights = dir / "checkpoint" / "model" / "weights.bin";
  std::ofstream(weights) << "abcdeF";  // same size, one flipped byte
  try {
    c.Load();
    FAIL();
  } catch (const RuntimeFailure& e) {
    EXPECT_NE(std::string(e.what()).find("weights.bin"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("checksum"), std::string::npos) << e.what();
  }
  fs::remove(weights);
  EXPECT_THROW(c.Load(), RuntimeFailure);  // missing file
  fs::remove(dir / "checkpoint" / "MANIFEST.json");
  try {
    c.Load();
    FAIL();
  } catch (const RuntimeFailure& e) {
    EXPECT_NE(std::string(e.what()).find("MANIFEST"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

TEST(StateReader, ChecksTypesAndRangesNamingFileAndKey) {
  const Json state = {{"n", 5}, {"x", 0.5}, {"b", true}, {"v", {1, 2}}, {"s", {"a"}}};
  const StateReader r(state, "/x/state.json");
  EXPECT_EQ(r.Int("n", 0, 9), 5);
  EXPECT_EQ(r.Number("x", 0, 1), 0.5);
  EXPECT_TRUE(r.Bool("b"));
  EXPECT_EQ(r.Numbers("v", 2), (std::vector<double>{1, 2}));
  EXPECT_EQ(r.Strings("s"), (std::vector<std::string>{"a"}));
  auto message = [&](auto&& f) {
    try {
      f();
    } catch (const RuntimeFailure& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(message([&] { r.Int("n", 0, 4); }).find("/x/state.json: key 'n' = 5 is outside"),
            std::string::npos);
  EXPECT_NE(message([&] { r.Int("missing", 0, 4); }).find("'missing' is missing"),
            std::string::npos);
  EXPECT_NE(message([&] { r.Bool("n"); }).find("not a boolean"), std::string::npos);
  EXPECT_NE(message([&] { r.Numbers("v", 3); }).find("has 2 entries; expected 3"),
            std::string::npos);
}

}  // namespace run_checkpoint_test
}  // namespace
}  // namespace neuromod::experiment
