// The engine's per-row context tangents (mlp_engine.h: `d_context_rows` in, `dgrad_context_rows`
// out) agree with the whole-chunk ones: every row given the same direction is the shared
// direction; per-row context-gradient tangents sum to the chunk's; and a row's tangent with its
// own direction is what that row alone gives with that direction (SPN and NPN hard/soft gates).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "neuromod/core/rng.h"
#include "neuromod/systems/metarl/engine/mlp_engine.h"
#include "neuromod/systems/metarl/engine/policy_head.h"

namespace neuromod::metarl {
namespace {
namespace mlp_engine_rows_test {

MlpSpec Spec(int64_t nm, nn::NMGate gate) {
  MlpSpec s;
  s.obs_dim = 4;
  s.context_dim = 3;
  s.hidden = {7, 5};
  s.nm_size = nm;
  s.gate = gate;
  s.head = HeadKind::kCategorical;
  s.action_dim = 3;
  return s;
}

std::vector<float> Random(size_t n, Rng& rng, double scale = 0.5) {
  std::vector<float> v(n);
  for (float& x : v) x = static_cast<float>(scale * rng.Normal());
  return v;
}

void ExpectClose(const std::vector<float>& a, const std::vector<float>& b,
                 const std::string& what) {
  ASSERT_EQ(a.size(), b.size());
  double scale = 1e-6;
  for (float x : b) scale = std::max(scale, static_cast<double>(std::abs(x)));
  for (size_t i = 0; i < a.size(); ++i) EXPECT_NEAR(a[i], b[i], 2e-5 * scale) << what << " " << i;
}

// One chunk through Forward, the unit-coefficient log-prob gradient, Backward (deltas kept), a
// tangent pass and its backward; returns (∂o, ∂grad_θ, per-row or summed ∂grad_c).
struct Pass {
  std::vector<float> tan_out, dgrad_theta, dgrad_context;
};

Pass RunPass(const MlpLayout& layout, const std::vector<float>& theta,
             const std::vector<float>& obs, const std::vector<float>& actions, int64_t rows,
             const std::vector<float>& context, const float* d_theta, const float* d_context,
             const float* d_context_rows, bool per_row_context_gradient) {
  MlpEngine engine(layout);
  PolicyHead head(layout);
  MlpActivations act;
  MlpTangents tan;
  engine.Forward(theta.data(), context.data(), obs.data(), rows, act);
  const std::vector<float> coef(static_cast<size_t>(rows), 1.0f);
  std::vector<float> d_out(static_cast<size_t>(rows * layout.out_dim()));
  head.LogProbGradient(act.out.data(), actions.data(), coef.data(), rows, theta.data(),
                       d_out.data(), nullptr);
  std::vector<float> grad(theta.size(), 0.0f), gctx(context.size(), 0.0f);
  engine.Backward(theta.data(), act, d_out.data(), grad.data(), gctx.data(), true);
  engine.TangentForward(theta.data(), act, d_theta, d_context, tan, d_context_rows);
  std::vector<float> dd_out(d_out.size());
  Pass p;
  p.dgrad_theta.assign(theta.size(), 0.0f);
  head.LogProbGradientTangent(act.out.data(), tan.out.data(), actions.data(), coef.data(), rows,
                              theta.data(), d_theta, dd_out.data(), p.dgrad_theta.data());
  const size_t ctx = context.size();
  p.dgrad_context.assign(per_row_context_gradient ? static_cast<size_t>(rows) * ctx : ctx, 0.0f);
  engine.TangentBackward(
      theta.data(), act, tan, dd_out.data(), d_theta, d_context, p.dgrad_theta.data(),
      per_row_context_gradient ? nullptr : p.dgrad_context.data(), d_context_rows,
      per_row_context_gradient ? p.dgrad_context.data() : nullptr);
  p.tan_out.assign(tan.out.begin(), tan.out.begin() + rows * layout.out_dim());
  return p;
}

// The suite's parameter: 0 SPN, 1 NPN with a hard gate, 2 NPN with a soft gate.
MlpSpec SpecOfParam(int param) {
  return param == 0   ? Spec(0, nn::NMGate::kHard)
         : param == 1 ? Spec(2, nn::NMGate::kHard)
                      : Spec(2, nn::NMGate::kSoft);
}

class MlpEngineRows : public ::testing::TestWithParam<int> {};

TEST_P(MlpEngineRows, PerRowContextTangentsAgreeWithTheChunkOnes) {
  const MlpSpec spec = SpecOfParam(GetParam());
  const MlpLayout layout(spec);
  Rng rng(7);
  const int64_t rows = 5, ctx = spec.context_dim;
  const std::vector<float> theta = Random(static_cast<size_t>(layout.size()), rng);
  const std::vector<float> obs = Random(static_cast<size_t>(rows * spec.obs_dim), rng, 1.0);
  const std::vector<float> actions = {0, 2, 1, 1, 0};
  const std::vector<float> context = Random(static_cast<size_t>(ctx), rng);
  const std::vector<float> v = Random(theta.size(), rng);
  const std::vector<float> d = Random(static_cast<size_t>(ctx), rng);

  // The same direction on every row is the shared direction.
  std::vector<float> repeated;
  for (int64_t r = 0; r < rows; ++r) repeated.insert(repeated.end(), d.begin(), d.end());
  const Pass shared =
      RunPass(layout, theta, obs, actions, rows, context, v.data(), d.data(), nullptr, false);
  const Pass per_row = RunPass(layout, theta, obs, actions, rows, context, v.data(), nullptr,
                               repeated.data(), false);
  ExpectClose(per_row.tan_out, shared.tan_out, "output tangent");
  ExpectClose(per_row.dgrad_theta, shared.dgrad_theta, "parameter-gradient tangent");
  ExpectClose(per_row.dgrad_context, shared.dgrad_context, "context-gradient tangent");

  // Per-row context-gradient tangents sum to the chunk's.
  const Pass rows_out =
      RunPass(layout, theta, obs, actions, rows, context, v.data(), d.data(), nullptr, true);
  std::vector<float> summed(static_cast<size_t>(ctx), 0.0f);
  for (int64_t r = 0; r < rows; ++r) {
    for (int64_t k = 0; k < ctx; ++k) summed[k] += rows_out.dgrad_context[r * ctx + k];
  }
  ExpectClose(summed, shared.dgrad_context, "summed per-row context gradients");

  // Distinct directions per row: each row as if alone with its own direction.
  const std::vector<float> directions = Random(static_cast<size_t>(rows * ctx), rng);
  const Pass mixed = RunPass(layout, theta, obs, actions, rows, context, nullptr, nullptr,
                             directions.data(), true);
  std::vector<float> theta_sum(theta.size(), 0.0f);
  for (int64_t r = 0; r < rows; ++r) {
    const std::vector<float> o(obs.begin() + r * spec.obs_dim,
                               obs.begin() + (r + 1) * spec.obs_dim);
    const std::vector<float> a = {actions[static_cast<size_t>(r)]};
    const Pass alone = RunPass(layout, theta, o, a, 1, context, nullptr,
                               directions.data() + r * ctx, nullptr, true);
    const int64_t out_dim = layout.out_dim();
    ExpectClose(std::vector<float>(mixed.tan_out.begin() + r * out_dim,
                                   mixed.tan_out.begin() + (r + 1) * out_dim),
                alone.tan_out, "row output tangent");
    ExpectClose(std::vector<float>(mixed.dgrad_context.begin() + r * ctx,
                                   mixed.dgrad_context.begin() + (r + 1) * ctx),
                alone.dgrad_context, "row context-gradient tangent");
    for (size_t k = 0; k < theta.size(); ++k) theta_sum[k] += alone.dgrad_theta[k];
  }
  ExpectClose(mixed.dgrad_theta, theta_sum, "parameter-gradient tangent, summed over rows");
}

// Backward's per-row context gradients (`grad_context_rows`): each row's is what that row alone
// gives, and they sum to the chunk's ∂L/∂c.
TEST_P(MlpEngineRows, PerRowContextGradientsAreEachRowsOwn) {
  const MlpSpec spec = SpecOfParam(GetParam());
  const MlpLayout layout(spec);
  Rng rng(11);
  const int64_t rows = 5, ctx = spec.context_dim;
  const std::vector<float> theta = Random(static_cast<size_t>(layout.size()), rng);
  const std::vector<float> obs = Random(static_cast<size_t>(rows * spec.obs_dim), rng, 1.0);
  const std::vector<float> actions = {0, 2, 1, 1, 0};
  const std::vector<float> coef = {0.5f, -1.0f, 2.0f, 0.25f, -0.75f};
  const std::vector<float> context = Random(static_cast<size_t>(ctx), rng);
  auto context_gradient = [&](const float* o, const float* a, const float* c, int64_t n,
                              bool per_row) {
    MlpEngine engine(layout);
    PolicyHead head(layout);
    MlpActivations act;
    engine.Forward(theta.data(), context.data(), o, n, act);
    std::vector<float> d_out(static_cast<size_t>(n * layout.out_dim()));
    head.LogProbGradient(act.out.data(), a, c, n, theta.data(), d_out.data(), nullptr);
    std::vector<float> g(static_cast<size_t>(per_row ? n * ctx : ctx), -7.0f);
    engine.Backward(theta.data(), act, d_out.data(), nullptr, per_row ? nullptr : g.data(), false,
                    per_row ? g.data() : nullptr);
    return g;
  };
  const std::vector<float> chunk =
      context_gradient(obs.data(), actions.data(), coef.data(), rows, false);
  const std::vector<float> per_row =
      context_gradient(obs.data(), actions.data(), coef.data(), rows, true);
  std::vector<float> summed(static_cast<size_t>(ctx), 0.0f);
  for (int64_t r = 0; r < rows; ++r) {
    const std::vector<float> alone = context_gradient(
        obs.data() + r * spec.obs_dim, actions.data() + r, coef.data() + r, 1, false);
    ExpectClose(std::vector<float>(per_row.begin() + r * ctx, per_row.begin() + (r + 1) * ctx),
                alone, "row context gradient");
    for (int64_t k = 0; k < ctx; ++k) summed[k] += per_row[r * ctx + k];
  }
  ExpectClose(summed, chunk, "summed per-row context gradients");
  double norm = 0.0;
  for (float x : chunk) norm += std::abs(x);
  EXPECT_GT(norm, 1e-3);  // the comparison is not between zeros
}

INSTANTIATE_TEST_SUITE_P(Gates, MlpEngineRows, ::testing::Values(0, 1, 2));

}  // namespace mlp_engine_rows_test
}  // namespace
}  // namespace neuromod::metarl
