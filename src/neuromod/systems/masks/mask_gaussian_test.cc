// Mask methods on a Box action space (thesis §5.5.3): the registry builds the Gaussian agent over
// MaskGaussianActorCritic; continuous masks learn, learned tasks are kept, binary RI_D differs.
#include <gtest/gtest.h>

#include <memory>

#include "neuromod/agents/gaussian_agent.h"
#include "neuromod/core/error.h"
#include "neuromod/lifelong/agent.h"
#include "neuromod/nn/libtorch.h"
#include "neuromod/rl/gaussian/target_test_env.h"
#include "neuromod/systems/masks/mask_gaussian_network.h"

namespace neuromod::systems::masks {
namespace {
namespace mask_gaussian_test {

lifelong::AgentContext Context(uint64_t seed = 4) {
  lifelong::AgentContext c;
  c.observation_space = env::Space::Box({2}, env::DType::kFloat32, -10.0, 10.0);
  c.action_space = env::Space::Box({1}, env::DType::kFloat32, -1.0, 1.0);
  c.num_tasks = 2;
  c.label_dim = 2;
  c.seed = seed;
  return c;
}

Json Config(const std::string& method, bool drift = true) {
  Json config = lifelong::MethodRegistry::Global().Get(method, "method").default_config();
  config["continuous"] = Json::object();
  config["ppo"]["learning_rate"] = 1e-2;
  config["ppo"]["rollout_length"] = 32;
  config["ppo"]["num_mini_batches"] = 4;
  config["ppo"]["entropy_weight"] = 0.0;
  config["ppo"]["ppo_ratio_clip"] = 0.2;
  config["continuous"]["hidden_sizes"] = {16, 16};
  config["continuous"]["eval_actions"] = "mean";
  config["continuous"]["reference_adam_drift"] = drift;
  // The reference's observation statistics run over the whole curriculum, so a learned task's
  // inputs shift while the next trains (GaussianPpo test); off here to isolate the masks.
  config["continuous"]["normalize_observations"] = false;
  return config;
}

std::unique_ptr<lifelong::Agent> Make(const std::string& method, const Json& config,
                                      uint64_t seed = 4) {
  return lifelong::MethodRegistry::Global().Get(method, "method").factory(config, Context(seed));
}

double MeanAction(lifelong::Agent& agent, int task, float target) {
  auto envs = testing::MakeTargets(target, 1);
  agent.SelectTask({task, task});
  std::vector<float> a(1);
  agent.Act(envs->observations(), 1, env::ActMode::kGreedy, {{}, a});
  return a[0];
}

void Train(lifelong::Agent& agent, int task, float target, int iterations) {
  auto envs = testing::MakeTargets(target);
  agent.BeginTask({task, task});
  for (int i = 0; i < iterations; ++i) agent.TrainIteration(*envs);
  agent.EndTask();
}

TEST(MaskGaussian, RegistryBuildsTheMaskedGaussianNetworkForBoxActions) {
  for (const char* method : {"mask-ri-c", "mask-ri-d", "mask-lc", "mask-blc"}) {
    auto agent = Make(method, Config(method));
    auto* gaussian = dynamic_cast<agents::GaussianPpoAgent*>(agent.get());
    ASSERT_NE(gaussian, nullptr) << method;
    auto* net = dynamic_cast<MaskGaussianActorCriticImpl*>(&gaussian->network());
    ASSERT_NE(net, nullptr) << method;
    // actor body ×2, critic body ×2, mean, value, log std: all masked, no bias.
    ASSERT_EQ(net->layers().size(), 7u);
    const auto expected =
        std::string(method) == "mask-ri-d" ? nn::MaskType::kBinary : nn::MaskType::kContinuous;
    const bool lc = std::string(method) == "mask-lc" || std::string(method) == "mask-blc";
    // mask-lc/-blc default to binary like the discrete curricula; CW10 sets continuous.
    if (!lc) {
      EXPECT_EQ(net->layers()[0].second->options().mask_type(), expected) << method;
    }
  }
}

TEST(MaskGaussian, ContinuousMasksLearnATaskAndKeepItAfterTheNext) {
  Json config = Config("mask-ri-c", /*drift=*/false);
  auto agent = Make("mask-ri-c", config);
  Train(*agent, 0, 0.6f, 80);
  // The environment sees clipped actions: with σ at its floor 0.5 the best mean for a target of
  // ±0.6 is ≈ ±1.0 (E[−(clip(μ + 0.5ε) − target)²], rl/gaussian/gaussian_ppo_test.cc).
  const double learned = MeanAction(*agent, 0, 0.6f);
  EXPECT_GT(learned, 0.8);
  Train(*agent, 1, -0.6f, 80);
  EXPECT_LT(MeanAction(*agent, 1, -0.6f), -0.8);
  // Task 0's scores get no gradient while task 1 trains and (without the reference's Adam
  // drift) do not move: its policy is bit for bit the one it learned.
  EXPECT_EQ(MeanAction(*agent, 0, 0.6f), learned);
}

TEST(MaskGaussian, ReferenceAdamDriftMovesEarlierScoresSlightly) {
  auto agent = Make("mask-ri-c", Config("mask-ri-c", /*drift=*/true));
  Train(*agent, 0, 0.6f, 20);
  auto* net = dynamic_cast<MaskGaussianActorCriticImpl*>(
      &dynamic_cast<agents::GaussianPpoAgent&>(*agent).network());
  const torch::Tensor before = net->layers()[0].second->scores()[0].detach().clone();
  Train(*agent, 1, -0.6f, 2);
  const torch::Tensor after = net->layers()[0].second->scores()[0].detach();
  // PyTorch 1.12's zero_grad keeps zero gradients, so Adam's momentum keeps moving S_0.
  EXPECT_FALSE(torch::equal(before, after));
  EXPECT_LT((before - after).abs().max().item<double>(), 0.05);
}

TEST(MaskGaussian, UnseenTasksAreEvaluatedWithTaskZerosMask) {
  auto agent = Make("mask-lc", Config("mask-lc"));
  Train(*agent, 0, 0.6f, 3);
  auto* net = dynamic_cast<MaskGaussianActorCriticImpl*>(
      &dynamic_cast<agents::GaussianPpoAgent&>(*agent).network());
  agent->SelectTask({1, 1});
  EXPECT_EQ(net->task(), 0);
  // The analysis of the run (β, mask statistics) covers every masked layer of the seen task.
  const Json analysis = agent->Analysis();
  EXPECT_EQ(analysis["combination"], "lc");
  EXPECT_EQ(analysis["tasks"], Json({0}));
  EXPECT_EQ(analysis["layers"].size(), 7u);
}

TEST(MaskGaussian, BalancedCombinationTrainsAndCheckpointsBitIdentically) {
  Json config = Config("mask-blc");
  config["mask_type"] = "continuous";
  auto a = Make("mask-blc", config);
  Train(*a, 0, 0.6f, 3);
  auto envs = testing::MakeTargets(-0.6f);
  a->BeginTask({1, 1});
  a->TrainIteration(*envs);
  const std::string dir = ::testing::TempDir() + "/mask_gaussian_ckpt";
  a->Save(dir);
  auto b = Make("mask-blc", config);
  b->Load(dir);
  auto envs_b = testing::MakeTargets(-0.6f);
  const auto sa = a->TrainIteration(*envs);
  const auto sb = b->TrainIteration(*envs_b);
  EXPECT_EQ(sa.values, sb.values);
  EXPECT_EQ(MeanAction(*a, 1, -0.6f), MeanAction(*b, 1, -0.6f));
}

TEST(MaskGaussian, StateIndependentLogStdIsRefusedWithTheKey) {
  Json config = Config("mask-ri-c");
  config["continuous"]["log_std"] = "parameter";
  try {
    Make("mask-ri-c", config);
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("continuous.log_std"), std::string::npos) << e.what();
  }
}

}  // namespace mask_gaussian_test
}  // namespace
}  // namespace neuromod::systems::masks
