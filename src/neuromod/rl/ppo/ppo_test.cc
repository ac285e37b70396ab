#include "neuromod/rl/ppo/ppo.h"

#include <ATen/CPUGeneratorImpl.h>
#include <gtest/gtest.h>
#include <torch/nn/utils/clip_grad.h>

#include <cmath>

#include "neuromod/core/error.h"
#include "neuromod/nn/libtorch.h"
#include "neuromod/rl/networks.h"
#include "neuromod/rl/ppo/bandit_test_env.h"

namespace neuromod::rl {
namespace {
namespace ppo_test {

at::Generator Gen(uint64_t seed) { return at::make_generator<at::CPUGeneratorImpl>(seed); }

TEST(Ppo, EncoderScalesUint8ObservationsAndAppendsTheLabel) {
  const env::Space space = env::Space::Box({3}, env::DType::kUInt8, 0, 255);
  const uint8_t raw[6] = {0, 10, 255, 5, 51, 1};
  const auto bytes = std::as_bytes(std::span<const uint8_t>(raw, 6));
  float out[10];
  ObservationEncoder(space, 2).Encode(bytes, 2, 1, out);  // default: 1/255 (CT-graph)
  EXPECT_FLOAT_EQ(out[1], 10.0f / 255.0f);
  EXPECT_FLOAT_EQ(out[2], 1.0f);
  EXPECT_FLOAT_EQ(out[3], 0.0f);
  EXPECT_FLOAT_EQ(out[4], 1.0f);
  EXPECT_FLOAT_EQ(out[6], 0.2f);
  ObservationEncoder(space, 2, 1.0).Encode(bytes, 2, 0, out);  // MiniGrid indices unscaled
  const float expected[10] = {0, 10, 255, 1, 0, 5, 51, 1, 1, 0};
  for (int i = 0; i < 10; ++i) EXPECT_EQ(out[i], expected[i]) << i;
}

TEST(Ppo, ReturnsAndGaeMatchHandComputedValues) {
  // One worker, T = 3, done after step 1; γ = 0.9, τ = 0.5, V = [0.5, 1, -1], V(s_T) = 3.
  const auto rewards = torch::tensor({1.0f, 0.0f, 2.0f}).view({3, 1});
  const auto masks = torch::tensor({1.0f, 0.0f, 1.0f}).view({3, 1});
  const auto values = torch::tensor({0.5f, 1.0f, -1.0f, 3.0f}).view({4, 1});
  const auto gae = ComputeReturnsAndAdvantages(rewards, masks, values, 0.9, 0.5, true);
  // R_2 = 2 + 0.9·3 = 4.7; R_1 = 0 (done); R_0 = 1 + 0.9·0 = 1.
  EXPECT_TRUE(torch::allclose(gae.returns.view(-1), torch::tensor({1.0f, 0.0f, 4.7f})));
  // δ_2 = 2 + 2.7 + 1 = 5.7; δ_1 = −1; δ_0 = 1 + 0.9 − 0.5 = 1.4; A_0 = 1.4 + 0.45·(−1).
  EXPECT_TRUE(torch::allclose(gae.advantages.view(-1), torch::tensor({0.95f, -1.0f, 5.7f})));
  const auto mc = ComputeReturnsAndAdvantages(rewards, masks, values, 0.9, 0.5, false);
  EXPECT_TRUE(torch::allclose(mc.advantages.view(-1), torch::tensor({0.5f, -1.0f, 5.7f})));
}

TEST(Ppo, ReturnsAreComputedPerWorker) {
  const auto rewards = torch::tensor({{1.0f, 0.0f}, {0.0f, 1.0f}});
  const auto masks = torch::ones({2, 2});
  const auto values = torch::zeros({3, 2});
  const auto out = ComputeReturnsAndAdvantages(rewards, masks, values, 0.5, 1.0, true);
  EXPECT_TRUE(torch::allclose(out.returns, torch::tensor({{1.0f, 0.5f}, {0.0f, 1.0f}})));
  EXPECT_TRUE(torch::allclose(out.advantages, out.returns));
}

TEST(Ppo, AdvantageNormalisation) {
  const auto a = NormalizeAdvantages(torch::tensor({1.0f, 2.0f, 3.0f}));
  const float s = 1.0f / (1.0f + 1e-6f);
  EXPECT_TRUE(torch::allclose(a, torch::tensor({-s, 0.0f, s})));
}

// Logits and value are free parameters (input ignored).
class FreeNet : public ActorCriticImpl {
 public:
  FreeNet() {
    logits = register_parameter("logits", torch::tensor({0.0f, 0.0f}));
    value = register_parameter("value", torch::tensor({0.0f}));
  }
  ActorCriticOutput Forward(const torch::Tensor& x) override {
    return {logits.unsqueeze(0).expand({x.size(0), 2}), value.expand({x.size(0)})};
  }
  torch::Tensor logits, value;
};

TEST(Ppo, ClippedSurrogate) {
  FreeNet net;
  PpoOptions o;
  o.entropy_weight = 0.0;
  o.value_loss_weight = 0.0;
  const float logp = std::log(0.5f);
  // ratio = 1.5 for both samples; A = +1 (clipped to 1.1) and A = −1 (min keeps 1.5·A).
  PpoSamples s{torch::zeros({2, 1}), torch::tensor({0L, 0L}),
               torch::full({2}, logp - std::log(1.5f)), torch::zeros({2}),
               torch::tensor({1.0f, -1.0f})};
  const auto loss = ComputePpoLoss(net, s, o);
  EXPECT_NEAR(loss.policy.item<double>(), -(1.1 * 1.0 + 1.5 * -1.0) / 2.0, 1e-6);
  loss.total.backward();
  // Only the unclipped sample (A = −1) contributes: d/dlogit_0 of −½·ρ·A = ½·ρ·(1 − p0).
  EXPECT_NEAR(net.logits.grad()[0].item<double>(), 0.5 * 1.5 * 0.5, 1e-6);
  // Within the clip range both terms agree: ratio 1.05 → −mean(1.05·A).
  PpoSamples inside = s;
  inside.old_log_probs = torch::full({2}, logp - std::log(1.05f));
  inside.advantages = torch::tensor({1.0f, 1.0f});
  EXPECT_NEAR(ComputePpoLoss(net, inside, o).policy.item<double>(), -1.05, 1e-6);
}

TEST(Ppo, ValueAndEntropyTerms) {
  FreeNet net;
  PpoOptions o;
  PpoSamples s{torch::zeros({2, 1}), torch::tensor({0L, 1L}), torch::full({2}, std::log(0.5f)),
               torch::tensor({1.0f, 3.0f}), torch::zeros({2})};
  const auto loss = ComputePpoLoss(net, s, o);
  EXPECT_NEAR(loss.value.item<double>(), 0.5 * (1.0 + 9.0) / 2.0, 1e-6);
  EXPECT_NEAR(loss.entropy.item<double>(), std::log(2.0), 1e-6);
  EXPECT_NEAR(loss.total.item<double>(), 0.0 - 0.1 * std::log(2.0) + 2.5, 1e-6);
}

TEST(Ppo, FusedLossMatchesAutogradLoss) {
  auto g = Gen(11);
  CategoricalActorCriticNetImpl net(ActorCriticNetOptions(6, 3).head_init_scale(1.0), g);
  PpoOptions o;
  // Ratios spread across and beyond the clip range, both advantage signs; one exact tie (ratio 1).
  PpoSamples s{torch::rand({8, 6}, g), torch::tensor({0L, 1L, 2L, 0L, 1L, 2L, 0L, 1L}),
               torch::zeros({8}), torch::randn({8}, g), torch::randn({8}, g)};
  {
    torch::NoGradGuard ng;
    const auto logp = torch::log_softmax(net.Forward(s.states).logits, -1)
                          .gather(1, s.actions.unsqueeze(1))
                          .squeeze(1);
    s.old_log_probs = logp + torch::tensor({0.0f, 0.3f, -0.3f, 0.05f, -0.05f, 0.5f, -0.5f, 0.0f});
  }
  const auto generic = ComputePpoLoss(net, s, o);
  generic.total.backward();
  std::vector<torch::Tensor> expected;
  for (auto& p : net.parameters()) {
    expected.push_back(p.grad().clone());
    p.mutable_grad().zero_();
  }
  const auto fused = ComputePpoLossFused(net, s, o);
  EXPECT_NEAR(fused.total.item<double>(), generic.total.item<double>(), 1e-6);
  EXPECT_NEAR(fused.policy.item<double>(), generic.policy.item<double>(), 1e-6);
  EXPECT_NEAR(fused.value.item<double>(), generic.value.item<double>(), 1e-6);
  EXPECT_NEAR(fused.entropy.item<double>(), generic.entropy.item<double>(), 1e-6);
  fused.total.backward();
  const auto params = net.parameters();
  for (size_t i = 0; i < params.size(); ++i) {
    EXPECT_TRUE(torch::allclose(params[i].grad(), expected[i], 1e-4, 1e-6)) << i;
  }
}

TEST(Ppo, MinibatchSchedule) {
  auto g = Gen(3);
  PpoOptions o;
  const auto ref = PlanMinibatches(512, o, g);
  EXPECT_EQ(ref.batch_size, 8);
  EXPECT_EQ(ref.permutations.size(), 1u);
  EXPECT_EQ(ref.num_updates(), 64);
  EXPECT_TRUE(torch::equal(std::get<0>(ref.permutations[0].sort()), torch::arange(512)));
  o.reference_batcher = false;
  const auto multi = PlanMinibatches(512, o, g);
  EXPECT_EQ(multi.permutations.size(), 8u);
  EXPECT_EQ(multi.num_updates(), 512);
  EXPECT_FALSE(torch::equal(multi.permutations[0], multi.permutations[1]));
}

struct Fixture {
  explicit Fixture(PpoOptions o = {}, uint64_t seed = 1) : options(o), gen(Gen(seed)) {
    net = std::make_shared<CategoricalActorCriticNetImpl>(ActorCriticNetOptions(4 + 2, 3), gen);
    ppo = std::make_unique<Ppo>(
        options, net, net->TrainableParameters(), gen,
        ObservationEncoder(env::Space::Box({4}, env::DType::kUInt8, 0, 255), 2));
  }
  PpoOptions options;
  at::Generator gen;
  std::shared_ptr<CategoricalActorCriticNetImpl> net;
  std::unique_ptr<Ppo> ppo;
};

TEST(Ppo, UpdateCountsAndNaNRollback) {
  for (bool reference : {true, false}) {
    PpoOptions o;
    o.reference_batcher = reference;
    Fixture f(o);
    auto envs = testing::MakeBandits(1);
    PpoIterationStats stats;
    f.ppo->CollectRollout(*envs, 0, stats);
    EXPECT_EQ(stats.env_steps, 512);
    EXPECT_EQ(stats.episode_returns.size(), 512u);
    int calls = 0;
    f.ppo->Update(
        f.ppo->ProcessRollout(), [&](const torch::Tensor&, torch::Tensor&) { return ++calls, 0.0; },
        stats);
    EXPECT_EQ(calls, reference ? 64 : 512);
  }
  Fixture f;
  auto envs = testing::MakeBandits(1);
  PpoIterationStats stats;
  f.ppo->CollectRollout(*envs, 0, stats);
  const auto before = f.ppo->optimizer().flat_params().clone();
  int calls = 0;
  EXPECT_THROW(
      f.ppo->Update(
          f.ppo->ProcessRollout(),
          [&](const torch::Tensor&, torch::Tensor&) { return ++calls == 3 ? std::nan("") : 0.0; },
          stats),
      RuntimeFailure);
  EXPECT_TRUE(torch::equal(before, f.ppo->optimizer().flat_params()));
}

// Episodes of 2 steps that a time limit cuts (truncated, never terminated); the observation
// counts the steps, so the final observation differs from the reset one.
class TimeLimitEnv : public env::Environment {
 public:
  std::string_view name() const override { return "time-limit"; }
  const env::Space& observation_space() const override { return obs_; }
  const env::Space& action_space() const override { return actions_; }
  void Reset(uint64_t, std::span<std::byte> obs) override { Reset(obs); }
  void Reset(std::span<std::byte> obs) override {
    t_ = 0;
    Fill(obs);
  }
  env::StepResult Step(const env::Action& action, std::span<std::byte> obs) override {
    ValidateAction(action);
    ++t_;
    Fill(obs);
    return {1.0, false, t_ == 2};
  }

 private:
  void Fill(std::span<std::byte> obs) const {
    for (auto& b : obs) b = static_cast<std::byte>(100 * t_);
  }
  env::Space obs_ = env::Space::Box({4}, env::DType::kUInt8, 0, 255);
  env::Space actions_ = env::Space::Discrete(3);
  int t_ = 0;
};

TEST(Ppo, TruncationBootstrapsFromTheFinalObservationWhenAsked) {
  for (bool bootstrap : {false, true}) {
    PpoOptions o;
    o.bootstrap_on_truncation = bootstrap;
    o.rollout_length = 4;
    o.num_mini_batches = 2;
    Fixture f(o);
    std::vector<std::unique_ptr<env::Environment>> copies;
    for (int i = 0; i < 2; ++i) copies.push_back(std::make_unique<TimeLimitEnv>());
    env::VectorEnv envs(std::move(copies));
    envs.Reset(0);
    PpoIterationStats stats;
    f.ppo->CollectRollout(envs, 0, stats);
    const PpoSamples samples = f.ppo->ProcessRollout();
    // Value of the final observation (all bytes 200) under label 0.
    std::vector<std::byte> final_obs(4, std::byte{200});
    const torch::Tensor encoded = f.ppo->encoder().Encode(final_obs, 1, 0);
    float v_final = 0;
    {
      torch::NoGradGuard ng;
      v_final = f.net->Forward(encoded).value.item<float>();
    }
    const auto& u = f.ppo->storage().truncation_values;
    // Steps 1 and 3 end their episodes by truncation (rows [t, worker]); u holds V(final obs)
    // there when bootstrapping and is never written otherwise.
    // The rollout's value comes from the network's fast path (nn/small_matmul.h), v_final from
    // LibTorch: the same sums in another order, so equal to float rounding of the O(0.1) terms
    // (the value itself is near 0, so a relative tolerance would not do).
    EXPECT_NEAR(u[1][0].item<float>(), bootstrap ? v_final : 0.0f, 1e-6);
    EXPECT_FLOAT_EQ(u[0][0].item<float>(), 0.0f);
    // R_1 = r_1 + γ·u_1 (the episode's value is cut, not continued into the next one).
    const float r1 = samples.returns[1 * 2 + 0].item<float>();
    EXPECT_NEAR(r1, 1.0f + (bootstrap ? 0.99f * v_final : 0.0f), 1e-5) << bootstrap;
    const float r0 = samples.returns[0].item<float>();
    EXPECT_NEAR(r0, 1.0f + 0.99f * r1, 1e-5);
  }
}

TEST(Ppo, FlatOptimiserMatchesPerTensorRmsprop) {
  Fixture f;
  auto envs = testing::MakeBandits(1);
  PpoIterationStats stats;
  f.ppo->CollectRollout(*envs, 0, stats);
  const PpoSamples samples = f.ppo->ProcessRollout();
  // One manual minibatch step with torch::optim::RMSprop on a copy of the network.
  auto copy = std::make_shared<CategoricalActorCriticNetImpl>(ActorCriticNetOptions(6, 3), Gen(99));
  {
    torch::NoGradGuard ng;
    auto src = f.net->parameters();
    auto dst = copy->parameters();
    for (size_t i = 0; i < src.size(); ++i) dst[i].copy_(src[i]);
  }
  torch::optim::RMSprop ref(copy->parameters(),
                            torch::optim::RMSpropOptions(1.5e-4).alpha(0.99).eps(1e-8));
  PpoSamples batch = samples.Slice(0, 8);
  batch.advantages = torch::linspace(-1, 1, 8);
  f.ppo->optimizer().ZeroGrad();
  ComputePpoLoss(*f.net, batch, f.options).total.backward();
  EXPECT_TRUE(f.ppo->optimizer().GradientsBound());
  f.ppo->optimizer().ClipGradNorm(5.0);
  f.ppo->optimizer().Step();
  ComputePpoLoss(*copy, batch, f.options).total.backward();
  torch::nn::utils::clip_grad_norm_(copy->parameters(), 5.0);
  ref.step();
  auto a = f.net->parameters();
  auto b = copy->parameters();
  for (size_t i = 0; i < a.size(); ++i) EXPECT_TRUE(torch::allclose(a[i], b[i], 1e-5, 1e-7));
}

TEST(Ppo, OrthogonalInit) {
  auto g = Gen(5);
  torch::Tensor w = torch::empty({3, 5});
  OrthogonalInit(w, 2.0, g);
  EXPECT_TRUE(torch::allclose(torch::mm(w, w.t()), 4.0 * torch::eye(3), 1e-5, 1e-5));
  CategoricalActorCriticNetImpl net(ActorCriticNetOptions(6, 3), g);
  for (const auto& item : net.named_parameters()) {
    if (item.key().find("bias") != std::string::npos) {
      EXPECT_EQ(item.value().abs().sum().item<double>(), 0.0);
    }
  }
  const auto head = net.named_parameters()["actor.weight"];
  EXPECT_TRUE(torch::allclose(torch::mm(head, head.t()), 1e-6 * torch::eye(3), 1e-5, 1e-9));
}

TEST(Ppo, LearnsTheBanditAndIsDeterministic) {
  Fixture f, g;
  auto envs = testing::MakeBandits(1);
  auto envs2 = testing::MakeBandits(1);
  double last_mean = 0.0;
  for (int it = 0; it < 30; ++it) {
    PpoIterationStats s, s2;
    f.ppo->CollectRollout(*envs, 0, s);
    f.ppo->Update(f.ppo->ProcessRollout(), {}, s);
    if (it < 3) {
      g.ppo->CollectRollout(*envs2, 0, s2);
      g.ppo->Update(g.ppo->ProcessRollout(), {}, s2);
      EXPECT_TRUE(torch::equal(f.ppo->optimizer().flat_params(), g.ppo->optimizer().flat_params()));
    }
    double sum = 0.0;
    for (double r : s.episode_returns) sum += r;
    last_mean = sum / static_cast<double>(s.episode_returns.size());
  }
  EXPECT_GT(last_mean, 0.9);
  std::vector<std::byte> obs(4 * 2);
  for (size_t i = 0; i < obs.size(); ++i) obs[i] = static_cast<std::byte>(40 * (i % 4 + 1));
  std::vector<int64_t> actions(2);
  f.ppo->ActGreedy(obs, 2, 0, actions);
  EXPECT_EQ(actions[0], 1);
  EXPECT_EQ(actions[1], 1);
  const auto p = f.ppo->ActionProbabilities(std::span(obs).subspan(0, 4), 0);
  ASSERT_EQ(p.size(), 3u);
  EXPECT_GT(p[1], 0.9f);
}

TEST(Ppo, SchemaHasEveryKey) {
  const auto keys = PpoSchema().Keys();
  for (const char* k :
       {"gamma", "gae_tau", "entropy_weight", "value_loss_weight", "ppo_ratio_clip",
        "learning_rate", "rmsprop_alpha", "rmsprop_eps", "rollout_length", "num_mini_batches",
        "optimization_epochs", "reference_batcher", "gradient_clip", "hidden_sizes"}) {
    EXPECT_NE(std::find(keys.begin(), keys.end(), k), keys.end()) << k;
  }
  const auto parsed = PpoSchema().Parse(Json{{"reference_batcher", false}, {"gamma", 0.5}});
  EXPECT_FALSE(parsed.reference_batcher);
  EXPECT_EQ(parsed.gamma, 0.5);
  EXPECT_THROW(PpoSchema().Parse(Json{{"gama", 0.5}}), ConfigError);
}

}  // namespace ppo_test
}  // namespace
}  // namespace neuromod::rl
