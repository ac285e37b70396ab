// Aggregating byte-equal (observation, action) rows (task_pass.h, RowDedup) leaves the meta-RL
// mathematics unchanged: on one recorded CT-graph batch (depth 2 and depth 4; SPN, NPN with hard
// and soft gates; CAVIA and MAML), the aggregated rows give the dense rows' inner losses and
// adapted points, surrogate loss and meta-gradient, KL Hessian-vector products (explicit,
// operator and shared mixed terms), line-search evaluations and the accepted TRPO step, to 1e-5
// relative — and so do the Fisher products over the post-update rows merged by observation alone
// (MetaObjectiveOptions::kl_rows).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "neuromod/core/config_io.h"
#include "neuromod/core/rng.h"
#include "neuromod/env/registry.h"
#include "neuromod/rl/conjugate_gradient.h"
#include "neuromod/systems/metarl/cavia/meta_objective.h"
#include "neuromod/systems/metarl/cavia/meta_trainer.h"
#include "neuromod/systems/metarl/cavia/task_pass.h"

namespace neuromod::metarl {
namespace {
namespace row_dedup_test {

struct Case {
  std::string name;
  int depth;
  MetaAlgorithm algorithm;
  int64_t nm_size;
  nn::NMGate gate;
};

EnvironmentFactory Factory(int depth) {
  const Json config =
      LoadYamlFile(std::string(NEUROMOD_SOURCE_DIR) + "/configs/envs/ctgraph/metarl_d" +
                   std::to_string(depth) + ".yaml");
  return [config] { return env::MakeEnvironment("ctgraph", config); };
}

MlpSpec Spec(const Case& c) {
  MlpSpec spec;
  spec.obs_dim = c.depth == 2 ? 17 : 65;
  spec.context_dim = c.algorithm == MetaAlgorithm::kCavia ? 4 : 0;
  spec.hidden = {12, 9};
  spec.nm_size = c.nm_size;
  spec.gate = c.gate;
  spec.head = HeadKind::kCategorical;
  spec.action_dim = 3;
  return spec;
}

std::vector<float> InitialTheta(const MlpLayout& layout, uint64_t seed) {
  std::vector<float> theta(static_cast<size_t>(layout.size()));
  Rng rng(seed);
  for (float& x : theta) x = static_cast<float>(0.4 * rng.Normal());
  return theta;
}

// The tasks of `source` re-packed with `mode` and re-adapted at θ (what SampleAndAdapt does).
std::vector<TaskPass> Repack(const std::vector<TaskPass>& source, RowDedup mode,
                             MetaTrainer& trainer) {
  const auto& o = trainer.options();
  const double b = static_cast<double>(o.batch), n = static_cast<double>(source.size());
  std::vector<TaskPass> tasks(source);
  InnerWorkspace workspace;
  for (TaskPass& t : tasks) {
    PackRows(t.pre, t.pre_advantages, -1.0 / b, 0.0, t.pre_rows, mode);
    t.inner_loss =
        InnerStep(trainer.engine(), trainer.head(), trainer.theta().data(),
                  t.context.empty() ? nullptr : t.context.data(), t.pre_rows, o.objective.algorithm,
                  o.objective.fast_lr, t.pre_act, t.adapted, workspace);
    PackRows(t.post, t.post_advantages, -1.0 / (b * n), 1.0 / (b * n), t.post_rows, mode);
  }
  return tasks;
}

double Scale(const std::vector<float>& v) {
  double s = 1e-12;
  for (float x : v) s = std::max(s, static_cast<double>(std::abs(x)));
  return s;
}

void ExpectClose(const std::vector<float>& a, const std::vector<float>& b, const std::string& what,
                 double rtol = 1e-5) {
  ASSERT_EQ(a.size(), b.size()) << what;
  const double scale = Scale(b);
  double worst = 0.0;
  for (size_t i = 0; i < a.size(); ++i) worst = std::max(worst, std::abs(a[i] - b[i]) / scale);
  EXPECT_LE(worst, rtol) << what << ": max |difference| / max |value| = " << worst;
}

void ExpectNear(double a, double b, const std::string& what, double rtol = 1e-5) {
  EXPECT_LE(std::abs(a - b), rtol * std::max(std::abs(b), 1e-12))
      << what << ": " << a << " vs " << b;
}

class RowDedupTest : public ::testing::TestWithParam<Case> {};

TEST_P(RowDedupTest, AggregatedRowsGiveTheDenseQuantities) {
  const Case& c = GetParam();
  const MlpLayout layout(Spec(c));
  MetaTrainerOptions options;
  options.meta_batch = 4;
  options.batch = 10;
  options.objective.algorithm = c.algorithm;
  options.objective.fast_lr = c.algorithm == MetaAlgorithm::kCavia ? 0.5 : 0.1;
  options.dedup = RowDedup::kOff;
  MetaTrainer trainer(layout, InitialTheta(layout, 11), Factory(c.depth), options, 23);
  IterationStats stats;
  trainer.SampleAndAdapt(0, stats);
  EXPECT_EQ(stats.pre_rows, stats.pre_steps);  // kOff: one row per step
  const std::vector<float> theta(trainer.theta().begin(), trainer.theta().end());

  std::vector<TaskPass> dense = Repack(trainer.tasks(), RowDedup::kOff, trainer);
  std::vector<TaskPass> merged = Repack(trainer.tasks(), RowDedup::kOn, trainer);
  int64_t dense_rows = 0, merged_rows = 0;
  for (size_t i = 0; i < dense.size(); ++i) {
    dense_rows += dense[i].pre_rows.rows + dense[i].post_rows.rows;
    merged_rows += merged[i].pre_rows.rows + merged[i].post_rows.rows;
    EXPECT_EQ(merged[i].post_rows.steps, dense[i].post_rows.rows);
    ExpectNear(merged[i].inner_loss, dense[i].inner_loss, "inner loss");
    ExpectClose(merged[i].adapted, dense[i].adapted, "adapted point");
  }
  // CT-graph batches repeat (observation, action) pairs a lot.
  EXPECT_LT(2 * merged_rows, dense_rows) << merged_rows << " of " << dense_rows;

  for (MixedTerm mixed : {MixedTerm::kExplicit, MixedTerm::kOperator, MixedTerm::kShared}) {
    SCOPED_TRACE(MixedTermName(mixed));
    MetaObjectiveOptions o = options.objective;
    o.mixed_term = mixed;
    // The dense side keeps every (observation, action) row for the Fisher products too; the
    // merged side merges the post-update rows by observation for them (kl_rows).
    MetaObjectiveOptions dense_options = o, merged_options = o;
    dense_options.kl_rows = RowDedup::kOff;
    merged_options.kl_rows = RowDedup::kOn;
    MetaObjective a(trainer.engine(), trainer.head(), theta, dense, dense_options);
    MetaObjective m(trainer.engine(), trainer.head(), theta, merged, merged_options);
    const size_t p = theta.size();
    std::vector<float> ga(p), gm(p);
    ExpectNear(m.LossAndGradient(gm), a.LossAndGradient(ga), "surrogate loss");
    ExpectClose(gm, ga, "meta-gradient");
    std::vector<float> v(p), ha(p), hm(p);
    Rng rng(5);
    for (float& x : v) x = static_cast<float>(rng.Normal());
    a.KlHessianVectorProduct(v, ha);
    m.KlHessianVectorProduct(v, hm);
    ExpectClose(hm, ha, "KL Hessian-vector product");
    int64_t post_rows = 0, post_dense = 0;
    for (size_t i = 0; i < merged.size(); ++i) {
      post_rows += merged[i].post_rows.rows;
      post_dense += dense[i].post_rows.rows;
    }
    EXPECT_EQ(a.kl_product_rows(), post_dense);
    // A near-uniform random policy takes several actions in most observations.
    EXPECT_LT(m.kl_product_rows(), post_rows) << "of " << post_rows;
    const double norm = std::sqrt(rl::Dot(ga, ga));
    std::vector<float> moved(theta);
    for (size_t k = 0; k < p; ++k) moved[k] -= static_cast<float>(0.05 * ga[k] / norm);
    const auto ea = a.Evaluate(moved);
    const auto em = m.Evaluate(moved);
    ExpectNear(em.loss, ea.loss, "line-search loss");
    ExpectNear(em.kl, ea.kl, "line-search KL", 1e-4);
    EXPECT_GT(ea.kl, 0.0);
    // The whole TRPO step (CG direction, step size, line search) from θ_old. Ten CG iterations
    // on this small random network's KL Hessian with the reference's damping (1e-5) amplify
    // float32 rounding of the products (equal to 1e-6 above) to percent-level differences of the
    // direction — between any two summation orders, aggregated or not. With damping 0.1 the
    // system is well conditioned and the step itself is compared.
    std::vector<float> ta(theta), tm(theta);
    a.Reset(theta);
    m.Reset(theta);
    rl::TrpoOptions trpo;
    trpo.cg_damping = 0.1;
    const auto ra = rl::TrpoStep(a, ta, trpo);
    const auto rm = rl::TrpoStep(m, tm, trpo);
    EXPECT_EQ(rm.accepted, ra.accepted);
    EXPECT_EQ(rm.line_search_tries, ra.line_search_tries);
    ExpectNear(rm.new_loss, ra.new_loss, "loss after the step");
    std::vector<float> da(p), dm(p);
    for (size_t k = 0; k < p; ++k) {
      da[k] = ta[k] - theta[k];
      dm[k] = tm[k] - theta[k];
    }
    ExpectClose(dm, da, "TRPO step");
  }
}

INSTANTIATE_TEST_SUITE_P(
    CtGraph, RowDedupTest,
    ::testing::Values(Case{"d2_cavia_spn", 2, MetaAlgorithm::kCavia, 0, nn::NMGate::kHard},
                      Case{"d2_cavia_npn_hard", 2, MetaAlgorithm::kCavia, 3, nn::NMGate::kHard},
                      Case{"d2_cavia_npn_soft", 2, MetaAlgorithm::kCavia, 3, nn::NMGate::kSoft},
                      Case{"d2_maml_npn_soft", 2, MetaAlgorithm::kMaml, 3, nn::NMGate::kSoft},
                      Case{"d4_cavia_spn", 4, MetaAlgorithm::kCavia, 0, nn::NMGate::kHard},
                      Case{"d4_cavia_npn_hard", 4, MetaAlgorithm::kCavia, 3, nn::NMGate::kHard},
                      Case{"d4_cavia_npn_soft", 4, MetaAlgorithm::kCavia, 3, nn::NMGate::kSoft}),
    [](const auto& info) { return info.param.name; });

TEST(PackRows, AutoAggregatesOnlyWhenItRemovesATenthOfTheRows) {
  // Four valid steps over two trajectories; observation/action pairs (1,0), (1,0), (2,1), (3,1).
  TaskRollouts r;
  r.steps = 2;
  r.batch = 2;
  r.obs_dim = 1;
  r.action_values = 1;
  r.observations = {1, 2, 1, 3};  // time-major: (t0,b0), (t0,b1), (t1,b0), (t1,b1)
  r.actions = {0, 1, 0, 1};
  r.mask = {1, 1, 1, 1};
  r.lengths = {2, 2};
  const std::vector<float> adv = {0.5f, -1.0f, 0.25f, 2.0f};
  PackedRows dense, on, automatic;
  PackRows(r, adv, -0.5, 0.25, dense, RowDedup::kOff);
  PackRows(r, adv, -0.5, 0.25, on, RowDedup::kOn);
  PackRows(r, adv, -0.5, 0.25, automatic, RowDedup::kAuto);
  ASSERT_EQ(dense.rows, 4);
  EXPECT_EQ(dense.coef, (std::vector<float>{-0.125f, 0.25f, -0.0625f, -0.5f}));
  ASSERT_EQ(on.rows, 3);  // first-occurrence order: (1,0), (2,1), (3,1)
  EXPECT_EQ(on.steps, 4);
  EXPECT_EQ(on.obs, (std::vector<float>{1, 2, 3}));
  EXPECT_EQ(on.actions, (std::vector<float>{0, 1, 1}));
  EXPECT_EQ(on.coef, (std::vector<float>{-0.1875f, 0.25f, -0.5f}));
  EXPECT_EQ(on.kappa, (std::vector<float>{0.25f, 0.125f, 0.125f}));
  EXPECT_EQ(automatic.rows, 3);  // 3 of 4 rows: ≤ 90%
  // Same observation, other action: not merged.
  r.actions = {0, 1, 1, 1};
  PackRows(r, adv, -0.5, 0.25, on, RowDedup::kOn);
  EXPECT_EQ(on.rows, 4);
  EXPECT_EQ(ParseRowDedup("auto"), RowDedup::kAuto);
  EXPECT_THROW(ParseRowDedup("yes"), UsageError);
}

}  // namespace row_dedup_test
}  // namespace
}  // namespace neuromod::metarl
