#include "neuromod/rl/recurrent/recurrent_ppo.h"

#include <gtest/gtest.h>

#include <cmath>

#include "neuromod/nn/libtorch.h"

namespace neuromod::rl {
namespace {
namespace recurrent_ppo_test {

at::Generator Gen(uint64_t seed) { return at::make_generator<at::CPUGeneratorImpl>(seed); }

// A 1-input, 1-unit GRU with hand-set weights (PyTorch's gate order r, z, n) and the heads zeroed
// except their biases.
GruActorCritic HandNet() {
  GruActorCritic net(GruActorCriticOptions(1, 3).hidden_size(1), Gen(0));
  torch::NoGradGuard no_grad;
  net->gru->weight_ih.copy_(torch::tensor({0.5f, 1.0f, 2.0f}).reshape({3, 1}));
  net->gru->weight_hh.copy_(torch::tensor({-1.0f, 0.5f, 1.0f}).reshape({3, 1}));
  net->gru->bias_ih.copy_(torch::tensor({0.1f, 0.0f, 0.0f}));
  net->gru->bias_hh.copy_(torch::tensor({0.0f, 0.0f, 0.5f}));
  net->policy->weight.zero_();
  net->policy->bias.copy_(torch::tensor({0.0f, 0.0f, static_cast<float>(std::log(2.0))}));
  net->value->weight.zero_();
  net->value->bias.fill_(0.5f);
  return net;
}

TEST(GruActorCritic, StepMatchesHandComputedGates) {
  GruActorCritic net = HandNet();
  // x = 1, h = 0.5:
  //   r = σ(0.5·1 + 0.1 − 1·0.5) = σ(0.1) = 0.524979
  //   z = σ(1·1 + 0.5·0.5) = σ(1.25) = 0.777300
  //   n = tanh(2·1 + r·(1·0.5 + 0.5)) = tanh(2.524979) = 0.987262
  //   h' = (1 − z)·n + z·0.5 = 0.608513
  const RecurrentOutput out = net->Step(torch::ones({1, 1}), torch::full({1, 1}, 0.5f));
  EXPECT_NEAR(out.hidden.item<float>(), 0.608513f, 1e-5);
  // Heads: logits = bias (0, 0, ln 2), value = 0.5.
  EXPECT_NEAR(out.logits[0][2].item<float>(), std::log(2.0f), 1e-6);
  EXPECT_FLOAT_EQ(out.values[0].item<float>(), 0.5f);
  // A second step, x = −1 from h = 0.608513:
  //   r = σ(−0.5 + 0.1 − 0.608513), z = σ(−1 + 0.304257),
  //   n = tanh(−2 + r·(0.608513 + 0.5)), h'' = (1 − z)·n + z·h = −0.421968
  const RecurrentOutput second = net->Step(-torch::ones({1, 1}), out.hidden);
  EXPECT_NEAR(second.hidden.item<float>(), -0.421968f, 1e-5);
}

TEST(GruActorCritic, StartsMaskEqualsSeparateUnrolls) {
  at::Generator g = Gen(5);
  GruActorCritic net(GruActorCriticOptions(4, 3).hidden_size(6).policy_init_scale(1.0), g);
  const torch::Tensor x = torch::randn({5, 2, 4}, g);
  const torch::Tensor h0 = torch::randn({2, 6}, g);
  torch::Tensor starts = torch::zeros({5, 2});
  starts[3][1] = 1.0f;  // stream 1 begins a new sequence at step 3
  const RecurrentOutput joint = net->Unroll(x, h0, starts);
  // Stream 0 is one sequence from h0; stream 1 is steps 0..2 from h0, then steps 3..4 from zero.
  const RecurrentOutput a = net->Unroll(x.slice(1, 0, 1), h0.slice(0, 0, 1), torch::zeros({5, 1}));
  const RecurrentOutput b1 =
      net->Unroll(x.slice(0, 0, 3).slice(1, 1, 2), h0.slice(0, 1, 2), torch::zeros({3, 1}));
  const RecurrentOutput b2 =
      net->Unroll(x.slice(0, 3, 5).slice(1, 1, 2), torch::zeros({1, 6}), torch::zeros({2, 1}));
  EXPECT_TRUE(torch::allclose(joint.logits.slice(1, 0, 1), a.logits));
  EXPECT_TRUE(torch::allclose(joint.values.slice(0, 0, 3).slice(1, 1, 2), b1.values));
  EXPECT_TRUE(torch::allclose(joint.values.slice(0, 3, 5).slice(1, 1, 2), b2.values));
  EXPECT_TRUE(torch::allclose(joint.hidden.slice(0, 1, 2), b2.hidden));
  // Without the reset the second sequence's outputs differ (the mask matters).
  const RecurrentOutput carried =
      net->Unroll(x.slice(1, 1, 2), h0.slice(0, 1, 2), torch::zeros({5, 1}));
  EXPECT_FALSE(
      torch::allclose(joint.values.slice(0, 3, 5).slice(1, 1, 2), carried.values.slice(0, 3, 5)));
}

TEST(RecurrentPpo, TargetsAreGaeAcrossEpisodesWithinASequence) {
  RecurrentRollout r(3, 1, 1, 1);
  // rewards (0, 1, 0); the sequence ends at step 1, a new one runs on; V = 0.5 everywhere.
  r.rewards = torch::tensor({0.0f, 1.0f, 0.0f}).reshape({3, 1});
  r.continues = torch::tensor({1.0f, 0.0f, 1.0f}).reshape({3, 1});
  r.values = torch::full({4, 1}, 0.5f);
  RecurrentPpoOptions o;
  o.gamma = 0.9;
  o.gae_lambda = 0.5;
  const RecurrentTargets t = ComputeRecurrentTargets(r, o);
  // R_2 = 0 + 0.9·0.5 = 0.45; R_1 = 1 (the sequence ends); R_0 = 0 + 0.9·R_1 = 0.9.
  EXPECT_NEAR(t.returns[0][0].item<float>(), 0.9f, 1e-6);
  EXPECT_NEAR(t.returns[1][0].item<float>(), 1.0f, 1e-6);
  EXPECT_NEAR(t.returns[2][0].item<float>(), 0.45f, 1e-6);
  // δ = (−0.05, 0.5, −0.05); A_2 = −0.05, A_1 = 0.5, A_0 = −0.05 + 0.9·0.5·0.5 = 0.175;
  // normalised by mean 0.208333 and unbiased std 0.276511: (−0.120550, 1.054810, −0.934261).
  EXPECT_NEAR(t.advantages[0][0].item<float>(), -0.120550f, 1e-5);
  EXPECT_NEAR(t.advantages[1][0].item<float>(), 1.054810f, 1e-5);
  EXPECT_NEAR(t.advantages[2][0].item<float>(), -0.934261f, 1e-5);
}

TEST(RecurrentPpo, LossOnAHandBatch) {
  GruActorCritic net = HandNet();  // π = (0.25, 0.25, 0.5) and V = 0.5 whatever the input
  RecurrentRollout r(2, 1, 1, 1);
  r.actions = torch::tensor({int64_t{2}, int64_t{0}}).reshape({2, 1});
  r.log_probs = torch::tensor({std::log(0.5f), std::log(0.2f)}).reshape({2, 1});
  RecurrentTargets t{torch::ones({2, 1}), torch::tensor({1.0f, -1.0f}).reshape({2, 1})};
  RecurrentPpoOptions o;  // clip 0.2, c_H 0.01, c_V 0.5
  const PpoLossValues f = RecurrentPpoLossAndBackward(*net, r, t, torch::tensor({int64_t{0}}), o);
  // ρ = (0.5/0.5, 0.25/0.2) = (1, 1.25); A = (1, −1):
  //   min(1·1, 1·1) = 1; min(1.25·−1, 1.2·−1) = −1.25 → policy = −(1 − 1.25)/2 = 0.125.
  EXPECT_NEAR(f.policy, 0.125, 1e-6);
  // H = −(2·0.25·ln 0.25 + 0.5·ln 0.5) = 1.039721.
  EXPECT_NEAR(f.entropy, 1.039721, 1e-6);
  // 0.5·mean((1 − 0.5)²) = 0.125.
  EXPECT_NEAR(f.value, 0.125, 1e-6);
  // 0.125 − 0.01·1.039721 + 0.5·0.125 = 0.177103.
  EXPECT_NEAR(f.total, 0.177103, 1e-6);
  // ∂total/∂b_value = c_V·mean(V − R) = 0.5·(−0.5) = −0.25.
  EXPECT_NEAR(net->value->bias.grad().item<float>(), -0.25f, 1e-6);
}

TEST(RecurrentPpo, UpdateIsDeterministicAndChangesTheParameters) {
  auto run = [] {
    torch::NoGradGuard guard;
    GruActorCritic net(GruActorCriticOptions(2, 3).hidden_size(4), Gen(7));
    RecurrentRollout r(6, 4, 2, 4);
    auto g = Gen(3);
    r.inputs.uniform_(-1, 1, g);
    r.rewards.uniform_(0, 1, g);
    r.actions.random_(0, 3, g);
    r.log_probs.fill_(std::log(1.0f / 3.0f));
    return std::make_pair(net, r);
  };
  auto [net_a, rollout_a] = run();
  auto [net_b, rollout_b] = run();
  const torch::Tensor before = torch::cat({net_a->policy->weight.flatten().clone()});
  RecurrentPpo a(net_a, RecurrentPpoOptions{}, Gen(1));
  RecurrentPpo b(net_b, RecurrentPpoOptions{}, Gen(1));
  a.Update(rollout_a);
  b.Update(rollout_b);
  EXPECT_FALSE(torch::equal(before, net_a->policy->weight.flatten()));
  for (size_t i = 0; i < net_a->parameters().size(); ++i) {
    EXPECT_TRUE(torch::equal(net_a->parameters()[i], net_b->parameters()[i]));
  }
}

}  // namespace recurrent_ppo_test
}  // namespace
}  // namespace neuromod::rl
