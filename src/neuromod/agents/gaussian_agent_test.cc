// The baseline methods on a Box action space: ppo / ste / ewc-mh build the Gaussian agent;
// online EWC's Fisher, anchor and penalty on it.
#include "neuromod/agents/gaussian_agent.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "neuromod/core/error.h"
#include "neuromod/nn/libtorch.h"
#include "neuromod/rl/gaussian/target_test_env.h"

namespace neuromod::agents {
namespace {
namespace gaussian_agent_test {

lifelong::AgentContext Context() {
  lifelong::AgentContext c;
  c.observation_space = env::Space::Box({2}, env::DType::kFloat32, -10.0, 10.0);
  c.action_space = env::Space::Box({1}, env::DType::kFloat32, -1.0, 1.0);
  c.num_tasks = 2;
  c.label_dim = 2;
  c.seed = 9;
  return c;
}

Json Config(const std::string& method) {
  Json config = lifelong::MethodRegistry::Global().Get(method, "method").default_config();
  config["continuous"] = Json::object();
  config["ppo"]["learning_rate"] = 1e-2;
  config["ppo"]["rollout_length"] = 16;
  config["ppo"]["num_mini_batches"] = 4;
  config["ppo"]["entropy_weight"] = 0.0;
  config["continuous"]["hidden_sizes"] = {8, 8};
  return config;
}

std::unique_ptr<lifelong::Agent> Make(const std::string& method, const Json& config) {
  return lifelong::MethodRegistry::Global().Get(method, "method").factory(config, Context());
}

TEST(GaussianAgent, TheContinuousSectionIsOptionalWithTheReferenceDefaults) {
  for (const char* method : {"ppo", "ste", "ewc-mh", "mask-ri", "mask-ri-c", "mask-blc"}) {
    const Json config = lifelong::MethodRegistry::Global().Get(method, "method").default_config();
    // Discrete curricula's resolved configs stay as they were.
    EXPECT_FALSE(config.contains("continuous")) << method;
    const rl::GaussianOptions g = ParseContinuousSection(config, "");
    EXPECT_EQ(g.activation, "tanh") << method;
    EXPECT_EQ(g.hidden_sizes, (std::vector<int64_t>{128, 128})) << method;
    EXPECT_EQ(g.log_std, "head") << method;
  }
  EXPECT_EQ(
      lifelong::MethodRegistry::Global().Get("mask-ri-c", "method").default_config()["mask_type"],
      "continuous");
}

TEST(GaussianAgent, ValidationNamesTheContinuousKey) {
  Json config = Config("ppo");
  config["continuous"]["activation"] = "gelu";
  try {
    lifelong::MethodRegistry::Global().Get("ppo", "method").validate(config, "methods.ppo.");
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("methods.ppo.continuous.activation"), std::string::npos) << what;
    EXPECT_NE(what.find("tanh"), std::string::npos) << what;
  }
}

TEST(GaussianAgent, PlainPpoLearnsAndActsInTheBox) {
  auto agent = Make("ppo", Config("ppo"));
  ASSERT_NE(dynamic_cast<GaussianPpoAgent*>(agent.get()), nullptr);
  auto envs = testing::MakeTargets(0.5f);
  agent->BeginTask({0, 0});
  double first = 0, last = 0;  // mean training return of the first and last 10 iterations
  for (int i = 0; i < 120; ++i) {
    const auto stats = agent->TrainIteration(*envs);
    double sum = 0;
    for (double r : stats.episode_returns) sum += r;
    const double mean = sum / static_cast<double>(stats.episode_returns.size());
    if (i < 10) first += mean / 10;
    if (i >= 110) last += mean / 10;
  }
  agent->EndTask();
  // From mean 0, σ 1 (≈ −0.8 with the clipping) towards mean 0.5: the policy must improve.
  EXPECT_GT(last, first + 0.2) << first << " " << last;
  agent->SelectTask({0, 0});
  std::vector<float> a(4);
  agent->Act(envs->observations(), 4, env::ActMode::kSample, {{}, a});
  for (float v : a) EXPECT_TRUE(v >= -1.0f && v <= 1.0f);
  EXPECT_THROW(agent->ActionProbabilities(envs->observations()), ConfigError);
}

TEST(GaussianAgent, EwcFisherAnchorAndPenalty) {
  auto agent = Make("ewc-mh", Config("ewc-mh"));
  auto& ewc = dynamic_cast<GaussianPpoAgent&>(*agent);
  auto envs = testing::MakeTargets(0.5f);
  agent->BeginTask({0, 0});
  for (int i = 0; i < 3; ++i) agent->TrainIteration(*envs);
  EXPECT_TRUE(ewc.fisher().empty());
  agent->EndTask();
  ASSERT_FALSE(ewc.fisher().empty());
  const auto params = ewc.network().OptimizerParameters();
  ASSERT_EQ(ewc.fisher().size(), params.size());
  double total = 0;
  for (size_t i = 0; i < params.size(); ++i) {
    EXPECT_TRUE(torch::equal(ewc.anchor()[i], params[i].detach()));
    EXPECT_GE(ewc.fisher()[i].min().item<double>(), 0.0);
    total += ewc.fisher()[i].sum().item<double>();
  }
  EXPECT_GT(total, 0.0);
  // Task 1 trains its own heads under the penalty (reported as the `penalty` statistic, > 0 once
  // the shared bodies move away from the anchor).
  auto envs1 = testing::MakeTargets(-0.5f);
  agent->BeginTask({1, 1});
  agent->TrainIteration(*envs1);
  const auto stats = agent->TrainIteration(*envs1);
  const auto names = agent->StatisticNames();
  const size_t k =
      static_cast<size_t>(std::find(names.begin(), names.end(), "penalty") - names.begin());
  ASSERT_LT(k, names.size());
  EXPECT_GT(stats.values[k], 0.0);
  agent->EndTask();
}

TEST(GaussianAgent, CheckpointRoundTripContinuesBitIdentically) {
  auto a = Make("ewc-mh", Config("ewc-mh"));
  auto envs = testing::MakeTargets(0.5f);
  a->BeginTask({0, 0});
  a->TrainIteration(*envs);
  a->EndTask();
  a->BeginTask({1, 1});
  a->TrainIteration(*envs);
  const std::string dir = ::testing::TempDir() + "/gaussian_agent_ckpt";
  a->Save(dir);
  auto b = Make("ewc-mh", Config("ewc-mh"));
  b->Load(dir);
  auto envs_b = testing::MakeTargets(0.5f);
  EXPECT_EQ(a->TrainIteration(*envs).values, b->TrainIteration(*envs_b).values);
}

}  // namespace gaussian_agent_test
}  // namespace
}  // namespace neuromod::agents
