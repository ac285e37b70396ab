#include "neuromod/systems/masks/agents.h"

#include <ATen/CPUGeneratorImpl.h>
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <filesystem>

#include "neuromod/rl/ppo/bandit_test_env.h"

namespace neuromod::systems::masks {
namespace {

lifelong::AgentContext Context(int tasks = 2, uint64_t seed = 7) {
  lifelong::AgentContext c;
  c.observation_space = env::Space::Box({4}, env::DType::kUInt8, 0, 255);
  c.num_actions = 3;
  c.num_tasks = tasks;
  c.label_dim = tasks;
  c.seed = seed;
  c.threads = 1;
  return c;
}

std::unique_ptr<lifelong::Agent> Make(const std::string& method, Json config = Json::object(),
                                      uint64_t seed = 7) {
  return lifelong::MethodRegistry::Global().Get(method, "method").factory(config, Context(2, seed));
}

std::vector<torch::Tensor> Params(lifelong::Agent& agent) {
  std::vector<torch::Tensor> out;
  for (auto& p : dynamic_cast<PpoAgent&>(agent).network().parameters())
    out.push_back(p.detach().clone());
  return out;
}

bool Same(const std::vector<torch::Tensor>& a, const std::vector<torch::Tensor>& b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    if (!torch::equal(a[i], b[i])) return false;
  }
  return true;
}

void Train(lifelong::Agent& agent, int task, int iterations, int paying) {
  auto envs = testing::MakeBandits(paying);
  for (int i = 0; i < iterations; ++i) agent.TrainIteration(*envs);
  (void)task;
}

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

TEST(MaskAgent, BackboneFrozenAndOldMasksUntouched) {
  auto agent = Make("mask-blc");
  auto& mask = dynamic_cast<MaskAgent&>(*agent);
  agent->BeginTask({0, 0});
  Train(*agent, 0, 2, 1);
  agent->EndTask();
  const auto& layers = mask.mask_network().layers();
  std::vector<torch::Tensor> w, s0, s1;
  for (const auto& [name, l] : layers) {
    w.push_back(l->weight().clone());
    s0.push_back(l->scores()[0].clone());
    s1.push_back(l->scores()[1].clone());
  }
  agent->BeginTask({1, 1});
  EXPECT_NEAR(layers[0].second->Coefficients(1)[0], 0.5, 1e-7);
  Train(*agent, 1, 2, 0);
  for (size_t i = 0; i < layers.size(); ++i) {
    const auto& l = layers[i].second;
    EXPECT_TRUE(torch::equal(l->weight(), w[i])) << layers[i].first;
    EXPECT_TRUE(torch::equal(l->scores()[0], s0[i])) << layers[i].first;
    EXPECT_FALSE(torch::equal(l->scores()[1], s1[i])) << layers[i].first;
    EXPECT_NE(l->Coefficients(1)[0], 0.5);  // β trained
  }
  agent->EndTask();
  const Json a = agent->Analysis();
  ASSERT_EQ(a["layers"].size(), 5u);
  EXPECT_EQ(a["layers"][0]["coefficients"].size(), 2u);
  EXPECT_EQ(a["layers"][0]["hamming"][0][0], 0);
  EXPECT_GT(a["layers"][0]["hamming"][0][1].get<int64_t>(), 0);
  // Bit-packed per layer: 6·200/8 + 2·200·200/8 + 200·3/8 + 200/8.
  EXPECT_EQ(a["mask_bytes_per_task"].get<int64_t>(), 150 + 5000 + 5000 + 75 + 25);
  const double ones = a["layers"][0]["fraction_ones"][0];
  EXPECT_GT(ones, 0.4);
  EXPECT_LT(ones, 0.6);
}

TEST(MaskAgent, InferenceCacheSeesOptimiserSteps) {
  nn::MaskedLinear layer(nn::MaskedLinearOptions(3, 2),
                         at::make_generator<at::CPUGeneratorImpl>(2));
  rl::FlatRmsprop opt(layer->CurrentTrainableParameters(), rl::RmspropOptions().lr(1.0));
  const auto x = torch::ones({1, 3});
  torch::Tensor before;
  {
    torch::NoGradGuard ng;
    before = layer->forward(x).clone();
  }
  layer->forward(x).sum().backward();
  opt.Step();  // lr 1 moves every score by ~1: signs flip
  torch::NoGradGuard ng;
  const auto after = layer->forward(x);
  EXPECT_TRUE(torch::allclose(after, torch::mm(x, (layer->weight() * layer->Mask(0)).t())));
  EXPECT_FALSE(torch::equal(before, after));
}

TEST(MaskAgent, UnseenTaskUsesTaskZeroMask) {
  auto agent = Make("mask-ri");
  agent->BeginTask({0, 0});
  Train(*agent, 0, 1, 1);
  agent->EndTask();
  std::vector<std::byte> obs(4, std::byte{80});
  agent->SelectTask({1, 1});
  const auto p_unseen = agent->ActionProbabilities(obs);
  auto& net = dynamic_cast<MaskAgent&>(*agent).mask_network();
  EXPECT_EQ(net.task(), 0);
  (void)p_unseen;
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

// Free logits and value parameters (input ignored): the Fisher of the value loss is
// hand-computable.
class FreeNet : public rl::ActorCriticImpl {
 public:
  FreeNet() {
    logits = register_parameter("logits", torch::zeros({2}));
    value = register_parameter("value", torch::tensor({0.5f}));
  }
  rl::ActorCriticOutput Forward(const torch::Tensor& x) override {
    return {logits.unsqueeze(0).expand({x.size(0), 2}), value.expand({x.size(0)})};
  }
  torch::Tensor logits, value;
};

TEST(Ewc, FisherPenaltyAndOnlineUpdate) {
  FreeNet net;
  rl::FlatRmsprop opt(net.parameters(), rl::RmspropOptions());
  rl::PpoOptions o;
  o.num_mini_batches = 2;  // 16 samples → minibatches of 8
  // Equal advantages normalise to 0, so only the value loss 0.5·mean((R − V)²) has a gradient:
  // dV = V − R = 0.5 − 2 = −1.5 in every minibatch → F_value = Σ_mb 1.5² / 8.
  rl::PpoSamples s{torch::zeros({16, 1}), torch::zeros({16}, torch::kLong),
                   torch::full({16}, std::log(0.5f)), torch::full({16}, 2.0f),
                   torch::full({16}, 3.0f)};
  auto gen = at::make_generator<at::CPUGeneratorImpl>(1);
  const auto f = EwcFisher(net, opt, {s, s, s}, o, gen);
  ASSERT_EQ(f.numel(), 3);
  EXPECT_NEAR(f[0].item<double>(), 0.0, 1e-12);
  EXPECT_NEAR(f[1].item<double>(), 0.0, 1e-12);
  EXPECT_NEAR(f[2].item<double>(), 3 * 2 * 2.25 / 8.0, 1e-6);
  const auto online = OnlineFisher(torch::tensor({1.0f, 2.0f}), torch::tensor({3.0f, 0.0f}), 0.5);
  EXPECT_TRUE(torch::allclose(online, torch::tensor({2.0f, 1.0f})));
  const auto first = OnlineFisher(torch::Tensor(), torch::tensor({3.0f, 1.0f}), 0.5);
  EXPECT_TRUE(torch::allclose(first, torch::tensor({1.5f, 0.5f})));
  // Penalty λ Σ F (θ − θ*)² = 100·(2·0.25 + 1·4) = 450; gradient 2λF(θ − θ*) = (−200, 400).
  torch::Tensor grad = torch::tensor({1.0f, 1.0f});
  const double pen = EwcPenalty(torch::tensor({0.5f, 3.0f}), torch::tensor({1.0f, 1.0f}),
                                torch::tensor({2.0f, 1.0f}), 100.0, grad);
  EXPECT_NEAR(pen, 450.0, 1e-4);
  EXPECT_TRUE(torch::allclose(grad, torch::tensor({-199.0f, 401.0f})));
}

TEST(Ewc, AgentAccumulatesFisherAtTaskEnd) {
  auto agent = Make("ewc-sh");
  auto& ewc = dynamic_cast<EwcAgent&>(*agent);
  agent->BeginTask({0, 0});
  Train(*agent, 0, 2, 1);
  EXPECT_EQ(ewc.stored_rollouts(), 2u);
  agent->EndTask();
  EXPECT_EQ(ewc.stored_rollouts(), 0u);
  ASSERT_TRUE(ewc.fisher().defined());
  EXPECT_GT(ewc.fisher().sum().item<double>(), 0.0);
  EXPECT_TRUE(torch::equal(ewc.anchor(), ewc.ppo().optimizer().flat_params()));
  agent->BeginTask({1, 1});
  auto envs = testing::MakeBandits(2);
  const auto stats = agent->TrainIteration(*envs);
  EXPECT_GT(stats.penalty, 0.0);
}

}  // namespace
}  // namespace neuromod::systems::masks
