// Every registered Chapter 5 method: defaults, learning across tasks, determinism and
// bit-identical save/load.

#include <ATen/CPUGeneratorImpl.h>
#include <gtest/gtest.h>

#include <filesystem>

#include "neuromod/nn/libtorch.h"
#include "testing/agent_fixtures.h"

namespace neuromod::agents {
namespace {
namespace methods_test {

using neuromod::testing::Make;
using neuromod::testing::Params;
using neuromod::testing::Same;
using neuromod::testing::Train;

TEST(Methods, AllRegisteredWithDefaults) {
  for (const char* m : {"ppo", "ste", "ewc-mh", "ewc-sh", "mask-ri", "mask-lc", "mask-blc"}) {
    ASSERT_TRUE(lifelong::MethodRegistry::Global().Contains(m)) << m;
    const Json cfg = lifelong::MethodRegistry::Global().Get(m, "method").default_config();
    EXPECT_EQ(cfg["ppo"]["num_mini_batches"], 64) << m;
    EXPECT_EQ(cfg["ppo"]["reference_batcher"], true) << m;
  }
  EXPECT_EQ(
      lifelong::MethodRegistry::Global().Get("ewc-mh", "method").default_config()["ewc_lambda"],
      100.0);
}

TEST(Agents, LearnTheBanditAcrossTwoTasks) {
  for (const char* m : {"mask-lc", "ewc-mh"}) {
    auto agent = Make(m);
    std::vector<std::byte> obs(4);
    for (size_t i = 0; i < 4; ++i) obs[i] = static_cast<std::byte>(40 * (i + 1));
    std::vector<int64_t> act(1);
    agent->BeginTask({0, 0});
    Train(*agent, 0, 25, 1);
    agent->EndTask();
    agent->BeginTask({1, 1});
    Train(*agent, 1, 25, 2);
    agent->EndTask();
    agent->SelectTask({0, 0});
    agent->ActGreedy(obs, 1, act);
    EXPECT_EQ(act[0], 1) << m;
    agent->SelectTask({1, 1});
    agent->ActGreedy(obs, 1, act);
    EXPECT_EQ(act[0], 2) << m;
  }
}

TEST(Agents, DeterministicAndSaveLoadContinueBitIdentical) {
  const auto dir = std::filesystem::temp_directory_path() / "neuromod_agents_test_ckpt";
  for (const char* m : {"ppo", "mask-blc", "ewc-mh"}) {
    auto a = Make(m);
    auto b = Make(m);
    a->BeginTask({0, 0});
    b->BeginTask({0, 0});
    Train(*a, 0, 2, 1);
    Train(*b, 0, 2, 1);
    EXPECT_TRUE(Same(Params(*a), Params(*b))) << m;
    a->EndTask();
    a->BeginTask({1, 1});
    Train(*a, 1, 1, 2);
    a->Save(dir.string());
    Train(*a, 1, 2, 2);
    a->EndTask();
    a->BeginTask({0, 0});
    Train(*a, 0, 1, 1);
    auto c = Make(m, Json::object(), 12345);  // different seed: everything must come from the file
    c->Load(dir.string());
    Train(*c, 1, 2, 2);
    c->EndTask();
    c->BeginTask({0, 0});
    Train(*c, 0, 1, 1);
    EXPECT_TRUE(Same(Params(*a), Params(*c))) << m;
    std::filesystem::remove_all(dir);
  }
}

}  // namespace methods_test
}  // namespace
}  // namespace neuromod::agents
