// SAC pieces against hand computations: replay buffer wrap-around, rlkit initialisation, the
// tanh-Gaussian actor (clamp, reparameterisation, tanh log-prob correction) and the losses on a
// hand-built batch (twin-Q minimum, target, entropy term, soft target update).
#include <ATen/CPUGeneratorImpl.h>
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "neuromod/core/error.h"
#include "neuromod/nn/libtorch.h"
#include "neuromod/rl/sac/replay_buffer.h"
#include "neuromod/rl/sac/rlkit_mlp.h"
#include "neuromod/rl/sac/sac_losses.h"
#include "neuromod/rl/sac/tanh_gaussian_policy.h"

namespace neuromod::rl::sac {
namespace {
namespace sac_test {

at::Generator Gen(uint64_t seed) { return at::make_generator<at::CPUGeneratorImpl>(seed); }
torch::Tensor T(std::vector<float> v, std::vector<int64_t> shape) {
  return torch::tensor(v).reshape(shape);
}

TEST(ReplayBuffer, WrapsAroundOverwritingTheOldest) {
  ReplayBuffer buffer(2, 1, 3);
  for (int t = 0; t < 5; ++t) {
    const std::vector<float> obs = {float(t), float(10 * t)}, next = {float(t + 1), 0.0f};
    const std::vector<float> action = {float(-t)};
    buffer.Add(obs, action, 0.5f * t, t == 4, next);
  }
  // Rows after 5 adds into 3 slots: slot 0 = t3, slot 1 = t4, slot 2 = t2; top = 5 mod 3 = 2.
  EXPECT_EQ(buffer.size(), 3);
  EXPECT_EQ(buffer.top(), 2);
  EXPECT_EQ(buffer.obs(0)[0], 3.0f);
  EXPECT_EQ(buffer.obs(1)[1], 40.0f);
  EXPECT_EQ(buffer.obs(2)[0], 2.0f);
  EXPECT_EQ(buffer.action(1)[0], -4.0f);
  EXPECT_EQ(buffer.reward(0), 1.5f);
  EXPECT_EQ(buffer.terminal(1), 1.0f);
  EXPECT_EQ(buffer.next_obs(2)[0], 3.0f);
  // Gather rows in the order asked.
  const std::vector<int64_t> idx = {2, 0};
  std::vector<float> obs(4), act(2), rew(2), term(2), next(4);
  buffer.Gather(idx, obs.data(), act.data(), rew.data(), term.data(), next.data());
  EXPECT_EQ(obs, (std::vector<float>{2, 20, 3, 30}));
  EXPECT_EQ(rew, (std::vector<float>{1.0f, 1.5f}));
  // Sampling stays inside [0, size) and uses every row.
  Rng rng(1);
  std::vector<int64_t> sample(300);
  buffer.SampleIndices(rng, sample);
  int counts[3] = {0, 0, 0};
  for (auto i : sample) {
    ASSERT_GE(i, 0);
    ASSERT_LT(i, 3);
    ++counts[i];
  }
  for (int c : counts) EXPECT_GT(c, 60);
  buffer.Clear();
  EXPECT_EQ(buffer.size(), 0);
  EXPECT_THROW(buffer.SampleIndices(rng, sample), UsageError);
}

TEST(ReplayBuffer, CheckpointRoundTrip) {
  ReplayBuffer a(2, 1, 4), b(2, 1, 4);
  for (int t = 0; t < 6; ++t) {
    const std::vector<float> obs = {float(t), 1.0f}, action = {0.5f};
    a.Add(obs, action, float(t), false, obs);
  }
  std::stringstream stream;
  a.Save(stream);
  b.Load(stream);
  EXPECT_EQ(b.size(), 4);
  EXPECT_EQ(b.top(), a.top());
  for (int i = 0; i < 4; ++i) EXPECT_EQ(b.obs(i)[0], a.obs(i)[0]);
  ReplayBuffer wrong(3, 1, 4);
  std::stringstream again;
  a.Save(again);
  EXPECT_THROW(wrong.Load(again), RuntimeFailure);
}

TEST(RlkitInit, FaninBoundIsOneOverSqrtOutFeaturesAndBiasesArePointOne) {
  RlkitMlp mlp(RlkitMlpOptions(20, 1).hidden_sizes({300, 50}), Gen(3));
  const auto& fc0 = mlp->hidden()[0];
  // weight [300, 20]: bound 1/√300 = 0.0577 (rlkit's quirk), not 1/√20 = 0.224.
  const double bound0 = 1.0 / std::sqrt(300.0);
  EXPECT_LE(fc0->weight.abs().max().item<double>(), bound0);
  EXPECT_GT(fc0->weight.abs().max().item<double>(), 0.99 * bound0);
  EXPECT_TRUE(torch::all(fc0->bias == 0.1f).item<bool>());
  const auto& fc1 = mlp->hidden()[1];  // weight [50, 300]: bound 1/√50
  EXPECT_LE(fc1->weight.abs().max().item<double>(), 1.0 / std::sqrt(50.0));
  EXPECT_GT(fc1->weight.abs().max().item<double>(), 0.99 / std::sqrt(50.0));
  EXPECT_LE(mlp->last()->weight.abs().max().item<double>(), 3e-3);
  EXPECT_LE(mlp->last()->bias.abs().max().item<double>(), 3e-3);
  // The same generator seed gives the same network.
  RlkitMlp again(RlkitMlpOptions(20, 1).hidden_sizes({300, 50}), Gen(3));
  EXPECT_TRUE(torch::equal(again->hidden()[1]->weight, fc1->weight));
}

TEST(TanhGaussian, LogProbIncludesTheTanhCorrection) {
  // Two dimensions: (u, μ, log σ) = (0.5, 0, 0) and (−1, 0.5, log 2). Per dimension
  // log N(u; μ, σ) − log(1 − tanh(u)² + 1e-6):
  //   dim 0: −0.125 − 0.918939 − (−0.240228) = −0.803711
  //   dim 1: −(1.5²)/(2·4) − log 2 − 0.918939 − log(1 − tanh(1)² + 1e-6) = −1.025776
  const auto u = T({0.5f, -1.0f}, {1, 2});
  const auto mean = T({0.0f, 0.5f}, {1, 2});
  const auto log_std = T({0.0f, float(std::log(2.0))}, {1, 2});
  const auto log_prob = TanhGaussianLogProb(u, mean, log_std);
  ASSERT_EQ(log_prob.sizes(), (std::vector<int64_t>{1, 1}));
  EXPECT_NEAR(log_prob.item<double>(), -1.829487224721201, 1e-5);
}

TEST(TanhGaussian, ForwardClampsLogStdAndReparameterises) {
  TanhGaussianPolicy policy(TanhGaussianPolicyOptions(4, 2).hidden_sizes({8}), Gen(1));
  // Heads are U(±1e-3).
  for (const auto& p : policy->named_parameters()) {
    if (p.key().rfind("last_fc", 0) == 0) {
      EXPECT_LE(p.value().abs().max().item<double>(), 1e-3);
    }
  }
  auto obs = torch::ones({3, 4});
  auto gen = Gen(7);
  const auto out = policy->forward(obs, gen);
  // u = μ + σ ε with ε the generator's normals.
  auto gen2 = Gen(7);
  const auto eps = at::normal(0.0, 1.0, {3, 2}, gen2, torch::TensorOptions().dtype(torch::kFloat));
  EXPECT_TRUE(torch::allclose(out.pre_tanh, out.mean + torch::exp(out.log_std) * eps));
  EXPECT_TRUE(torch::allclose(out.action, torch::tanh(out.pre_tanh)));
  EXPECT_TRUE(
      torch::allclose(out.log_prob, TanhGaussianLogProb(out.pre_tanh, out.mean, out.log_std)));
  const auto det = policy->forward(obs, gen, /*deterministic=*/true);
  EXPECT_TRUE(torch::allclose(det.action, torch::tanh(det.mean)));
  EXPECT_FALSE(det.log_prob.defined());
  // Clamp: a log-std head biased to +10 gives 2, to −30 gives −20.
  for (const auto& p : policy->named_parameters()) {
    torch::NoGradGuard no_grad;
    if (p.key() == "last_fc_log_std.bias") p.value().fill_(10.0);
  }
  EXPECT_TRUE(torch::all(policy->forward(obs, gen).log_std == 2.0f).item<bool>());
  for (const auto& p : policy->named_parameters()) {
    torch::NoGradGuard no_grad;
    if (p.key() == "last_fc_log_std.bias") p.value().fill_(-30.0);
  }
  EXPECT_TRUE(torch::all(policy->forward(obs, gen).log_std == -20.0f).item<bool>());
}

TEST(SacLosses, HandBuiltBatch) {
  // Q target: r = (1, 2), done = (0, 1), V̄(s') = (10, 20), scale 5, γ 0.99:
  //   y = (5 + 0.99·10, 10 + 0) = (14.9, 10).
  const auto y = QTarget(T({1, 2}, {2, 1}), T({0, 1}, {2, 1}), T({10, 20}, {2, 1}), 5.0, 0.99);
  EXPECT_NEAR(y[0][0].item<double>(), 14.9, 1e-5);
  EXPECT_NEAR(y[1][0].item<double>(), 10.0, 1e-6);
  // Twin Q: q1 = (1, 2), q2 = (3, 0), y = (2, 2): mean(1, 0) + mean(1, 4) = 0.5 + 2.5 = 3.
  const auto q1 = T({1, 2}, {2, 1}), q2 = T({3, 0}, {2, 1});
  EXPECT_NEAR(TwinQLoss(q1, q2, T({2, 2}, {2, 1})).item<double>(), 3.0, 1e-6);
  // The clipped double-Q uses the minimum: (1, 0).
  const auto min_q = torch::min(q1, q2);
  EXPECT_TRUE(torch::equal(min_q, T({1, 0}, {2, 1})));
  // V target = min Q − log π = (1 − 0.5, 0 + 0.5) = (0.5, 0.5); V = (1, 1): loss 0.25.
  const auto log_pi = T({0.5f, -0.5f}, {2, 1});
  const auto v_target = VTarget(min_q, log_pi);
  EXPECT_TRUE(torch::allclose(v_target, T({0.5f, 0.5f}, {2, 1})));
  EXPECT_NEAR(VLoss(T({1, 1}, {2, 1}), v_target).item<double>(), 0.25, 1e-6);
  // Policy: entropy term mean(log π − min Q) = mean(−0.5, −0.5) = −0.5; μ = (1, 2),
  // log σ = (0.5, −1): 1e-3·mean(1, 4) = 2.5e-3 and 1e-3·mean(0.25, 1) = 6.25e-4.
  const auto terms = PolicyLoss(log_pi, min_q, T({1, 2}, {1, 2}), T({0.5f, -1.0f}, {1, 2}));
  EXPECT_NEAR(terms.entropy_term.item<double>(), -0.5, 1e-6);
  EXPECT_NEAR(terms.mean_reg.item<double>(), 2.5e-3, 1e-9);
  EXPECT_NEAR(terms.std_reg.item<double>(), 6.25e-4, 1e-9);
  EXPECT_NEAR(terms.total.item<double>(), -0.496875, 1e-6);
  // The entropy term's gradient: ∂/∂log π = 1/2 per sample, ∂/∂min Q = −1/2.
  auto lp = log_pi.clone().requires_grad_(true);
  auto mq = min_q.clone().requires_grad_(true);
  PolicyLoss(lp, mq, T({0, 0}, {1, 2}), T({0, 0}, {1, 2})).total.backward();
  EXPECT_TRUE(torch::allclose(lp.grad(), torch::full({2, 1}, 0.5f)));
  EXPECT_TRUE(torch::allclose(mq.grad(), torch::full({2, 1}, -0.5f)));
}

TEST(SacLosses, SoftTargetUpdateIsPolyakAveraging) {
  torch::nn::Linear source(2, 1), target(2, 1);
  {
    torch::NoGradGuard no_grad;
    source->weight.fill_(1.0);
    source->bias.fill_(2.0);
    target->weight.fill_(0.0);
    target->bias.fill_(-2.0);
  }
  SoftUpdate(*source, *target, 0.005);
  // 0.995·0 + 0.005·1 = 0.005; 0.995·(−2) + 0.005·2 = −1.98.
  EXPECT_NEAR(target->weight[0][0].item<double>(), 0.005, 1e-7);
  EXPECT_NEAR(target->bias[0].item<double>(), -1.98, 1e-6);
  HardUpdate(*source, *target);
  EXPECT_EQ(target->bias[0].item<float>(), 2.0f);
}

// PEARL's neuromodulated actor (nm_oyster NMTanhGaussianPolicy on NMMlp): parameter names,
// rlkit initialisation of the three sub-layers, the soft-gated forward pass by hand, and the
// gate's gradients against central finite differences.
TEST(NMActor, StructureAndRlkitInitialisation) {
  TanhGaussianPolicy policy(TanhGaussianPolicyOptions(7, 2).hidden_sizes({16, 9}).nm_size(4),
                            Gen(3));
  EXPECT_TRUE(policy->neuromodulated());
  ASSERT_EQ(policy->nm_hidden().size(), 2u);
  const auto named = policy->named_parameters();
  for (const char* key : {"fc0.std.weight", "fc0.in_nm.weight", "fc0.out_nm.bias", "fc1.std.weight",
                          "last_fc.weight", "last_fc_log_std.bias"}) {
    EXPECT_TRUE(named.contains(key)) << key;
  }
  // fanin_init bound 1/sqrt(size(0)): W_s [16, 7] → 1/4, W_g [4, 7] → 1/2, W_m [16, 4] → 1/4.
  auto max_abs = [&](const char* key) { return named[key].abs().max().item<double>(); };
  EXPECT_LE(max_abs("fc0.std.weight"), 0.25);
  EXPECT_GT(max_abs("fc0.std.weight"), 0.15);  // not a narrower init
  EXPECT_LE(max_abs("fc0.in_nm.weight"), 0.5);
  EXPECT_GT(max_abs("fc0.in_nm.weight"), 0.25);
  EXPECT_LE(max_abs("fc0.out_nm.weight"), 0.25);
  // fc1: W_s [9, 16] → 1/3, W_g [4, 16] → 1/2, W_m [9, 4] → 1/3.
  EXPECT_LE(max_abs("fc1.std.weight"), 1.0 / 3.0);
  EXPECT_LE(max_abs("fc1.out_nm.weight"), 1.0 / 3.0);
  for (const char* bias : {"fc0.std.bias", "fc0.in_nm.bias", "fc0.out_nm.bias", "fc1.std.bias",
                           "fc1.in_nm.bias", "fc1.out_nm.bias"}) {
    EXPECT_TRUE(torch::all(named[bias] == 0.1f).item<bool>()) << bias;
  }
  EXPECT_LE(max_abs("last_fc.weight"), 1e-3);
  EXPECT_LE(max_abs("last_fc_log_std.bias"), 1e-3);
  // The standard actor of the same shape has no NM sub-layers.
  TanhGaussianPolicy standard(TanhGaussianPolicyOptions(7, 2).hidden_sizes({16, 9}), Gen(3));
  EXPECT_FALSE(standard->neuromodulated());
  EXPECT_TRUE(standard->named_parameters().contains("fc0.weight"));
}

TEST(NMActor, SoftGatedTrunkByHand) {
  TanhGaussianPolicy policy(TanhGaussianPolicyOptions(2, 1).hidden_sizes({2}).nm_size(1), Gen(0));
  auto& layer = policy->nm_hidden()[0];
  {
    torch::NoGradGuard no_grad;
    layer->std_layer->weight.copy_(T({1, 0, 0, 1}, {2, 2}));
    layer->std_layer->bias.fill_(0.0f);
    layer->in_nm->weight.copy_(T({1, 1}, {1, 2}));
    layer->in_nm->bias.fill_(0.0f);
    layer->out_nm->weight.copy_(T({1, -1}, {2, 1}));
    layer->out_nm->bias.fill_(0.0f);
  }
  // x = (1, 2): a = W_s x = (1, 2); h_m = ReLU(1 + 2) = 3; g = tanh(3, −3) = (0.9950548,
  // −0.9950548); y = ReLU(a ⊙ g) = ReLU(0.9950548, −1.9901097) = (0.9950548, 0).
  const torch::Tensor y = policy->Trunk(T({1, 2}, {1, 2}));
  EXPECT_NEAR(y[0][0].item<float>(), 0.9950548f, 1e-6);
  EXPECT_EQ(y[0][1].item<float>(), 0.0f);
}

TEST(NMActor, GateGradientsMatchFiniteDifferences) {
  TanhGaussianPolicy policy(TanhGaussianPolicyOptions(3, 2).hidden_sizes({5, 5, 5}).nm_size(3),
                            Gen(11));
  policy->to(torch::kDouble);
  const torch::Tensor x =
      torch::tensor({0.3, -0.7, 1.1, -0.2, 0.5, 0.9}, torch::kDouble).reshape({2, 3});
  const torch::Tensor weights = torch::tensor({1.0, -2.0}, torch::kDouble);
  at::Generator g = Gen(0);
  // A scalar of the deterministic outputs: Σ mean·w + Σ log σ (both heads on the NM trunk).
  auto objective = [&] {
    const TanhGaussianOutput out = policy->forward(x, g, /*deterministic=*/true);
    return (out.mean * weights).sum() + out.log_std.sum();
  };
  policy->zero_grad();
  objective().backward();
  const auto named = policy->named_parameters();
  int checked = 0;
  for (const char* key : {"fc0.in_nm.weight", "fc1.out_nm.weight", "fc2.out_nm.bias",
                          "fc1.in_nm.bias", "fc0.std.weight"}) {
    torch::Tensor p = named[key];
    const torch::Tensor grad = p.grad().clone();
    EXPECT_GT(grad.abs().max().item<double>(), 0.0) << key << ": the soft gate passes gradients";
    auto flat = p.view({-1});
    for (int64_t i = 0; i < flat.numel(); ++i) {
      const double h = 1e-6, saved = flat[i].item<double>();
      torch::NoGradGuard no_grad;
      flat[i] = saved + h;
      const double up = objective().item<double>();
      flat[i] = saved - h;
      const double down = objective().item<double>();
      flat[i] = saved;
      EXPECT_NEAR(grad.view({-1})[i].item<double>(), (up - down) / (2 * h), 1e-6) << key << i;
      ++checked;
    }
  }
  EXPECT_GT(checked, 40);
}

}  // namespace sac_test
}  // namespace
}  // namespace neuromod::rl::sac
