#include "neuromod/rl/trpo.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <vector>

#include "neuromod/rl/conjugate_gradient.h"
#include "neuromod/rl/linear_feature_baseline.h"

namespace neuromod::rl {
namespace {
namespace trpo_test {

// A = [[4,1,0],[1,3,1],[0,1,2]], b = [1,2,3]: by elimination y = 1/9, x = 2/9, z = 13/9.
void ApplyA(std::span<const float> v, std::span<float> out) {
  out[0] = 4 * v[0] + v[1];
  out[1] = v[0] + 3 * v[1] + v[2];
  out[2] = v[1] + 2 * v[2];
}

TEST(ConjugateGradient, SolvesAKnownSpdSystem) {
  const std::vector<float> b{1, 2, 3};
  std::vector<float> x(3);
  const auto r = ConjugateGradient(ApplyA, b, x, {.iterations = 10, .residual_tolerance = 1e-10});
  EXPECT_NEAR(x[0], 2.0 / 9, 1e-6);
  EXPECT_NEAR(x[1], 1.0 / 9, 1e-6);
  EXPECT_NEAR(x[2], 13.0 / 9, 1e-6);
  EXPECT_LE(r.iterations, 4);  // exact in 3 steps, stopped by the residual test
  EXPECT_LT(r.residual_squared, 1e-10);
}

TEST(ConjugateGradient, OneIterationIsTheSteepestDescentStep) {
  // x₁ = (bᵀb / bᵀAb) b = 14/50 · b with Ab = [6, 10, 8].
  const std::vector<float> b{1, 2, 3};
  std::vector<float> x(3);
  ConjugateGradient(ApplyA, b, x, {.iterations = 1});
  EXPECT_NEAR(x[0], 0.28, 1e-7);
  EXPECT_NEAR(x[1], 0.56, 1e-7);
  EXPECT_NEAR(x[2], 0.84, 1e-7);
  std::vector<float> zero(3, 0.0f), y(3, 5.0f);
  const auto r = ConjugateGradient(ApplyA, zero, y);
  EXPECT_EQ(r.iterations, 1);  // zero curvature ends it
  EXPECT_EQ(y, zero);
}

TEST(ConjugateGradient, AccumulatesAxFromItsOwnProducts) {
  // After 1 iteration x = 0.28 b and A x = 0.28 A b = [1.68, 2.8, 2.24]; after convergence A x = b.
  const std::vector<float> b{1, 2, 3};
  std::vector<float> x(3), ax(3, 7.0f);
  ConjugateGradient(ApplyA, b, x, {.iterations = 1}, ax);
  EXPECT_NEAR(ax[0], 1.68, 1e-6);
  EXPECT_NEAR(ax[1], 2.8, 1e-6);
  EXPECT_NEAR(ax[2], 2.24, 1e-6);
  // Two iterations (not yet converged): equal to a direct product of the iterate.
  int products = 0;
  const LinearOperator counted = [&](std::span<const float> v, std::span<float> out) {
    ++products;
    ApplyA(v, out);
  };
  ConjugateGradient(counted, b, x, {.iterations = 2}, ax);
  EXPECT_EQ(products, 2);
  std::vector<float> direct(3);
  ApplyA(x, direct);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(ax[i], direct[i], 1e-5) << i;
  EXPECT_GT(std::abs(direct[0] - b[0]) + std::abs(direct[2] - b[2]), 1e-3);  // not converged
  ConjugateGradient(ApplyA, b, x, {.iterations = 10}, ax);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(ax[i], b[i], 1e-5) << i;
  std::vector<float> wrong(2);
  EXPECT_THROW(ConjugateGradient(ApplyA, b, x, {}, wrong), std::exception);
}

// L(θ) = cᵀθ; KL(θ) = ½ θᵀHθ + cubic·Σ|θ_i|³, H = diag(2, 8), θ_old = 0.
class ToyObjective : public TrpoObjective {
 public:
  std::vector<float> c{1.0f, -2.0f};
  double cubic = 0.0;
  bool never_improves = false;
  int evaluations = 0;
  int64_t num_parameters() const override { return 2; }
  double LossAndGradient(std::span<float> g) override {
    g[0] = c[0];
    g[1] = c[1];
    return 0.0;
  }
  void KlHessianVectorProduct(std::span<const float> v, std::span<float> out) override {
    out[0] = 2 * v[0];
    out[1] = 8 * v[1];
  }
  TrpoEvaluation Evaluate(std::span<const float> t) override {
    ++evaluations;
    const double loss = never_improves ? 1.0 : c[0] * t[0] + c[1] * t[1];
    double kl = 0.5 * (2.0 * t[0] * t[0] + 8.0 * t[1] * t[1]);
    kl += cubic * (std::pow(std::abs(t[0]), 3) + std::pow(std::abs(t[1]), 3));
    return {loss, kl};
  }
};

TEST(Trpo, FullStepOnAQuadraticKlLandsJustInsideTheBound) {
  ToyObjective toy;
  std::vector<float> theta{0.0f, 0.0f};
  const TrpoOptions options;  // max_kl 1e-2, damping 1e-5
  const auto r = TrpoStep(toy, theta, options);
  ASSERT_TRUE(r.accepted);
  EXPECT_EQ(r.step_size, 1.0);
  EXPECT_EQ(r.line_search_tries, 1);
  // s = (H + δ)⁻¹ c ≈ [0.5, −0.25]; sᵀHs = 0.5 + 0.5 = 1; step = s·sqrt(2·max_kl / sᵀ(H+δ)s):
  // θ = −step ≈ −[0.5, −0.25]·sqrt(0.02) = [−0.0707107, 0.0353553], KL ≈ max_kl·(1 − 3e-6).
  EXPECT_NEAR(theta[0], -0.5 * std::sqrt(0.02), 1e-6);
  EXPECT_NEAR(theta[1], 0.25 * std::sqrt(0.02), 1e-6);
  EXPECT_LT(r.kl, options.max_kl);
  EXPECT_NEAR(r.kl, options.max_kl, 1e-6);
  EXPECT_LT(r.new_loss, r.old_loss);
  EXPECT_NEAR(r.shs, 0.5, 1e-5);  // ½ sᵀ(H + δ)s
}

TEST(Trpo, ShsFromTheConjugateGradientSavesOneProductAndEqualsTheExtraProduct) {
  // A KL Hessian CG cannot invert in 1 iteration (H = diag(2, 8)): the iterate is not H⁻¹c.
  struct Counting : ToyObjective {
    int products = 0;
    void KlHessianVectorProduct(std::span<const float> v, std::span<float> out) override {
      ++products;
      ToyObjective::KlHessianVectorProduct(v, out);
    }
  };
  for (int iterations : {1, 10}) {
    SCOPED_TRACE(iterations);
    Counting from_cg, extra;
    TrpoOptions options;
    options.cg_iterations = iterations;
    std::vector<float> a{0.0f, 0.0f}, b{0.0f, 0.0f};
    const auto r1 = TrpoStep(from_cg, a, options);
    options.shs = ShsProduct::kExtraProduct;
    const auto r2 = TrpoStep(extra, b, options);
    EXPECT_EQ(from_cg.products, r1.cg_iterations);
    EXPECT_EQ(extra.products, r2.cg_iterations + 1);
    EXPECT_EQ(r1.hessian_products, from_cg.products);
    EXPECT_EQ(r2.hessian_products, extra.products);
    EXPECT_NEAR(r1.shs, r2.shs, 1e-6 * r2.shs);
    EXPECT_NEAR(a[0], b[0], 1e-6);
    EXPECT_NEAR(a[1], b[1], 1e-6);
  }
  EXPECT_EQ(ParseShsProduct("cg"), ShsProduct::kFromConjugateGradient);
  EXPECT_EQ(ShsProductName(ParseShsProduct("product")), "product");
  EXPECT_THROW(ParseShsProduct("both"), std::exception);
}

TEST(Trpo, BacktracksUntilTheKlBoundHolds) {
  ToyObjective toy;
  toy.cubic = 50.0;  // the KL grows faster than its quadratic model
  std::vector<float> theta{0.0f, 0.0f};
  const auto r = TrpoStep(toy, theta, {});
  ASSERT_TRUE(r.accepted);
  EXPECT_GT(r.line_search_tries, 1);
  EXPECT_DOUBLE_EQ(r.step_size, std::pow(0.8, r.line_search_tries - 1));
  EXPECT_LT(r.kl, 1e-2);
  EXPECT_EQ(toy.Evaluate(theta).kl, r.kl);
  // The previous (rejected) try exceeded the bound.
  const double previous = r.step_size / 0.8;
  std::vector<float> tried{static_cast<float>(theta[0] * previous / r.step_size),
                           static_cast<float>(theta[1] * previous / r.step_size)};
  EXPECT_GE(toy.Evaluate(tried).kl, 1e-2);
}

TEST(Trpo, RestoresTheParametersWhenNoStepIsAccepted) {
  ToyObjective toy;
  toy.never_improves = true;
  std::vector<float> theta{0.25f, -0.75f};
  const auto before = theta;
  const auto r = TrpoStep(toy, theta, {});
  EXPECT_FALSE(r.accepted);
  EXPECT_EQ(r.line_search_tries, 15);
  EXPECT_EQ(toy.evaluations, 15);
  EXPECT_EQ(theta, before);  // bit for bit
  EXPECT_EQ(r.step_size, 0.0);
  EXPECT_EQ(r.new_loss, r.old_loss);
}

TEST(Trpo, ZeroGradientTakesNoStep) {
  ToyObjective toy;
  toy.c = {0.0f, 0.0f};
  std::vector<float> theta{1.0f, 2.0f};
  const auto r = TrpoStep(toy, theta, {});
  EXPECT_FALSE(r.accepted);
  EXPECT_EQ(r.line_search_tries, 0);
  EXPECT_EQ(theta, (std::vector<float>{1.0f, 2.0f}));
}

TEST(LinearFeatureBaseline, DiscountedReturnsAndFeatures) {
  // rewards [[1, 2], [3, 4], [5, 9]], mask [[1, 1], [1, 1], [1, 0]], γ = 0.5:
  // trajectory 0: R = [1 + 0.5·5.5, 3 + 0.5·5, 5] = [3.75, 5.5, 5]; trajectory 1: [4, 4, 0].
  const std::vector<float> rewards{1, 2, 3, 4, 5, 9}, mask{1, 1, 1, 1, 1, 0};
  std::vector<float> returns(6);
  DiscountedReturns(rewards.data(), mask.data(), 3, 2, 0.5, returns.data());
  EXPECT_EQ(returns, (std::vector<float>{3.75f, 4.0f, 5.5f, 4.0f, 5.0f, 0.0f}));
  // obs 0.5 at the third valid step: [o, o², al, al², al³, m] = [0.5, 0.25, 0.03, 9e-4, 2.7e-5, 1].
  LinearFeatureBaseline baseline(1);
  std::vector<double> f(6);
  const float obs = 0.5f;
  baseline.Features(&obs, 1.0f, 3.0f, f.data());
  const std::vector<double> expected{0.5, 0.25, 0.03, 9e-4, 2.7e-5, 1.0};
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(f[static_cast<size_t>(i)], expected[i], 1e-8) << i;
  baseline.Features(&obs, 0.0f, 3.0f, f.data());
  for (double v : f) EXPECT_EQ(v, 0.0);
}

// The regularised normal equations (FᵀF + λI)c = FᵀR solved independently (Gauss–Jordan).
std::vector<double> ClosedForm(const std::vector<std::vector<double>>& rows,
                               const std::vector<double>& targets, double reg) {
  const size_t n = rows[0].size();
  std::vector<std::vector<double>> m(n, std::vector<double>(n + 1, 0.0));
  for (size_t r = 0; r < rows.size(); ++r) {
    for (size_t p = 0; p < n; ++p) {
      for (size_t q = 0; q < n; ++q) m[p][q] += rows[r][p] * rows[r][q];
      m[p][n] += rows[r][p] * targets[r];
    }
  }
  for (size_t p = 0; p < n; ++p) m[p][p] += reg;
  for (size_t p = 0; p < n; ++p) {
    size_t pivot = p;
    for (size_t q = p + 1; q < n; ++q) {
      if (std::abs(m[q][p]) > std::abs(m[pivot][p])) pivot = q;
    }
    std::swap(m[p], m[pivot]);
    for (size_t q = 0; q < n; ++q) {
      if (q == p) continue;
      const double f = m[q][p] / m[p][p];
      for (size_t k = p; k <= n; ++k) m[q][k] -= f * m[p][k];
    }
  }
  std::vector<double> c(n);
  for (size_t p = 0; p < n; ++p) c[p] = m[p][n] / m[p][p];
  return c;
}

TEST(LinearFeatureBaseline, FitMatchesTheClosedFormSolution) {
  // obs_dim 2, T = 4, B = 3 with one trajectory ending after 2 steps.
  const int64_t steps = 4, batch = 3;
  std::vector<float> obs(static_cast<size_t>(steps * batch * 2)), returns(steps * batch),
      mask(steps * batch, 1.0f);
  for (int64_t i = 0; i < steps * batch; ++i) {
    obs[static_cast<size_t>(2 * i)] = 0.1f * static_cast<float>(i % 5) - 0.2f;
    obs[static_cast<size_t>(2 * i + 1)] = 0.05f * static_cast<float>((i * 7) % 11);
    returns[static_cast<size_t>(i)] = std::sin(0.7f * static_cast<float>(i));
  }
  for (int64_t t = 2; t < steps; ++t) mask[static_cast<size_t>(t * batch + 1)] = 0.0f;
  for (double reg : {1e-5, 9.0}) {
    LinearFeatureBaselineOptions options;
    options.reg_coeff = reg == 9.0 ? -1.0 : reg;  // −1 fails (indefinite), then −1 + 10 = 9
    LinearFeatureBaseline baseline(2, options);
    baseline.Fit(obs.data(), returns.data(), mask.data(), steps, batch);
    std::vector<std::vector<double>> rows;
    std::vector<double> targets;
    std::vector<double> f(8);
    for (int64_t b = 0; b < batch; ++b) {
      float cumulative = 0;
      for (int64_t t = 0; t < steps; ++t) {
        const int64_t i = t * batch + b;
        cumulative += mask[static_cast<size_t>(i)];
        baseline.Features(obs.data() + 2 * i, mask[static_cast<size_t>(i)], cumulative, f.data());
        rows.push_back(f);
        targets.push_back(returns[static_cast<size_t>(i)] * mask[static_cast<size_t>(i)]);
      }
    }
    const auto expected = ClosedForm(rows, targets, reg);
    for (size_t p = 0; p < 8; ++p) {
      EXPECT_NEAR(baseline.coefficients()[p], expected[p], 1e-6 * (1 + std::abs(expected[p])))
          << "reg " << reg << " coefficient " << p;
    }
    std::vector<float> values(steps * batch);
    baseline.Predict(obs.data(), mask.data(), steps, batch, values.data());
    for (size_t r = 0; r < rows.size(); ++r) {
      double v = 0;
      for (size_t p = 0; p < 8; ++p) v += rows[r][p] * expected[p];
      const int64_t b = static_cast<int64_t>(r) / steps, t = static_cast<int64_t>(r) % steps;
      EXPECT_NEAR(values[static_cast<size_t>(t * batch + b)], v, 1e-5);
    }
    EXPECT_EQ(values[static_cast<size_t>(3 * batch + 1)], 0.0f);  // padding
  }
}

}  // namespace trpo_test
}  // namespace
}  // namespace neuromod::rl
