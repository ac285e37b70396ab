#include <ATen/CPUGeneratorImpl.h>
#include <gtest/gtest.h>

#include <cmath>

#include "neuromod/nn/libtorch.h"
#include "neuromod/nn/mask_ops.h"
#include "neuromod/nn/masked_conv2d.h"
#include "neuromod/nn/masked_linear.h"

namespace neuromod::nn {
namespace {
namespace masked_layer_test {

at::Generator Gen(uint64_t seed) { return at::make_generator<at::CPUGeneratorImpl>(seed); }

MaskedLinear Layer(int in, int out, int tasks, MaskCombination c, uint64_t seed = 1,
                   MaskType type = MaskType::kBinary) {
  return MaskedLinear(MaskedLinearOptions(in, out).mask(
                          MaskedLayerOptions().num_tasks(tasks).combination(c).mask_type(type)),
                      Gen(seed));
}

TEST(MaskOps, ThresholdTiesGoToOne) {
  const auto s = torch::tensor({-0.5f, 0.0f, 0.25f, -0.0f});
  const auto m = ThresholdMask(s, MaskType::kBinary);
  EXPECT_TRUE(torch::equal(m, torch::tensor({0.0f, 1.0f, 1.0f, 1.0f})));
  const auto strict = ThresholdMask(s, MaskType::kBinary, /*strict=*/true);
  EXPECT_TRUE(torch::equal(strict, torch::tensor({0.0f, 0.0f, 1.0f, 0.0f})));
  const auto cont = ThresholdMask(s, MaskType::kContinuous);
  EXPECT_TRUE(torch::equal(cont, torch::tensor({0.0f, 0.0f, 0.25f, -0.0f})));
}

TEST(MaskOps, InitialCoefficients) {
  EXPECT_TRUE(InitialCoefficients(MaskCombination::kRandom, 3).empty());
  const auto lc = InitialCoefficients(MaskCombination::kLinear, 3);
  ASSERT_EQ(lc.size(), 4u);
  for (double b : lc) EXPECT_DOUBLE_EQ(b, 0.25);
  const auto blc = InitialCoefficients(MaskCombination::kBalancedLinear, 4);
  ASSERT_EQ(blc.size(), 5u);
  for (int j = 0; j < 4; ++j) EXPECT_DOUBLE_EQ(blc[static_cast<size_t>(j)], std::log(0.125));
  EXPECT_DOUBLE_EQ(blc[4], std::log(0.5));
}

TEST(MaskOps, StorageBytesAndHamming) {
  EXPECT_EQ(MaskStorageBytes(152 * 200, MaskType::kBinary), 3800);
  EXPECT_EQ(MaskStorageBytes(9, MaskType::kBinary), 2);
  EXPECT_EQ(MaskStorageBytes(9, MaskType::kContinuous), 36);
  const auto a = torch::tensor({1.0f, 0.0f, 1.0f, 1.0f, 0.0f, 0.0f, 0.0f, 0.0f, 1.0f});
  const auto b = torch::tensor({1.0f, 1.0f, 0.0f, 1.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f});
  EXPECT_EQ(HammingDistance(a, b), 3);
  const auto packed = PackBits(a);
  ASSERT_EQ(packed.size(), 2u);
  EXPECT_EQ(packed[0], 0b00001101);
  EXPECT_EQ(packed[1], 0b1);
}

TEST(MaskedLinear, SignedConstantBackboneAndScoreInit) {
  auto layer = Layer(16, 4, 3, MaskCombination::kRandom, 7);
  const double c = std::sqrt(2.0 / 16.0);
  const auto w = layer->weight();
  EXPECT_FALSE(w.requires_grad());
  EXPECT_TRUE(torch::allclose(w.abs(), torch::full_like(w, c)));
  // Same draws in the same order: W0, S_0, S_1, S_2 from U(±1/4).
  auto g = Gen(7);
  const auto w0 = torch::empty({4, 16}).uniform_(-0.25, 0.25, g);
  EXPECT_TRUE(torch::equal(w, w0.sign() * c));
  for (int t = 0; t < 3; ++t) {
    const auto s = torch::empty({4, 16}).uniform_(-0.25, 0.25, g);
    EXPECT_TRUE(torch::equal(layer->scores()[static_cast<size_t>(t)], s));
  }
}

TEST(MaskedLinear, ForwardUsesThresholdedBackbone) {
  auto layer = Layer(3, 2, 2, MaskCombination::kRandom);
  {
    torch::NoGradGuard ng;
    layer->scores()[1].copy_(torch::tensor({{0.1f, -0.1f, 0.0f}, {-0.2f, 0.3f, -0.3f}}));
  }
  layer->SetTask(1, true);
  const auto x = torch::tensor({{1.0f, 2.0f, 3.0f}});
  const auto w = layer->weight();
  const auto m = torch::tensor({{1.0f, 0.0f, 1.0f}, {0.0f, 1.0f, 0.0f}});
  const auto expected = torch::mm(x, (w * m).t());
  EXPECT_TRUE(torch::allclose(layer->forward(x), expected));
  torch::NoGradGuard ng;  // cached path gives the same
  EXPECT_TRUE(torch::allclose(layer->forward(x), expected));
}

TEST(MaskedLinear, StraightThroughGradientIsUpstreamTimesWeight) {
  for (MaskType type : {MaskType::kBinary, MaskType::kContinuous}) {
    auto layer = Layer(3, 2, 1, MaskCombination::kRandom, 3, type);
    const auto x = torch::tensor({{1.0f, -2.0f, 0.5f}, {0.5f, 1.0f, -1.0f}});
    const auto upstream = torch::tensor({{1.0f, 2.0f}, {-1.0f, 3.0f}});
    const auto y = layer->forward(x);
    (y * upstream).sum().backward();
    // ∂L/∂W_eff = upstreamᵀ · x; ∂L/∂S = that ⊙ W.
    const auto d_weff = torch::mm(upstream.t(), x);
    const auto expected = d_weff * layer->weight();
    ASSERT_TRUE(layer->scores()[0].grad().defined());
    EXPECT_TRUE(torch::allclose(layer->scores()[0].grad(), expected, 1e-6, 1e-6));
    EXPECT_FALSE(layer->weight().grad().defined());
  }
}

TEST(MaskedLinear, CombinationCoefficientsAtTaskStart) {
  for (auto c : {MaskCombination::kLinear, MaskCombination::kBalancedLinear}) {
    auto layer = Layer(4, 3, 4, c);
    layer->SetTask(0, true);
    EXPECT_FALSE(layer->UsesCombination());
    layer->EndTask();
    for (int t = 1; t < 4; ++t) {
      layer->SetTask(t, true);
      EXPECT_TRUE(layer->UsesCombination());
      const auto coeff = layer->Coefficients(t);
      ASSERT_EQ(coeff.size(), static_cast<size_t>(t) + 1);
      for (int j = 0; j <= t; ++j) {
        const double expected =
            c == MaskCombination::kLinear ? 1.0 / (t + 1) : (j == t ? 0.5 : 0.5 / t);
        EXPECT_NEAR(coeff[static_cast<size_t>(j)], expected, 1e-7);
      }
      layer->EndTask();
    }
  }
}

TEST(MaskedLinear, CombinedScoresGradientAndConsolidation) {
  auto layer = Layer(3, 2, 3, MaskCombination::kBalancedLinear, 11);
  layer->SetTask(0, true);
  layer->EndTask();
  layer->SetTask(1, true);
  layer->EndTask();
  layer->SetTask(2, true);
  const auto s0 = layer->scores()[0].detach().clone();
  const auto s1 = layer->scores()[1].detach().clone();
  const auto s2 = layer->scores()[2].detach().clone();
  const auto expected = 0.25 * s0 + 0.25 * s1 + 0.5 * s2;
  EXPECT_TRUE(torch::allclose(layer->EffectiveScores(), expected, 1e-6, 1e-7));
  const auto x = torch::tensor({{1.0f, 2.0f, -1.0f}});
  layer->forward(x).sum().backward();
  EXPECT_FALSE(layer->scores()[0].grad().defined());
  EXPECT_FALSE(layer->scores()[1].grad().defined());
  ASSERT_TRUE(layer->scores()[2].grad().defined());
  // dL/dS_2 = 0.5 · (dL/dW_eff ⊙ W), dL/dW_eff = 1ᵀx.
  const auto d_weff = torch::ones({2, 1}).mm(x);
  EXPECT_TRUE(torch::allclose(layer->scores()[2].grad(), 0.5 * d_weff * layer->weight()));
  // β gradient only in row 2, columns 0..2: dL/dβ_j = c_j (g_j − Σ_k c_k g_k), g_j = <G, S_j>.
  const auto G = d_weff * layer->weight();
  const double g0 = (G * s0).sum().item<double>(), g1 = (G * s1).sum().item<double>(),
               g2 = (G * s2).sum().item<double>();
  const double mean = 0.25 * g0 + 0.25 * g1 + 0.5 * g2;
  const auto bg = layer->beta().grad();
  EXPECT_NEAR(bg[2][0].item<double>(), 0.25 * (g0 - mean), 1e-5);
  EXPECT_NEAR(bg[2][1].item<double>(), 0.25 * (g1 - mean), 1e-5);
  EXPECT_NEAR(bg[2][2].item<double>(), 0.5 * (g2 - mean), 1e-5);
  EXPECT_EQ(bg[1].abs().sum().item<double>(), 0.0);
  layer->EndTask();
  EXPECT_TRUE(torch::allclose(layer->scores()[2], expected, 1e-6, 1e-7));
  EXPECT_TRUE(torch::equal(layer->scores()[0], s0));
  EXPECT_TRUE(torch::equal(layer->scores()[1], s1));
  EXPECT_FALSE(layer->UsesCombination());  // learned task now uses its own scores
  EXPECT_TRUE(torch::equal(layer->EffectiveScores(), layer->scores()[2]));
}

// The continuous mask of a Mask LC layer (thesis Eq. 5.3; reference `GetSubnetContinuous` over
// the softmax combination of `_forward_mask_linear_comb`) against the same maths written in plain
// LibTorch autograd: S_eff = Σ softmax(β)_j S_j (earlier S detached), M = S_eff·1[S_eff ≥ 0] with
// the straight-through gradient written as S_eff + (M − S_eff).detach(), y = x (W ⊙ M)ᵀ.
TEST(MaskedLinear, ContinuousCombinedMaskGradientMatchesAutograd) {
  for (auto c : {MaskCombination::kLinear, MaskCombination::kBalancedLinear}) {
    auto layer = Layer(5, 4, 3, c, 21, MaskType::kContinuous);
    layer->SetTask(0, true);
    layer->EndTask();
    layer->SetTask(1, true);
    layer->EndTask();
    layer->SetTask(2, true);
    {  // Move β off its initial value so the softmax is not uniform.
      torch::NoGradGuard no_grad;
      layer->beta()[2][0].add_(0.3f);
      layer->beta()[2][2].sub_(0.2f);
    }
    const auto x =
        torch::tensor({{1.0f, -2.0f, 0.5f, 0.25f, 3.0f}, {0.5f, 1.0f, -1.0f, 2.0f, 0.0f}});
    const auto upstream = torch::tensor({{1.0f, 2.0f, -0.5f, 1.5f}, {-1.0f, 3.0f, 0.25f, 0.0f}});
    (layer->forward(x) * upstream).sum().backward();
    // The reference computation on copies.
    auto beta = layer->beta().detach().clone().requires_grad_();
    auto own = layer->scores()[2].detach().clone().requires_grad_();
    const auto coeff = torch::softmax(beta[2].narrow(0, 0, 3), 0);
    const auto combined = coeff[0] * layer->scores()[0].detach() +
                          coeff[1] * layer->scores()[1].detach() + coeff[2] * own;
    const auto mask = combined * (combined >= 0).to(torch::kFloat);
    const auto straight_through = combined + (mask - combined).detach();
    const auto y = torch::mm(x, (layer->weight() * straight_through).t());
    (y * upstream).sum().backward();
    EXPECT_TRUE(torch::allclose(layer->forward(x), y.detach(), 1e-6, 1e-6));
    EXPECT_TRUE(torch::allclose(layer->scores()[2].grad(), own.grad(), 1e-5, 1e-6));
    EXPECT_TRUE(torch::allclose(layer->beta().grad(), beta.grad(), 1e-5, 1e-6));
    EXPECT_GT(own.grad().abs().sum().item<double>(), 0.0);
    // Negative combined scores are zero in the forward pass but still get the gradient
    // (straight-through, not the derivative of max(S, 0)).
    const auto negative = combined.detach() < 0;
    ASSERT_GT(negative.sum().item<int64_t>(), 0);
    EXPECT_GT(own.grad().masked_select(negative).abs().sum().item<double>(), 0.0);
  }
}

TEST(MaskedLinear, NoGradCacheFollowsScoreUpdates) {
  auto layer = Layer(3, 2, 2, MaskCombination::kRandom, 5);
  torch::NoGradGuard ng;
  const auto x = torch::ones({1, 3});
  const auto before = layer->forward(x).clone();
  layer->scores()[0].neg_();
  const auto after = layer->forward(x);
  EXPECT_TRUE(torch::allclose(after, torch::mm(x, (layer->weight() * layer->Mask(0)).t())));
  EXPECT_FALSE(torch::equal(before, after));
}

TEST(MaskedConv2d, FanInAndForward) {
  MaskedConv2d conv(MaskedConv2dOptions(2, 3, 3).stride(1), Gen(9));
  EXPECT_EQ(conv->fan_in(), 18);
  EXPECT_TRUE(
      torch::allclose(conv->weight().abs(), torch::full({3, 2, 3, 3}, std::sqrt(2.0 / 18))));
  const auto x = torch::randn({1, 2, 5, 5}, Gen(1));
  const auto expected = torch::conv2d(x, conv->weight() * conv->Mask(0));
  EXPECT_TRUE(torch::allclose(conv->forward(x), expected, 1e-5, 1e-6));
  EXPECT_EQ(conv->mask_bytes_per_task(), (54 + 7) / 8);
}

}  // namespace masked_layer_test
}  // namespace
}  // namespace neuromod::nn
