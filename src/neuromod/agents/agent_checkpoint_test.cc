// Loading an agent checkpoint (PpoAgent::Load, nn/checked_load.h) into a network of another
// shape — other hidden sizes, another observation size, another task count — is refused with a
// RuntimeFailure naming the tensor and both shapes; truncated or damaged agent.pt files are
// RuntimeFailures too, never a crash or a silently different network.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>

#include "neuromod/core/error.h"
#include "neuromod/nn/libtorch.h"
#include "testing/agent_fixtures.h"

namespace neuromod::agents {
namespace {
namespace agent_checkpoint_test {
namespace fs = std::filesystem;
using neuromod::testing::Context;
using neuromod::testing::Make;
using neuromod::testing::Params;
using neuromod::testing::Same;
using neuromod::testing::Train;

std::unique_ptr<lifelong::Agent> MakeWith(const std::string& method, const Json& config,
                                          const lifelong::AgentContext& context) {
  return lifelong::MethodRegistry::Global().Get(method, "method").factory(config, context);
}

// "" if Load succeeded, else the RuntimeFailure's text (other exceptions fail the test).
std::string LoadProblem(lifelong::Agent& agent, const fs::path& dir) {
  try {
    agent.Load(dir.string());
  } catch (const RuntimeFailure& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not a RuntimeFailure: " << e.what();
    return e.what();
  }
  return "";
}

class AgentCheckpoint : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("neuromod_agent_ckpt_" + GetParam());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    trained_ = Make(GetParam());
    trained_->BeginTask({0, 0});
    Train(*trained_, 0, 2, 1);
    trained_->Save(dir_.string());
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
  std::unique_ptr<lifelong::Agent> trained_;
};

TEST_P(AgentCheckpoint, LoadsIntoTheSameNetwork) {
  auto agent = Make(GetParam());
  ASSERT_EQ(LoadProblem(*agent, dir_), "");
  EXPECT_TRUE(Same(Params(*agent), Params(*trained_)));
}

TEST_P(AgentCheckpoint, RefusesOtherHiddenSizesByTensor) {
  auto wider = Make(GetParam(), {{"ppo", {{"hidden_sizes", {400, 400, 400}}}}});
  const std::string problem = LoadProblem(*wider, dir_);
  EXPECT_NE(problem.find("agent.pt"), std::string::npos) << problem;
  EXPECT_TRUE(problem.find("has shape [") != std::string::npos ||
              problem.find("is missing") != std::string::npos)
      << problem;
  auto narrower = Make(GetParam(), {{"ppo", {{"hidden_sizes", {16}}}}});
  EXPECT_NE(LoadProblem(*narrower, dir_), "");
}

TEST_P(AgentCheckpoint, RefusesOtherObservationAndTaskCounts) {
  lifelong::AgentContext other_obs = Context();
  other_obs.observation_space = env::Space::Box({6}, env::DType::kUInt8, 0, 255);
  auto a = MakeWith(GetParam(), Json::object(), other_obs);
  EXPECT_NE(LoadProblem(*a, dir_).find("shape"), std::string::npos);
  auto b = MakeWith(GetParam(), Json::object(), Context(3));
  EXPECT_NE(LoadProblem(*b, dir_), "");
}

TEST_P(AgentCheckpoint, TruncatedOrDamagedFilesAreRuntimeFailures) {
  const fs::path file = dir_ / "agent.pt";
  std::string bytes;
  {
    std::ifstream in(file, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  ASSERT_GT(bytes.size(), 1000u);
  for (size_t n : {size_t{0}, size_t{10}, bytes.size() / 3, bytes.size() / 2, bytes.size() - 30}) {
    std::ofstream(file, std::ios::binary | std::ios::trunc) << bytes.substr(0, n);
    auto agent = Make(GetParam());
    EXPECT_NE(LoadProblem(*agent, dir_), "") << "truncated to " << n;
  }
  std::ofstream(file, std::ios::binary | std::ios::trunc) << "not a torch archive";
  auto agent = Make(GetParam());
  EXPECT_NE(LoadProblem(*agent, dir_), "");
}

INSTANTIATE_TEST_SUITE_P(Methods, AgentCheckpoint,
                         ::testing::Values("ppo", "ewc-mh", "mask-blc", "mask-ri"));

}  // namespace agent_checkpoint_test
}  // namespace
}  // namespace neuromod::agents
