#include "neuromod/metrics/cka.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "neuromod/core/rng.h"

namespace neuromod::metrics {
namespace {
namespace cka_test {

std::vector<float> Random(int64_t n, int64_t p, uint64_t seed) {
  Rng rng(seed);
  std::vector<float> v(static_cast<size_t>(n * p));
  for (float& x : v) x = static_cast<float>(rng.Normal());
  return v;
}

Representation Rep(const std::vector<float>& v, int64_t n, int64_t p) { return {v, n, p}; }

TEST(Cka, HandComputedOneDimensionalCase) {
  // X = [1, 2, 3] → centred [−1, 0, 1]; Y = [1, 3, 2] → [−1, 1, 0]:
  // (XcᵀYc)² / (‖Xc‖² ‖Yc‖²) = 1² / (2 · 2) = 0.25 (the squared correlation).
  const std::vector<float> x{1, 2, 3}, y{1, 3, 2}, z{1, 0, 1};
  EXPECT_NEAR(LinearCka(Rep(x, 3, 1), Rep(y, 3, 1)), 0.25, 1e-12);
  // Y = [1, 0, 1] → [1/3, −2/3, 1/3] is orthogonal to Xc: CKA = 0.
  EXPECT_NEAR(LinearCka(Rep(x, 3, 1), Rep(z, 3, 1)), 0.0, 1e-12);
}

TEST(Cka, IdenticalScaledRotatedAndShiftedAreOne) {
  const int64_t n = 50, p = 3;
  const auto x = Random(n, p, 1);
  EXPECT_NEAR(LinearCka(Rep(x, n, p), Rep(x, n, p)), 1.0, 1e-12);
  // Isotropic scaling by 3.5 plus an offset per column.
  std::vector<float> scaled(x.size());
  for (size_t i = 0; i < x.size(); ++i) scaled[i] = 3.5f * x[i] + static_cast<float>(i % 3);
  EXPECT_NEAR(LinearCka(Rep(x, n, p), Rep(scaled, n, p)), 1.0, 1e-6);
  // Rotation by 30° in the (0, 1) plane (orthogonal).
  const double c = std::cos(M_PI / 6), s = std::sin(M_PI / 6);
  std::vector<float> rotated(x.size());
  for (int64_t i = 0; i < n; ++i) {
    const float a = x[static_cast<size_t>(i * p)], b = x[static_cast<size_t>(i * p + 1)];
    rotated[static_cast<size_t>(i * p)] = static_cast<float>(c * a - s * b);
    rotated[static_cast<size_t>(i * p + 1)] = static_cast<float>(s * a + c * b);
    rotated[static_cast<size_t>(i * p + 2)] = x[static_cast<size_t>(i * p + 2)];
  }
  EXPECT_NEAR(LinearCka(Rep(x, n, p), Rep(rotated, n, p)), 1.0, 1e-6);
  // A non-isotropic scaling is not 1.
  std::vector<float> stretched = x;
  for (int64_t i = 0; i < n; ++i) stretched[static_cast<size_t>(i * p)] *= 10.0f;
  EXPECT_LT(LinearCka(Rep(x, n, p), Rep(stretched, n, p)), 0.9);
}

TEST(Cka, IndependentRepresentationsAreNearZero) {
  const int64_t n = 4000;
  const auto x = Random(n, 4, 2), y = Random(n, 5, 3);
  // E[CKA] of independent Gaussian data is about p₁p₂/n-ish small; here ~0.001.
  EXPECT_LT(LinearCka(Rep(x, n, 4), Rep(y, n, 5)), 0.01);
}

TEST(Cka, MatrixAgreesWithPairsInBothSpacesAndFlagsNoVariance) {
  const int64_t n = 12;
  for (int64_t p : {2, 20}) {  // 2: feature space; 20: sample space (p²K > n²)
    std::vector<std::vector<float>> data{Random(n, p, 4), Random(n, p, 5), Random(n, p, 6)};
    for (size_t i = 0; i < data[2].size(); ++i) data[2][i] += 0.5f * data[0][i];
    std::vector<Representation> reps;
    for (const auto& d : data) reps.push_back(Rep(d, n, p));
    const auto m = LinearCkaMatrix(reps);
    ASSERT_EQ(m.size(), 9u);
    for (size_t i = 0; i < 3; ++i) {
      EXPECT_NEAR(m[i * 3 + i], 1.0, 1e-12);
      for (size_t j = 0; j < 3; ++j) {
        EXPECT_NEAR(m[i * 3 + j], LinearCka(reps[i], reps[j]), 1e-9) << p << " " << i << j;
        EXPECT_EQ(m[i * 3 + j], m[j * 3 + i]);
      }
    }
  }
  const std::vector<float> constant(6, 2.0f), other{1, 2, 3, 4, 5, 7};
  EXPECT_TRUE(std::isnan(LinearCka(Rep(constant, 3, 2), Rep(other, 3, 2))));
}

}  // namespace cka_test
}  // namespace
}  // namespace neuromod::metrics
