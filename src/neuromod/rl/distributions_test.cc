#include "neuromod/rl/distributions.h"

#include <gtest/gtest.h>

#include <cmath>

#include "neuromod/nn/libtorch.h"

namespace neuromod::rl {
namespace {
namespace distributions_test {

constexpr double kHalfLogTwoPi = 0.91893853320467274;

torch::Tensor T(std::vector<double> v) { return torch::tensor(v, torch::kFloat64); }

TEST(Distributions, CategoricalLogProbEntropyAndKl) {
  // logits log[1, 2, 3] → p = [1/6, 1/3, 1/2].
  const auto p = ActionDistribution::Categorical(torch::log(T({1, 2, 3})).unsqueeze(0));
  EXPECT_NEAR(p.LogProb(torch::tensor({2}, torch::kLong)).item<double>(), std::log(0.5), 1e-12);
  EXPECT_NEAR(p.LogProb(torch::tensor({0}, torch::kLong)).item<double>(), std::log(1.0 / 6), 1e-12);
  // H = −(1/6 log 1/6 + 1/3 log 1/3 + 1/2 log 1/2) = 1.0114042647
  EXPECT_NEAR(p.Entropy().item<double>(), 1.0114042647073518, 1e-12);
  // KL(p ‖ uniform) = log 3 − H(p) = 0.0872080240
  const auto q = ActionDistribution::Categorical(T({0, 0, 0}).unsqueeze(0));
  EXPECT_NEAR(KlDivergence(p, q).item<double>(), 0.087208023960758, 1e-12);
  EXPECT_NEAR(KlDivergence(p, p).item<double>(), 0.0, 1e-15);
}

TEST(Distributions, GaussianLogProbSummedOverDimensions) {
  // μ = [0, 1], σ = [1, 2], a = [1, −1]:
  // dim 0: −1/2 − 0 − ½log2π;  dim 1: −4/8 − log 2 − ½log2π;  sum −3.5310242470
  const auto d = ActionDistribution::Gaussian(T({0, 1}).unsqueeze(0), T({0, std::log(2.0)}));
  const double expected = -0.5 - kHalfLogTwoPi + (-0.5 - std::log(2.0) - kHalfLogTwoPi);
  EXPECT_NEAR(d.LogProb(T({1, -1}).unsqueeze(0)).item<double>(), expected, 1e-12);
  EXPECT_NEAR(expected, -3.531024247, 1e-9);
  // Entropy Σ_d (½ + ½log2π + log σ_d) = 1 + 2·0.9189385 + log 2
  EXPECT_NEAR(d.Entropy().item<double>(), 1.0 + 2 * kHalfLogTwoPi + std::log(2.0), 1e-12);
}

TEST(Distributions, GaussianKlPerDimensionClosedForm) {
  // p: μ = [0, 1], σ = [1, 2]; q: μ = [1, 1], σ = [2, 1].
  // dim 0: log 2 + (1 + 1)/8 − ½ = 0.4431471806;  dim 1: log ½ + (4 + 0)/2 − ½ = 0.8068528194
  const auto p = ActionDistribution::Gaussian(T({0, 1}).unsqueeze(0), T({0, std::log(2.0)}));
  const auto q = ActionDistribution::Gaussian(T({1, 1}).unsqueeze(0), T({std::log(2.0), 0}));
  const auto kl = KlDivergence(p, q);
  ASSERT_EQ(kl.sizes(), (std::vector<int64_t>{1, 2}));
  EXPECT_NEAR(kl[0][0].item<double>(), std::log(2.0) + 0.25 - 0.5, 1e-12);
  EXPECT_NEAR(kl[0][1].item<double>(), -std::log(2.0) + 2.0 - 0.5, 1e-12);
}

TEST(Distributions, KlAgainstADetachedCopyHasZeroGradient) {
  auto logits = T({0.3, -1.2, 2.0}).unsqueeze(0).requires_grad_(true);
  const auto p = ActionDistribution::Categorical(logits);
  const auto kl = KlDivergence(p, p.Detached()).sum();
  EXPECT_FALSE(p.Detached().logits.requires_grad());
  const auto g = torch::autograd::grad({kl}, {logits})[0];
  EXPECT_LT(g.abs().max().item<double>(), 1e-15);
}

TEST(Distributions, WeightedTimeMeanIsTheReferenceReduction) {
  // x [T=3, B=2]; the third step of trajectory 0 is padding.
  const auto x = T({1, 2, 3, 4, 5, 6}).reshape({3, 2});
  const auto mask = T({1, 1, 1, 1, 0, 1}).reshape({3, 2});
  // trajectory 0: (1 + 3)/2 = 2; trajectory 1: (2 + 4 + 6)/3 = 4; mean 3
  EXPECT_NEAR(WeightedTimeMean(x, mask).item<double>(), 3.0, 1e-12);
  // [T, B, A = 2] with the second dimension 10x: mean of {2, 20, 4, 40} = 16.5 (averaged over A)
  const auto x3 = torch::stack({x, 10 * x}, 2);
  EXPECT_NEAR(WeightedTimeMean(x3, mask).item<double>(), 16.5, 1e-12);
}

}  // namespace distributions_test
}  // namespace
}  // namespace neuromod::rl
