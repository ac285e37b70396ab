#include "neuromod/nn/small_matmul.h"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <tuple>
#include <utility>
#include <vector>

#include "neuromod/core/rng.h"
#include "neuromod/nn/small_matmul_variants.h"

namespace neuromod::nn::small_matmul {
namespace {
namespace small_matmul_test {

std::vector<float> RandomVector(int64_t n, uint64_t seed) {
  Rng rng(seed);
  std::vector<float> v(static_cast<size_t>(n));
  for (float& x : v) x = static_cast<float>(rng.Uniform() * 2.0 - 1.0);
  return v;
}

// Tolerance of a float sum of `terms` products of values in [-1, 1].
float Tolerance(int64_t terms) { return 4e-7f * static_cast<float>(terms) + 1e-6f; }

TEST(SmallMatmul, HandComputedProducts) {
  // x = [[1, 2], [3, 4]], W = [[1, 0], [0, 1], [1, 1]] ([out=3, in=2]), b = [10, 20, 30]:
  // y = x·Wᵀ + b = [[1+10, 2+20, 3+30], [3+10, 4+20, 7+30]].
  const std::vector<float> x{1, 2, 3, 4}, w{1, 0, 0, 1, 1, 1}, b{10, 20, 30};
  std::vector<float> y(6);
  Forward(x.data(), 2, 2, w.data(), 3, b.data(), y.data());
  EXPECT_EQ(y, (std::vector<float>{11, 22, 33, 13, 24, 37}));
  // dy = [[1, 0, 2], [0, 1, 1]]: dx = dy·W = [[1+2, 2], [1, 1+1]] = [[3, 2], [1, 2]].
  const std::vector<float> dy{1, 0, 2, 0, 1, 1};
  std::vector<float> dx(4, 100.0f);
  InputGradient(dy.data(), 2, 3, w.data(), 2, /*accumulate=*/false, dx.data());
  EXPECT_EQ(dx, (std::vector<float>{3, 2, 1, 2}));
  InputGradient(dy.data(), 2, 3, w.data(), 2, /*accumulate=*/true, dx.data());
  EXPECT_EQ(dx, (std::vector<float>{6, 4, 2, 4}));
  // dW = dyᵀ·x: row o = Σ_r dy[r, o]·x[r] → [[1, 2], [3, 4], [2+3, 4+4]] = [[1, 2], [3, 4], [5,
  // 8]].
  std::vector<float> dw(6, 100.0f);
  WeightGradient(dy.data(), x.data(), 2, 3, 2, /*accumulate=*/false, dw.data());
  EXPECT_EQ(dw, (std::vector<float>{1, 2, 3, 4, 5, 8}));
  WeightGradient(dy.data(), x.data(), 2, 3, 2, /*accumulate=*/true, dw.data());
  EXPECT_EQ(dw, (std::vector<float>{2, 4, 6, 8, 10, 16}));
}

// Every row count of a block (1–8), more than a block (9–32), and widths with and without a tail
// of in % 8, against a double-precision reference.
TEST(SmallMatmul, MatchesDoubleReference) {
  for (int64_t m : {1, 3, 4, 7, 8, 9, 16, 19, 32}) {
    for (auto [in, out] : {std::pair<int64_t, int64_t>{152, 200}, {13, 5}, {200, 3}, {8, 1}}) {
      const auto x = RandomVector(m * in, 1), w = RandomVector(out * in, 2),
                 b = RandomVector(out, 3), dy = RandomVector(m * out, 4);
      std::vector<float> y(static_cast<size_t>(m * out)), dx(static_cast<size_t>(m * in)),
          dw(static_cast<size_t>(out * in));
      Forward(x.data(), m, in, w.data(), out, b.data(), y.data());
      InputGradient(dy.data(), m, out, w.data(), in, false, dx.data());
      WeightGradient(dy.data(), x.data(), m, out, in, false, dw.data());
      for (int64_t r = 0; r < m; ++r) {
        for (int64_t o = 0; o < out; ++o) {
          double s = b[static_cast<size_t>(o)];
          for (int64_t i = 0; i < in; ++i) s += double{x[r * in + i]} * w[o * in + i];
          ASSERT_NEAR(y[r * out + o], s, Tolerance(in)) << m << " " << in << " " << out;
        }
        for (int64_t i = 0; i < in; ++i) {
          double s = 0.0;
          for (int64_t o = 0; o < out; ++o) s += double{dy[r * out + o]} * w[o * in + i];
          ASSERT_NEAR(dx[r * in + i], s, Tolerance(out)) << m << " " << in << " " << out;
        }
      }
      for (int64_t o = 0; o < out; ++o) {
        for (int64_t i = 0; i < in; ++i) {
          double s = 0.0;
          for (int64_t r = 0; r < m; ++r) s += double{dy[r * out + o]} * x[r * in + i];
          ASSERT_NEAR(dw[o * in + i], s, Tolerance(m)) << m << " " << in << " " << out;
        }
      }
    }
  }
}

// A row's output does not depend on the batch it is computed in (rollouts of 4 workers, single
// observations and minibatches of 8 give the same value for the same input).
TEST(SmallMatmul, RowsDoNotDependOnTheBatch) {
  const int64_t in = 152, out = 200, m = 8;
  const auto x = RandomVector(m * in, 5), w = RandomVector(out * in, 6), b = RandomVector(out, 7);
  std::vector<float> all(static_cast<size_t>(m * out)), one(static_cast<size_t>(out));
  Forward(x.data(), m, in, w.data(), out, b.data(), all.data());
  for (int64_t r = 0; r < m; ++r) {
    Forward(x.data() + r * in, 1, in, w.data(), out, b.data(), one.data());
    for (int64_t o = 0; o < out; ++o) ASSERT_EQ(one[o], all[r * out + o]);
  }
}

TEST(SmallMatmul, CombinedMaskedWeight) {
  // n = 3, t = 2: S_eff = 0.5·own + 0.25·P0 + 0.25·P1.
  // own = [1, -1, -4], P0 = [-4, 2, 4], P1 = [0, 2, 3] → S_eff = [-0.5, 0.5, -0.25].
  const std::vector<float> own{1, -1, -4}, prev{-4, 2, 4, 0, 2, 3}, c{0.25f, 0.25f}, w{2, 3, 5};
  std::vector<float> w_eff(3);
  CombinedMaskedWeight(0.5f, own.data(), prev.data(), c.data(), 2, w.data(), 3,
                       kernels::MaskFunction::kBinary, w_eff.data());
  EXPECT_EQ(w_eff, (std::vector<float>{0, 3, 0}));
  CombinedMaskedWeight(0.5f, own.data(), prev.data(), c.data(), 2, w.data(), 3,
                       kernels::MaskFunction::kContinuous, w_eff.data());
  EXPECT_EQ(w_eff, (std::vector<float>{0, 1.5f, 0}));  // 3·0.5
  // A zero combined score passes the binary mask and not the strict one: own = [0] alone.
  const std::vector<float> zero{0.0f};
  CombinedMaskedWeight(1.0f, zero.data(), nullptr, nullptr, 0, w.data(), 1,
                       kernels::MaskFunction::kBinary, w_eff.data());
  EXPECT_EQ(w_eff[0], 2.0f);
  CombinedMaskedWeight(1.0f, zero.data(), nullptr, nullptr, 0, w.data(), 1,
                       kernels::MaskFunction::kBinaryStrict, w_eff.data());
  EXPECT_EQ(w_eff[0], 0.0f);
  // Long enough for the vector loop and a tail (n = 21), against the scalar formula.
  const int64_t n = 21;
  const auto own2 = RandomVector(n, 8), prev2 = RandomVector(3 * n, 9), w2 = RandomVector(n, 10);
  const std::vector<float> c2{0.2f, 0.3f, 0.1f};
  std::vector<float> out(static_cast<size_t>(n));
  CombinedMaskedWeight(0.4f, own2.data(), prev2.data(), c2.data(), 3, w2.data(), n,
                       kernels::MaskFunction::kContinuous, out.data());
  for (int64_t e = 0; e < n; ++e) {
    const double s = 0.4 * own2[e] + 0.2 * prev2[e] + 0.3 * prev2[n + e] + 0.1 * prev2[2 * n + e];
    EXPECT_NEAR(out[e], w2[e] * std::max(s, 0.0), 1e-6);
  }
}

TEST(SmallMatmul, MaskedWeightGradient) {
  // m = 1, out = 1, in = 2: G = dyᵀ·x = 2·[1, 3] = [2, 6]; d = G ⊙ W = [2·0.5, 6·(−1)] = [1, −6];
  // own_grad += 0.5·d = [0.5, −3] on top of [1, 1]; dots: <d, P0> = 1·2 + (−6)·1 = −4,
  // <d, own> = 1·4 + (−6)·(−1) = 10.
  const std::vector<float> dy{2}, x{1, 3}, w{0.5f, -1}, own{4, -1}, prev{2, 1};
  std::vector<float> grad{1, 1}, lanes(16 + 2);
  std::vector<double> dots(2);
  MaskedWeightGradient(dy.data(), x.data(), 1, 1, 2, w.data(), 0.5f, grad.data(), own.data(),
                       prev.data(), 1, dots.data(), lanes.data());
  EXPECT_EQ(grad, (std::vector<float>{1.5f, -2.0f}));
  EXPECT_EQ(dots, (std::vector<double>{-4.0, 10.0}));
  // The layer shapes of the CT8 network (and a tail), m = 8 and m = 11, against the scalar maths.
  for (auto [m, in, out] : {std::tuple<int64_t, int64_t, int64_t>{8, 152, 200}, {11, 13, 6}}) {
    const int t = 3;
    const int64_t n = out * in;
    const auto dy2 = RandomVector(m * out, 11), x2 = RandomVector(m * in, 12),
               w2 = RandomVector(n, 13), own2 = RandomVector(n, 14),
               prev2 = RandomVector(t * n, 15);
    std::vector<float> grad2(static_cast<size_t>(n), 0.25f), lanes2(8 * (t + 1) + in);
    std::vector<double> dots2(t + 1), expected_dots(t + 1, 0.0);
    MaskedWeightGradient(dy2.data(), x2.data(), m, out, in, w2.data(), 0.7f, grad2.data(),
                         own2.data(), prev2.data(), t, dots2.data(), lanes2.data());
    for (int64_t o = 0; o < out; ++o) {
      for (int64_t i = 0; i < in; ++i) {
        double g = 0.0;
        for (int64_t r = 0; r < m; ++r) g += double{dy2[r * out + o]} * x2[r * in + i];
        const int64_t e = o * in + i;
        const double d = g * w2[e];
        ASSERT_NEAR(grad2[e], 0.25 + 0.7 * d, Tolerance(m));
        for (int j = 0; j < t; ++j) expected_dots[j] += d * prev2[j * n + e];
        expected_dots[t] += d * own2[e];
      }
    }
    for (int j = 0; j <= t; ++j) EXPECT_NEAR(dots2[j], expected_dots[j], Tolerance(n * m));
  }
}

// The AVX2 + FMA build and the baseline build give the same bits (determinism does not depend on
// which one the CPU picks).
TEST(SmallMatmul, VariantsAgreeBitForBit) {
  if (!__builtin_cpu_supports("avx2") || !__builtin_cpu_supports("fma")) {
    GTEST_SKIP() << "no AVX2 + FMA on this CPU";
  }
  for (auto [m, in, out] : {std::tuple<int64_t, int64_t, int64_t>{8, 152, 200},
                            {4, 200, 3},
                            {11, 13, 6},
                            {17, 37, 5},
                            {1, 200, 1}}) {
    const int t = 2;
    const int64_t n = out * in;
    const auto x = RandomVector(m * in, 21), w = RandomVector(n, 22), b = RandomVector(out, 23),
               dy = RandomVector(m * out, 24), own = RandomVector(n, 25),
               prev = RandomVector(t * n, 26);
    const std::vector<float> c{0.3f, 0.2f};
    auto run = [&](auto forward, auto input_gradient, auto weight_gradient, auto combine,
                   auto masked_gradient) {
      std::vector<float> y(static_cast<size_t>(m * out)), dx(static_cast<size_t>(m * in)),
          dw(static_cast<size_t>(n)), w_eff(static_cast<size_t>(n)),
          grad(static_cast<size_t>(n), 0.5f), lanes(8 * (t + 1) + in);
      std::vector<double> dots(t + 1);
      forward(x.data(), m, in, w.data(), out, b.data(), y.data());
      input_gradient(dy.data(), m, out, w.data(), in, false, dx.data());
      weight_gradient(dy.data(), x.data(), m, out, in, false, dw.data());
      combine(0.5f, own.data(), prev.data(), c.data(), t, w.data(), n,
              kernels::MaskFunction::kContinuous, w_eff.data());
      masked_gradient(dy.data(), x.data(), m, out, in, w.data(), 0.5f, grad.data(), own.data(),
                      prev.data(), t, dots.data(), lanes.data());
      std::vector<float> all = y;
      for (const auto* v : {&dx, &dw, &w_eff, &grad}) all.insert(all.end(), v->begin(), v->end());
      for (double d : dots) all.push_back(static_cast<float>(d));
      return all;
    };
    const auto fast = run(avx2::Forward, avx2::InputGradient, avx2::WeightGradient,
                          avx2::CombinedMaskedWeight, avx2::MaskedWeightGradient);
    const auto base = run(baseline::Forward, baseline::InputGradient, baseline::WeightGradient,
                          baseline::CombinedMaskedWeight, baseline::MaskedWeightGradient);
    ASSERT_EQ(fast.size(), base.size());
    if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq")) {
      // The AVX-512 forward against the baseline one, whole and in two column parts.
      std::vector<float> y512(static_cast<size_t>(m * out)), y512_parts(y512.size()),
          y_base(y512.size());
      avx512::Forward(x.data(), m, in, w.data(), out, b.data(), y512.data());
      avx512::ForwardColumns(x.data(), m, in, w.data(), out, b.data(), y512_parts.data(), 0,
                             out / 2);
      avx512::ForwardColumns(x.data(), m, in, w.data(), out, b.data(), y512_parts.data(), out / 2,
                             out);
      baseline::Forward(x.data(), m, in, w.data(), out, b.data(), y_base.data());
      for (size_t k = 0; k < y_base.size(); ++k) {
        ASSERT_EQ(std::bit_cast<uint32_t>(y512[k]), std::bit_cast<uint32_t>(y_base[k])) << k;
        ASSERT_EQ(std::bit_cast<uint32_t>(y512_parts[k]), std::bit_cast<uint32_t>(y_base[k])) << k;
      }
    }
    for (size_t k = 0; k < fast.size(); ++k) {
      ASSERT_EQ(std::bit_cast<uint32_t>(fast[k]), std::bit_cast<uint32_t>(base[k]))
          << m << " " << in << " " << out << " at " << k;
    }
  }
}

// The parts a team of threads computes (ForwardColumns, ..., ReduceMaskedDots) put together give
// the same bits as the whole calls, for uneven cuts and shapes with an in % 8 tail.
TEST(SmallMatmul, PartsReproduceTheWholeBitForBit) {
  {
    // The hand example of MaskedWeightGradient, in two calls of one row each (out = 2: the second
    // row repeats the first with W negated): d = [1, −6] and [−1, 6]; dots over both rows:
    // <d, P0> = −4 + (−1·2 + 6·1) = 0 and <d, own> = 10 + (−1·4 + 6·(−1)) = 0.
    const std::vector<float> dy{2, 2}, x{1, 3}, w{0.5f, -1, -0.5f, 1}, own{4, -1, 4, -1},
        prev{2, 1, 2, 1};
    // row_tails holds out · (in % 8) floats.
    std::vector<float> grad{1, 1, 1, 1}, sums(2 * 2 * 8), tails(2 * 2), d_row(2);
    std::vector<double> dots(2);
    for (int64_t o = 0; o < 2; ++o) {
      MaskedWeightGradientRows(dy.data(), x.data(), 1, 2, 2, w.data(), 0.5f, grad.data(),
                               own.data(), prev.data(), 1, o, o + 1, sums.data(), tails.data(),
                               d_row.data());
    }
    ReduceMaskedDots(sums.data(), tails.data(), own.data(), prev.data(), 2, 2, 1, 0, 2,
                     dots.data());
    EXPECT_EQ(grad, (std::vector<float>{1.5f, -2.0f, 0.5f, 4.0f}));
    EXPECT_EQ(dots, (std::vector<double>{0.0, 0.0}));
  }
  auto same = [](const std::vector<float>& a, const std::vector<float>& b) {
    if (a.size() != b.size()) return false;
    for (size_t k = 0; k < a.size(); ++k) {
      if (std::bit_cast<uint32_t>(a[k]) != std::bit_cast<uint32_t>(b[k])) return false;
    }
    return true;
  };
  for (auto [m, in, out] : {std::tuple<int64_t, int64_t, int64_t>{8, 152, 200},
                            {4, 200, 200},
                            {11, 37, 13},
                            {1, 9, 3}}) {
    const int t = 3;
    const int64_t n = out * in;
    const auto x = RandomVector(m * in, 31), w = RandomVector(n, 32), b = RandomVector(out, 33),
               dy = RandomVector(m * out, 34), own = RandomVector(n, 35),
               prev = RandomVector(t * n, 36);
    const std::vector<float> c{0.3f, 0.2f, 0.1f};
    std::vector<float> y(static_cast<size_t>(m * out)), dx(static_cast<size_t>(m * in), 1.0f),
        dw(static_cast<size_t>(n), 0.5f), w_eff(static_cast<size_t>(n)),
        grad(static_cast<size_t>(n), 0.5f), lanes(8 * (t + 1) + in);
    std::vector<double> dots(t + 1);
    Forward(x.data(), m, in, w.data(), out, b.data(), y.data());
    InputGradient(dy.data(), m, out, w.data(), in, true, dx.data());
    WeightGradient(dy.data(), x.data(), m, out, in, true, dw.data());
    CombinedMaskedWeight(0.4f, own.data(), prev.data(), c.data(), t, w.data(), n,
                         kernels::MaskFunction::kBinary, w_eff.data());
    MaskedWeightGradient(dy.data(), x.data(), m, out, in, w.data(), 0.4f, grad.data(), own.data(),
                         prev.data(), t, dots.data(), lanes.data());
    std::vector<float> grad_plain(static_cast<size_t>(n), 0.5f);
    MaskedWeightGradient(dy.data(), x.data(), m, out, in, w.data(), 1.0f, grad_plain.data(),
                         nullptr, nullptr, 0, nullptr, nullptr);
    // Cuts at 0, a multiple of 8 (the input-gradient columns need one) and the end.
    const int64_t o_cut = out / 3, i_cut = in / 2 / 8 * 8, e_cut = n / 3 / 8 * 8 + 8;
    std::vector<float> y2(y.size()), dx2(dx.size(), 1.0f), dw2(dw.size(), 0.5f),
        w_eff2(w_eff.size()), grad2(grad.size(), 0.5f), grad_plain2(grad.size(), 0.5f);
    std::vector<float> row_sums(static_cast<size_t>(out * (t + 1) * 8)),
        row_tails(static_cast<size_t>(out * (in % 8)) + 1), d_row(static_cast<size_t>(in));
    std::vector<double> dots2(t + 1);
    for (auto [o0, o1] : {std::pair<int64_t, int64_t>{0, o_cut}, {o_cut, out}}) {
      ForwardColumns(x.data(), m, in, w.data(), out, b.data(), y2.data(), o0, o1);
      WeightGradientRows(dy.data(), x.data(), m, out, in, true, dw2.data(), o0, o1);
      MaskedWeightGradientRows(dy.data(), x.data(), m, out, in, w.data(), 0.4f, grad2.data(),
                               own.data(), prev.data(), t, o0, o1, row_sums.data(),
                               row_tails.data(), d_row.data());
      MaskedWeightGradientRows(dy.data(), x.data(), m, out, in, w.data(), 1.0f, grad_plain2.data(),
                               nullptr, nullptr, 0, o0, o1, nullptr, nullptr, nullptr);
    }
    for (auto [i0, i1] : {std::pair<int64_t, int64_t>{0, i_cut}, {i_cut, in}}) {
      InputGradientColumns(dy.data(), m, out, w.data(), in, true, dx2.data(), i0, i1);
    }
    for (auto [e0, e1] : {std::pair<int64_t, int64_t>{0, e_cut}, {e_cut, n}}) {
      CombinedMaskedWeightPart(0.4f, own.data(), prev.data(), c.data(), t, w.data(), n,
                               kernels::MaskFunction::kBinary, w_eff2.data(), e0, e1);
    }
    ReduceMaskedDots(row_sums.data(), row_tails.data(), own.data(), prev.data(), out, in, t, 0, 2,
                     dots2.data());
    ReduceMaskedDots(row_sums.data(), row_tails.data(), own.data(), prev.data(), out, in, t, 2,
                     t + 1, dots2.data());
    EXPECT_TRUE(same(y, y2)) << m << " " << in << " " << out;
    EXPECT_TRUE(same(dx, dx2)) << m << " " << in << " " << out;
    EXPECT_TRUE(same(dw, dw2)) << m << " " << in << " " << out;
    EXPECT_TRUE(same(w_eff, w_eff2)) << m << " " << in << " " << out;
    EXPECT_TRUE(same(grad, grad2)) << m << " " << in << " " << out;
    EXPECT_TRUE(same(grad_plain, grad_plain2)) << m << " " << in << " " << out;
    for (int j = 0; j <= t; ++j) {
      EXPECT_EQ(std::bit_cast<uint64_t>(dots[j]), std::bit_cast<uint64_t>(dots2[j])) << j;
    }
  }
}

}  // namespace small_matmul_test
}  // namespace
}  // namespace neuromod::nn::small_matmul
