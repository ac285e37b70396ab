#include "neuromod/rl/gaussian/diagonal_gaussian.h"

#include <ATen/CPUGeneratorImpl.h>
#include <gtest/gtest.h>

#include <cmath>

#include "neuromod/nn/libtorch.h"

namespace neuromod::rl {
namespace {
namespace diagonal_gaussian_test {

// Hand-computed: μ = (0, 1), log σ = (0, ln 2), a = (1, 0).
//   dim 0: −½·1² − 0 − ½ln2π;  dim 1: −½·(−1/2)² − ln2 − ½ln2π.
TEST(DiagonalGaussian, LogProbMatchesHandComputedValue) {
  const auto mean = torch::tensor({{0.0f, 1.0f}});
  const auto log_std = torch::tensor({{0.0f, static_cast<float>(std::log(2.0))}});
  const auto a = torch::tensor({{1.0f, 0.0f}});
  const double half_log_2pi = 0.5 * std::log(2.0 * M_PI);
  const double expected = (-0.5 - half_log_2pi) + (-0.125 - std::log(2.0) - half_log_2pi);
  EXPECT_NEAR(GaussianLogProb(mean, log_std, a).item<double>(), expected, 1e-6);
  // Broadcast log σ [1, A] over a batch of 2: row 1 at the mean has only the normaliser.
  const auto mean2 = torch::tensor({{0.0f, 1.0f}, {0.0f, 1.0f}});
  const auto a2 = torch::tensor({{1.0f, 0.0f}, {0.0f, 1.0f}});
  const auto lp = GaussianLogProb(mean2, log_std, a2);
  ASSERT_EQ(lp.size(0), 2);
  EXPECT_NEAR(lp[1].item<double>(), -std::log(2.0) - 2 * half_log_2pi, 1e-6);
}

TEST(DiagonalGaussian, LogProbAgreesWithTheDensityAndItsGradient) {
  // log N(a; μ, σ) for one dimension, against the density written out.
  const double mu = 0.3, sigma = 0.7, x = -0.4;
  const double density =
      std::exp(-(x - mu) * (x - mu) / (2 * sigma * sigma)) / (sigma * std::sqrt(2 * M_PI));
  auto mean = torch::tensor({{static_cast<float>(mu)}}).requires_grad_();
  auto log_std = torch::tensor({{static_cast<float>(std::log(sigma))}}).requires_grad_();
  const auto lp = GaussianLogProb(mean, log_std, torch::tensor({{static_cast<float>(x)}}));
  EXPECT_NEAR(lp.item<double>(), std::log(density), 1e-5);
  lp.backward();
  // ∂/∂μ = (a − μ)/σ², ∂/∂log σ = (a − μ)²/σ² − 1.
  EXPECT_NEAR(mean.grad().item<double>(), (x - mu) / (sigma * sigma), 1e-4);
  EXPECT_NEAR(log_std.grad().item<double>(), (x - mu) * (x - mu) / (sigma * sigma) - 1, 1e-4);
}

TEST(DiagonalGaussian, EntropyMatchesHandComputedValue) {
  // H = Σ ½ + ½ln2π + log σ_k for log σ = (−0.5, 0.25).
  const auto h = GaussianEntropy(torch::tensor({{-0.5f, 0.25f}}));
  EXPECT_NEAR(h.item<double>(), 2 * (0.5 + 0.5 * std::log(2 * M_PI)) - 0.25, 1e-6);
}

TEST(DiagonalGaussian, SamplesHaveTheRequestedMomentsAndFollowTheGenerator) {
  auto g1 = at::make_generator<at::CPUGeneratorImpl>(7);
  auto g2 = at::make_generator<at::CPUGeneratorImpl>(7);
  const auto mean = torch::full({20000, 2}, 1.5f);
  const auto log_std = torch::tensor({{0.0f, static_cast<float>(std::log(0.5))}});
  const auto s = SampleGaussian(mean, log_std, g1);
  EXPECT_TRUE(torch::equal(s, SampleGaussian(mean, log_std, g2)));
  EXPECT_NEAR(s.mean().item<double>(), 1.5, 0.02);
  EXPECT_NEAR(s.select(1, 0).std().item<double>(), 1.0, 0.02);
  EXPECT_NEAR(s.select(1, 1).std().item<double>(), 0.5, 0.01);
}

}  // namespace diagonal_gaussian_test
}  // namespace
}  // namespace neuromod::rl
