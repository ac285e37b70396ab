#include "neuromod/nn/kernels.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <vector>

namespace neuromod::nn::kernels {
namespace {
namespace kernels_test {

TEST(VectorMath, MaskedProductThresholdsAtZeroAsTheReference) {
  const float scores[5] = {-0.5f, 0.0f, 0.25f, -0.0f, 2.0f};
  const float weight[5] = {1.0f, -2.0f, 3.0f, 4.0f, -5.0f};
  float out[5];
  MaskedProduct(scores, weight, 5, MaskFunction::kBinary, out);  // S >= 0 (ties, -0 → 1)
  const float binary[5] = {0.0f, -2.0f, 3.0f, 4.0f, -5.0f};
  for (int i = 0; i < 5; ++i) EXPECT_EQ(out[i], binary[i]) << i;
  MaskedProduct(scores, weight, 5, MaskFunction::kBinaryStrict, out);  // S > 0
  const float strict[5] = {0.0f, 0.0f, 3.0f, 0.0f, -5.0f};
  for (int i = 0; i < 5; ++i) EXPECT_EQ(out[i], strict[i]) << i;
  MaskedProduct(scores, weight, 5, MaskFunction::kContinuous, out);  // W · max(S, 0)
  const float continuous[5] = {0.0f, 0.0f, 0.75f, 0.0f, -10.0f};
  for (int i = 0; i < 5; ++i) EXPECT_EQ(out[i], continuous[i]) << i;
}

TEST(VectorMath, ReluAndItsGradient) {
  float y[4] = {-1.0f, 0.0f, 2.0f, 0.5f};
  ReluInPlace(y, 4);
  EXPECT_EQ(y[0], 0.0f);
  EXPECT_EQ(y[2], 2.0f);
  float dz[4] = {7.0f, 7.0f, 7.0f, -3.0f};
  ReluBackwardInPlace(y, dz, 4);  // no gradient where the output is 0
  const float expected[4] = {0.0f, 0.0f, 7.0f, -3.0f};
  for (int i = 0; i < 4; ++i) EXPECT_EQ(dz[i], expected[i]) << i;
}

TEST(VectorMath, TanhIsWithinFourUlpOfTheLibmAndKeepsItsLimits) {
  // 10,003 values over [−12, 12] (not a multiple of 4: the tail), tiny values and the saturation.
  std::vector<float> x;
  for (int i = 0; i <= 10000; ++i) x.push_back(-12.0f + 24.0f * static_cast<float>(i) / 10000.0f);
  x.push_back(1e-30f);
  x.push_back(-3e-8f);
  x.push_back(40.0f);
  std::vector<float> y = x;
  TanhInPlace(y.data(), static_cast<int64_t>(y.size()));
  int worst = 0;
  for (size_t i = 0; i < x.size(); ++i) {
    const float want = std::tanh(x[i]);
    int32_t a = 0, b = 0;
    std::memcpy(&a, &y[i], 4);
    std::memcpy(&b, &want, 4);
    worst = std::max(worst, std::abs(a - b));
  }
  EXPECT_LE(worst, 4) << "ulp";
  EXPECT_EQ(y[x.size() - 1], 1.0f);
  EXPECT_EQ(y[x.size() - 3], 1e-30f);  // tanh x = x below float resolution
  // The same value gives the same result wherever it sits (vector body or tail).
  float one[1] = {0.3f}, four[5] = {0.3f, 0.3f, 0.3f, 0.3f, 0.3f};
  TanhInPlace(one, 1);
  TanhInPlace(four, 5);
  EXPECT_EQ(one[0], four[0]);
  EXPECT_EQ(one[0], four[4]);
}

TEST(VectorMath, StraightThroughAccumulatesScaledProducts) {
  float g[3] = {1.0f, -2.0f, 0.5f};
  const float w[3] = {0.5f, 0.5f, -0.5f};
  float grad[3] = {1.0f, 0.0f, 0.0f};
  StraightThroughAccumulate(g, w, 0.25f, grad, 3);
  EXPECT_EQ(g[0], 0.5f);  // g ⊙ w
  EXPECT_EQ(g[1], -1.0f);
  EXPECT_EQ(g[2], -0.25f);
  EXPECT_EQ(grad[0], 1.125f);  // 1 + 0.25 · 0.5
  EXPECT_EQ(grad[1], -0.25f);
  EXPECT_EQ(grad[2], -0.0625f);
}

TEST(VectorMath, SumOfSquaresIncludesTheTail) {
  std::vector<float> x(19);
  for (int i = 0; i < 19; ++i) x[static_cast<size_t>(i)] = static_cast<float>(i + 1);
  EXPECT_DOUBLE_EQ(SumOfSquares(x.data(), 19), 19.0 * 20.0 * 39.0 / 6.0);  // Σ i², i = 1..19
}

TEST(VectorMath, RmspropStepMatchesHandComputedValues) {
  // v = 0.9·1 + 0.1·4 = 1.3; θ = 1 − 0.01·2 / (√1.3 + 1e-8).
  const float g[1] = {2.0f};
  float v[1] = {1.0f}, theta[1] = {1.0f};
  RmspropStep(g, 0.9f, 1e-8f, 0.01f, v, theta, 1);
  EXPECT_FLOAT_EQ(v[0], 1.3f);
  EXPECT_NEAR(theta[0], 1.0 - 0.02 / std::sqrt(1.3), 1e-7);
}

TEST(VectorMath, ColumnSumsAddToTheBiasGradient) {
  const float x[6] = {1.0f, 2.0f, 3.0f, -4.0f, 0.5f, 10.0f};  // [2, 3]
  float out[3] = {1.0f, 0.0f, -1.0f};
  AddColumnSums(x, 2, 3, out);
  EXPECT_EQ(out[0], -2.0f);  // 1 + 1 − 4
  EXPECT_EQ(out[1], 2.5f);   // 0 + 2 + 0.5
  EXPECT_EQ(out[2], 12.0f);  // −1 + 3 + 10
}

TEST(VectorMath, ScaledSquaresAccumulate) {
  const float g[2] = {3.0f, -2.0f};
  float out[2] = {1.0f, 0.5f};
  AccumulateScaledSquares(g, 0.125f, out, 2);
  EXPECT_EQ(out[0], 2.125f);  // 1 + 9/8
  EXPECT_EQ(out[1], 1.0f);    // 0.5 + 4/8
}

TEST(VectorMath, QuadraticPenaltyValueAndGradient) {
  // 11 elements (one block of 8 and a tail of 3): θ = i, θ* = 1, F = 0.5 → d = i − 1,
  // Σ F d² = 0.5 · Σ_{k=-1..9} k² = 0.5 · 286 = 143; grad += 2λ F d with 2λ = 4 → 2(i − 1).
  std::vector<float> theta(11), anchor(11, 1.0f), fisher(11, 0.5f), grad(11, 1.0f);
  for (int i = 0; i < 11; ++i) theta[static_cast<size_t>(i)] = static_cast<float>(i);
  EXPECT_DOUBLE_EQ(
      QuadraticPenalty(theta.data(), anchor.data(), fisher.data(), 4.0f, grad.data(), 11), 143.0);
  for (int i = 0; i < 11; ++i) {
    EXPECT_EQ(grad[static_cast<size_t>(i)], 1.0f + 2.0f * static_cast<float>(i - 1)) << i;
  }
}

}  // namespace kernels_test
}  // namespace
}  // namespace neuromod::nn::kernels
