// One CAVIA meta-update on a fixed recorded batch, against the authors' own code (thesis §4.5.1;
// dlpbc/nm-metarl e90252a `nm_cavia/rl/metalearner.py`, `policies/`, `baseline.py`, `episode.py`,
// run by tools/golden/cavia_update.py, which wrote testdata/cavia_golden.json): the inner losses
// and adapted contexts, the surrogate loss and its meta-gradient, one Hessian-vector product, the
// conjugate-gradient direction, ½sᵀHs and the accepted TRPO step (3 CG iterations; the scripts'
// 10-iteration step by its outcome, see below) — for an SPN and an NPN (hard and soft gate) on a
// CT-graph d2 batch and an SPN and a hard-gate NPN on a 2D-navigation batch.
// The batch goes through the public pieces MetaTrainer uses (FitBaseline, Advantages, PackRows,
// InnerStep, MetaObjective, TrpoStep), in float32; every quantity must match the reference's
// float64 values within 1e-4 relative (vectors: max |Δ| / max |reference|).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "neuromod/core/config.h"
#include "neuromod/core/rng.h"
#include "neuromod/rl/conjugate_gradient.h"
#include "neuromod/rl/trpo.h"
#include "neuromod/systems/metarl/cavia/meta_objective.h"
#include "neuromod/systems/metarl/cavia/task_pass.h"
#include "neuromod/systems/metarl/engine/mlp_layout.h"
#include "neuromod/systems/metarl/engine/policy_head.h"
#include "testing/golden_fixtures.h"

namespace neuromod::metarl {
namespace {
namespace cavia_golden_test {

constexpr double kTolerance = 1e-4;

constexpr const char* kFixture = "src/neuromod/systems/metarl/cavia/testdata/cavia_golden.json";

const Json& Golden() { return testing::GoldenFixture(kFixture); }
const Json& Case(const std::string& name) { return testing::GoldenCase(kFixture, name); }

MlpSpec Spec(const Json& j) {
  MlpSpec spec;
  spec.obs_dim = j.at("obs_dim");
  spec.context_dim = j.at("context_dim");
  spec.hidden = j.at("hidden").get<std::vector<int64_t>>();
  spec.nm_size = j.at("nm_size");
  spec.gate = j.at("gate") == "hard" ? nn::NMGate::kHard : nn::NMGate::kSoft;
  spec.head = j.at("head") == "gaussian" ? HeadKind::kGaussian : HeadKind::kCategorical;
  spec.action_dim = j.at("action_dim");
  return spec;
}

// The generator's parameter / vector draws: splitmix64, u = (z >> 11)·2⁻⁵³, rounded to float32.
double Uniform(uint64_t& state) {
  return static_cast<double>(SplitMix64(state) >> 11) * (1.0 / 9007199254740992.0);
}

std::vector<float> InitialTheta(const MlpLayout& layout, uint64_t seed) {
  std::vector<float> theta;
  uint64_t state = seed;
  for (const ParameterSlot& slot : layout.slots()) {
    double scale = 0.1;
    if (slot.name.ends_with("weight")) {
      scale = std::sqrt(6.0 / static_cast<double>(slot.shape[0] + slot.shape[1]));
    } else if (slot.name == "sigma") {
      scale = 0.3;
    }
    for (int64_t k = 0; k < slot.numel(); ++k) {
      theta.push_back(static_cast<float>((2.0 * Uniform(state) - 1.0) * scale));
    }
  }
  return theta;
}

std::vector<float> FixedVector(size_t n, uint64_t seed) {
  std::vector<float> v(n);
  uint64_t state = seed;
  for (float& x : v) x = static_cast<float>(2.0 * Uniform(state) - 1.0);
  return v;
}

// Recorded episodes → a padded time-major batch, as the sampler writes it.
TaskRollouts Rollouts(const Json& episodes, int64_t obs_dim, int64_t action_values) {
  TaskRollouts r;
  r.batch = static_cast<int64_t>(episodes.size());
  r.obs_dim = obs_dim;
  r.action_values = action_values;
  for (const Json& e : episodes) {
    r.lengths.push_back(static_cast<int64_t>(e.at("rewards").size()));
    r.steps = std::max(r.steps, r.lengths.back());
  }
  const auto cells = static_cast<size_t>(r.steps * r.batch);
  r.observations.assign(cells * static_cast<size_t>(obs_dim), 0.0f);
  r.actions.assign(cells * static_cast<size_t>(action_values), 0.0f);
  r.rewards.assign(cells, 0.0f);
  r.mask.assign(cells, 0.0f);
  for (int64_t b = 0; b < r.batch; ++b) {
    const Json& e = episodes[static_cast<size_t>(b)];
    double ret = 0.0;
    for (int64_t t = 0; t < r.lengths[static_cast<size_t>(b)]; ++t) {
      const auto i = static_cast<size_t>(t * r.batch + b);
      const Json& obs = e.at("obs")[static_cast<size_t>(t)];
      for (int64_t k = 0; k < obs_dim; ++k) {
        r.observations[i * static_cast<size_t>(obs_dim) + static_cast<size_t>(k)] =
            obs[static_cast<size_t>(k)].get<float>();
      }
      const Json& a = e.at("actions")[static_cast<size_t>(t)];
      for (int64_t k = 0; k < action_values; ++k) {
        r.actions[i * static_cast<size_t>(action_values) + static_cast<size_t>(k)] =
            a.is_array() ? a[static_cast<size_t>(k)].get<float>() : a.get<float>();
      }
      r.rewards[i] = e.at("rewards")[static_cast<size_t>(t)].get<float>();
      r.mask[i] = 1.0f;
      ret += r.rewards[i];
    }
    r.terminated.push_back(1);
    r.returns.push_back(ret);
  }
  return r;
}

double VectorError(const std::vector<float>& got, const std::vector<double>& want) {
  EXPECT_EQ(got.size(), want.size());
  double scale = 0.0, diff = 0.0;
  for (size_t i = 0; i < want.size() && i < got.size(); ++i) {
    scale = std::max(scale, std::abs(want[i]));
    diff = std::max(diff, std::abs(static_cast<double>(got[i]) - want[i]));
  }
  return scale > 0.0 ? diff / scale : diff;
}

double ScalarError(double got, double want) {
  return std::abs(got - want) / std::max(std::abs(want), 1e-30);
}

class CaviaGolden : public ::testing::TestWithParam<std::string> {
 protected:
  // Measured relative errors, printed for the record and checked against kTolerance.
  void Check(const std::string& what, double error) {
    std::printf("[golden] %-14s %-24s %.3e\n", GetParam().c_str(), what.c_str(), error);
    EXPECT_LE(error, kTolerance) << what;
  }
};

TEST_P(CaviaGolden, MetaUpdateEqualsTheAuthorsCode) {
  const Json& golden = Golden();
  const Json& c = Case(GetParam());
  const Json& settings = golden.at("settings");
  const Json& batch = golden.at("batches").at(c.at("batch").get<std::string>());
  const MlpLayout layout(Spec(c.at("spec")));
  // The authors' parameter names and neuromod's layout name the same tensors.
  ASSERT_EQ(layout.size(), static_cast<int64_t>(c.at("gradient").size()));
  const std::vector<float> theta = InitialTheta(layout, c.at("theta_seed").get<uint64_t>());
  MlpEngine engine(layout);
  PolicyHead head(layout);
  const double gamma = settings.at("gamma"), tau = settings.at("tau");
  const double fast_lr = settings.at("fast_lr");

  // MetaTrainer::SampleAndAdapt's per-task preparation, on the recorded episodes.
  const Json& tasks_json = batch.at("tasks");
  const auto n = static_cast<int64_t>(tasks_json.size());
  std::vector<TaskPass> tasks(static_cast<size_t>(n));
  InnerWorkspace inner;
  const int64_t ctx = layout.spec().context_dim;
  const double a = head.gaussian() ? static_cast<double>(layout.out_dim()) : 1.0;
  double inner_error = 0.0, context_error = 0.0;
  for (int64_t i = 0; i < n; ++i) {
    const Json& tj = tasks_json[static_cast<size_t>(i)];
    TaskPass& t = tasks[static_cast<size_t>(i)];
    t.pre = Rollouts(tj.at("train"), layout.spec().obs_dim, head.action_values());
    t.post = Rollouts(tj.at("valid"), layout.spec().obs_dim, head.action_values());
    const double b = static_cast<double>(t.pre.batch);
    t.baseline.emplace(t.pre.obs_dim);
    FitBaseline(t.pre, gamma, *t.baseline);
    Advantages(t.pre, *t.baseline, gamma, tau, t.pre_advantages);
    PackRows(t.pre, t.pre_advantages, -1.0 / b, 0.0, t.pre_rows);
    t.context.assign(static_cast<size_t>(ctx), 0.0f);
    t.inner_loss = InnerStep(engine, head, theta.data(), t.context.data(), t.pre_rows,
                             MetaAlgorithm::kCavia, fast_lr, t.pre_act, t.adapted, inner);
    Advantages(t.post, *t.baseline, gamma, tau, t.post_advantages);
    const double bp = static_cast<double>(t.post.batch);
    PackRows(t.post, t.post_advantages, -1.0 / (bp * static_cast<double>(n)),
             1.0 / (bp * static_cast<double>(n) * a), t.post_rows);
    inner_error = std::max(inner_error,
                           ScalarError(t.inner_loss, c.at("inner_loss")[static_cast<size_t>(i)]));
    context_error = std::max(
        context_error,
        VectorError(t.adapted,
                    c.at("adapted_context")[static_cast<size_t>(i)].get<std::vector<double>>()));
  }
  Check("inner loss", inner_error);
  Check("adapted context", context_error);

  MetaObjectiveOptions options;
  options.fast_lr = fast_lr;
  rl::TrpoOptions trpo;
  trpo.max_kl = settings.at("max_kl");
  trpo.cg_iterations = settings.at("cg_iters");
  trpo.cg_damping = settings.at("cg_damping");
  trpo.line_search_steps = settings.at("ls_max_steps");
  trpo.backtrack_ratio = settings.at("ls_backtrack_ratio");
  const auto p = static_cast<size_t>(layout.size());
  const auto damping = static_cast<float>(trpo.cg_damping);
  for (MixedTerm mixed : {MixedTerm::kExplicit, MixedTerm::kOperator, MixedTerm::kShared}) {
    SCOPED_TRACE(MixedTermName(mixed));
    const std::string tag = mixed == MixedTerm::kExplicit ? "" : " (" + MixedTermName(mixed) + ")";
    options.mixed_term = mixed;
    MetaObjective objective(engine, head, theta, tasks, options);
    std::vector<float> gradient(p);
    Check("surrogate loss" + tag, ScalarError(objective.LossAndGradient(gradient), c.at("loss")));
    Check("meta-gradient" + tag,
          VectorError(gradient, c.at("gradient").get<std::vector<double>>()));
    // The reference's product includes the damping: hessian_vector_product(damping=cg_damping).
    const std::vector<float> v = FixedVector(p, c.at("vector_seed").get<uint64_t>());
    std::vector<float> hv(p);
    objective.KlHessianVectorProduct(v, hv);
    for (size_t k = 0; k < p; ++k) hv[k] += damping * v[k];
    Check("Hessian-vector product" + tag, VectorError(hv, c.at("hvp").get<std::vector<double>>()));
    const rl::LinearOperator damped = [&](std::span<const float> x, std::span<float> out) {
      objective.KlHessianVectorProduct(x, out);
      for (size_t k = 0; k < p; ++k) out[k] += damping * x[k];
    };
    std::vector<float> direction(p);
    const int golden_iters = settings.at("golden_cg_iters");
    rl::ConjugateGradient(
        damped, gradient, direction,
        {.iterations = golden_iters, .residual_tolerance = trpo.cg_residual_tolerance});
    Check("CG direction" + tag,
          VectorError(direction, c.at("cg_direction").get<std::vector<double>>()));

    // The whole step on a fresh objective (what MetaTrainer::MetaUpdate runs), with the CG
    // iterations whose direction is recorded: every quantity matches, with shs's (H + δI)s from
    // the CG's products (the default) and from the reference's extra product.
    for (rl::ShsProduct shs :
         {rl::ShsProduct::kFromConjugateGradient, rl::ShsProduct::kExtraProduct}) {
      SCOPED_TRACE("shs " + rl::ShsProductName(shs));
      rl::TrpoOptions golden_trpo = trpo;
      golden_trpo.cg_iterations = golden_iters;
      golden_trpo.shs = shs;
      MetaObjective step_objective(engine, head, theta, tasks, options);
      std::vector<float> after(theta);
      const rl::TrpoStepResult r = rl::TrpoStep(step_objective, after, golden_trpo);
      EXPECT_EQ(r.hessian_products, golden_iters + (shs == rl::ShsProduct::kExtraProduct ? 1 : 0));
      Check("shs" + tag, ScalarError(r.shs, c.at("shs")));
      ASSERT_EQ(r.accepted, c.at("accepted").get<bool>());
      ASSERT_EQ(r.line_search_tries, c.at("line_search_tries").get<int>());
      EXPECT_DOUBLE_EQ(r.step_size, c.at("step_size").get<double>());
      if (r.accepted) {
        const double improve = c.at("improve");
        Check("line-search loss" + tag,
              ScalarError(r.new_loss, c.at("loss").get<double>() + improve));
        Check("line-search improvement" + tag, ScalarError(r.new_loss - r.old_loss, improve));
        Check("line-search KL" + tag, ScalarError(r.kl, c.at("kl")));
        // θ_new − θ_old against the reference's −α·s/λ.
        const double alpha = c.at("step_size"), lagrange = c.at("lagrange");
        const std::vector<double> s = c.at("cg_direction");
        std::vector<float> moved(p);
        std::vector<double> want(p);
        for (size_t k = 0; k < p; ++k) {
          moved[k] = after[k] - theta[k];
          want[k] = -alpha * s[k] / lagrange;
        }
        Check("TRPO step" + tag, VectorError(moved, want));
      }
    }

    // The scripts' 10 CG iterations: the KL Hessian has rank ≪ P (the rest is the damping), so
    // float32 rounding of the products moves the late CG iterates (the reference's own float64 CG
    // moves by 1e-2..1e-1 under 1e-7 relative noise; docs/fidelity.md). Its outcome is compared
    // and printed; the step must still be a valid TRPO step when the reference's is.
    MetaObjective objective10(engine, head, theta, tasks, options);
    std::vector<float> after10(theta);
    const rl::TrpoStepResult r10 = rl::TrpoStep(objective10, after10, trpo);
    const Json& c10 = c.at("cg10");
    std::printf("[golden] %-14s %-24s shs %.3e (ours %.6g, reference %.6g), tries %d vs %d\n",
                GetParam().c_str(), ("10-iteration step" + tag).c_str(),
                ScalarError(r10.shs, c10.at("shs")), r10.shs, c10.at("shs").get<double>(),
                r10.line_search_tries, c10.at("line_search_tries").get<int>());
    if (c10.at("accepted").get<bool>()) {
      EXPECT_TRUE(r10.accepted);
      EXPECT_LT(r10.new_loss, r10.old_loss);
      EXPECT_LT(r10.kl, trpo.max_kl);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Cases, CaviaGolden,
                         ::testing::Values("ct-spn", "ct-npn-hard", "ct-npn-soft", "nav-spn",
                                           "nav-npn-hard"),
                         [](const ::testing::TestParamInfo<std::string>& info) {
                           std::string name = info.param;
                           std::replace(name.begin(), name.end(), '-', '_');
                           return name;
                         });

}  // namespace cavia_golden_test
}  // namespace
}  // namespace neuromod::metarl
