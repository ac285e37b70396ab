// Hostile input for the checkpoint readers (run_checkpoint.h, core/json_file.h): truncated,
// mutated, deeply nested and type-confused state.json and MANIFEST.json, payload files replaced
// by directories, devices or paths outside the checkpoint. Load either returns a snapshot or
// throws RuntimeFailure naming the file — never crashes, hangs or lets another exception out.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <random>

#include "neuromod/core/checksum.h"
#include "neuromod/core/error.h"
#include "neuromod/core/files.h"
#include "neuromod/core/json_file.h"
#include "neuromod/experiment/run_checkpoint.h"

namespace neuromod::experiment {
namespace {
namespace run_checkpoint_fuzz_test {
namespace fs = std::filesystem;

std::string ReadAll(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

void WriteAll(const fs::path& p, const std::string& text) {
  std::ofstream(p, std::ios::binary | std::ios::trunc) << text;
}

class CheckpointFuzz : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / "neuromod_ckpt_fuzz";
    fs::remove_all(dir_);
    RunCheckpoint(dir_.string())
        .Save({{"method", "ppo"}, {"seed", 3}, {"rows", {{{"t", 1}, {"r", 0.5}}}}},
              [](const std::string& d) { WriteFileAtomic(d + "/agent/agent.pt", "weights"); });
    ckpt_ = dir_ / "checkpoint";
    state_ = ReadAll(ckpt_ / "state.json");
    manifest_ = ReadAll(ckpt_ / "MANIFEST.json");
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Writes `text` as state.json with a manifest entry that matches it, so the JSON reader itself
  // (not the checksum) meets the text.
  void WriteState(const std::string& text) {
    WriteAll(ckpt_ / "state.json", text);
    Json m = Json::parse(manifest_);
    m["files"]["state.json"] = {{"size", text.size()},
                                {"sha256", Sha256OfFile((ckpt_ / "state.json").string())}};
    WriteAll(ckpt_ / "MANIFEST.json", m.dump());
  }

  // "" if Load succeeded, else the RuntimeFailure's text; anything else fails the test.
  std::string LoadProblem() {
    try {
      RunCheckpoint(dir_.string()).Load();
    } catch (const RuntimeFailure& e) {
      return e.what();
    } catch (const std::exception& e) {
      ADD_FAILURE() << "not a RuntimeFailure: " << e.what();
      return e.what();
    }
    return "";
  }

  fs::path dir_, ckpt_;
  std::string state_, manifest_;
};

TEST_F(CheckpointFuzz, TruncatedAndMutatedStateIsNamed) {
  ASSERT_EQ(LoadProblem(), "");
  std::mt19937 rng(7);
  for (size_t n = 0; n < state_.size(); ++n) {
    WriteState(state_.substr(0, n));
    const std::string problem = LoadProblem();
    // A prefix of an object is never valid JSON.
    EXPECT_NE(problem.find("state.json"), std::string::npos) << n << ": " << problem;
  }
  for (int m = 0; m < 200; ++m) {
    std::string t = state_;
    t[rng() % t.size()] = static_cast<char>(rng() % 256);
    WriteState(t);
    LoadProblem();  // parses (another valid object) or names the file
  }
  WriteState(std::string(100000, '[') + std::string(100000, ']'));
  EXPECT_NE(LoadProblem().find("nested deeper"), std::string::npos);
  WriteState("[1, 2]");
  EXPECT_NE(LoadProblem().find("not an object"), std::string::npos);
  WriteState(state_);
  EXPECT_EQ(LoadProblem(), "");
}

TEST_F(CheckpointFuzz, MalformedManifestsAreNamed) {
  const auto with = [&](const std::function<void(Json&)>& edit) {
    Json m = Json::parse(manifest_);
    edit(m);
    WriteAll(ckpt_ / "MANIFEST.json", m.dump());
    return LoadProblem();
  };
  EXPECT_NE(with([](Json& m) { m["files"]["state.json"]["size"] = "12"; }).find("malformed"),
            std::string::npos);
  EXPECT_NE(with([](Json& m) { m["files"]["state.json"]["size"] = -1; }).find("malformed"),
            std::string::npos);
  EXPECT_NE(with([](Json& m) { m["files"]["state.json"]["sha256"] = 5; }).find("malformed"),
            std::string::npos);
  EXPECT_NE(with([](Json& m) { m["files"] = Json::array(); }).find("malformed"), std::string::npos);
  EXPECT_NE(with([](Json& m) {
              m["files"]["../../outside"] = {{"size", 1}, {"sha256", "x"}};
            }).find("malformed at '../../outside'"),
            std::string::npos);
  EXPECT_NE(with([](Json& m) {
              m["files"]["/etc/passwd"] = {{"size", 1}, {"sha256", "x"}};
            }).find("malformed"),
            std::string::npos);
  for (size_t n = 0; n < manifest_.size(); n += 3) {
    WriteAll(ckpt_ / "MANIFEST.json", manifest_.substr(0, n));
    EXPECT_NE(LoadProblem(), "") << n;
  }
  WriteAll(ckpt_ / "MANIFEST.json", manifest_);
  EXPECT_EQ(LoadProblem(), "");
}

TEST_F(CheckpointFuzz, PayloadsThatAreNotFilesAreNamed) {
  const fs::path payload = ckpt_ / "agent" / "agent.pt";
  fs::remove(payload);
  EXPECT_NE(LoadProblem().find("is missing"), std::string::npos);
  fs::create_directories(payload);
  EXPECT_NE(LoadProblem().find("not a regular file"), std::string::npos);
  fs::remove_all(payload);
  if (fs::exists("/dev/zero")) {
    fs::create_symlink("/dev/zero", payload);  // would be hashed forever
    EXPECT_NE(LoadProblem().find("not a regular file"), std::string::npos);
    fs::remove(payload);
  }
  WriteAll(payload, "weightz");
  EXPECT_NE(LoadProblem().find("checksum"), std::string::npos);
}

TEST(JsonFile, ErrorsAreOneLineNamingTheSource) {
  try {
    ParseJsonText("{\"a\": [1, 2", "'x.json'");
    ADD_FAILURE();
  } catch (const RuntimeFailure& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind("'x.json' is not valid JSON: ", 0), 0u) << what;
    EXPECT_EQ(what.find("[json.exception"), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  }
  EXPECT_EQ(ParseJsonText(std::string(64, '[') + std::string(64, ']'), "s").dump().size(), 128u);
  EXPECT_THROW(ParseJsonText(std::string(100, '[') + std::string(100, ']'), "s"), RuntimeFailure);
  EXPECT_THROW(ReadJsonFile("/nonexistent/neuromod.json"), RuntimeFailure);
  EXPECT_THROW(ReadJsonFile(fs::temp_directory_path().string()), RuntimeFailure);
  if (fs::exists("/dev/zero")) {
    EXPECT_THROW(ReadJsonFile("/dev/zero"), RuntimeFailure);
  }
  try {
    Json::parse("1").get<std::string>();
  } catch (const Json::exception& e) {
    EXPECT_EQ(OneLine(e).find("[json.exception"), std::string::npos) << OneLine(e);
  }
}

TEST(StateReaderFuzz, WrongTypesAreNamedByKey) {
  const Json state = {{"i", "3"}, {"n", nullptr}, {"b", 1}, {"l", {1, "x"}}, {"s", {1}}};
  const StateReader r(state, "f.json");
  const auto problem = [](const std::function<void()>& f) -> std::string {
    try {
      f();
    } catch (const RuntimeFailure& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_NE(problem([&] { r.Int("i", 0, 9); }).find("'i'"), std::string::npos);
  EXPECT_NE(problem([&] { r.Number("n", 0, 1); }).find("'n'"), std::string::npos);
  EXPECT_NE(problem([&] { r.Bool("b"); }).find("'b'"), std::string::npos);
  EXPECT_NE(problem([&] { r.Numbers("l", 2); }).find("'l'"), std::string::npos);
  EXPECT_NE(problem([&] { r.Strings("s"); }).find("'s'"), std::string::npos);
  EXPECT_NE(problem([&] { r.At("missing"); }).find("missing"), std::string::npos);
}

}  // namespace run_checkpoint_fuzz_test
}  // namespace
}  // namespace neuromod::experiment
