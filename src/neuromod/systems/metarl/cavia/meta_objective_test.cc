// The engine's meta-objective (CAVIA and MAML, second order through the inner step) against the
// literal autograd implementation of the reference (double backprop, float64): surrogate loss,
// meta-gradient, KL Hessian-vector products, line-search evaluations; the finite-difference
// product against the exact one; and one full TRPO iteration respecting the KL bound.
#include "neuromod/systems/metarl/cavia/meta_objective.h"

#include <ATen/CPUGeneratorImpl.h>
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "neuromod/core/config_io.h"
#include "neuromod/env/registry.h"
#include "neuromod/nn/libtorch.h"
#include "neuromod/rl/conjugate_gradient.h"
#include "neuromod/systems/metarl/cavia/autograd_objective.h"
#include "neuromod/systems/metarl/cavia/meta_trainer.h"
#include "neuromod/systems/metarl/cavia/policy.h"

namespace neuromod::metarl {
namespace {
namespace meta_objective_test {

struct Config {
  std::string name;
  bool navigation;
  MetaAlgorithm algorithm;
  int64_t nm_size;
  nn::NMGate gate;
};

EnvironmentFactory Factory(bool navigation) {
  if (navigation) {
    return [] { return env::MakeEnvironment("nav2d", Json{{"max_episode_steps", 12}}); };
  }
  const Json config =
      LoadYamlFile(std::string(NEUROMOD_SOURCE_DIR) + "/configs/envs/ctgraph/metarl_d2.yaml");
  return [config] { return env::MakeEnvironment("ctgraph", config); };
}

MlpSpec Spec(const Config& s) {
  MlpSpec spec;
  spec.obs_dim = s.navigation ? 2 : 17;
  spec.context_dim = s.algorithm == MetaAlgorithm::kCavia ? 3 : 0;
  spec.hidden = {10, 7};
  spec.nm_size = s.nm_size;
  spec.gate = s.gate;
  spec.head = s.navigation ? HeadKind::kGaussian : HeadKind::kCategorical;
  spec.action_dim = s.navigation ? 2 : 3;
  return spec;
}

struct Prepared {
  MlpLayout layout;
  MetaPolicy policy;
  std::unique_ptr<MetaTrainer> trainer;
  IterationStats stats;
  MetaTrainerOptions options;
  explicit Prepared(const Config& s)
      : layout(Spec(s)), policy(Spec(s), at::make_generator<at::CPUGeneratorImpl>(3)) {
    options.meta_batch = 3;
    options.batch = 4;
    options.objective.algorithm = s.algorithm;
    options.objective.fast_lr = s.algorithm == MetaAlgorithm::kCavia ? 0.5 : 0.1;
    std::vector<float> theta(static_cast<size_t>(layout.size()));
    torch::Tensor t = policy->FlatParameters();
    t = t + 0.3 * torch::randn({layout.size()}, at::make_generator<at::CPUGeneratorImpl>(4));
    std::copy_n(t.data_ptr<float>(), theta.size(), theta.begin());
    trainer = std::make_unique<MetaTrainer>(layout, theta, Factory(s.navigation), options, 17);
    trainer->SampleAndAdapt(0, stats);
  }
};

std::vector<Config> Configs() {
  return {{"cavia-nav-npn-hard", true, MetaAlgorithm::kCavia, 3, nn::NMGate::kHard},
          {"cavia-nav-npn-soft", true, MetaAlgorithm::kCavia, 3, nn::NMGate::kSoft},
          {"cavia-ct-spn", false, MetaAlgorithm::kCavia, 0, nn::NMGate::kHard},
          {"cavia-ct-npn-soft", false, MetaAlgorithm::kCavia, 2, nn::NMGate::kSoft},
          {"maml-ct-npn-soft", false, MetaAlgorithm::kMaml, 2, nn::NMGate::kSoft},
          {"maml-nav-spn", true, MetaAlgorithm::kMaml, 0, nn::NMGate::kHard}};
}

void ExpectVectorsClose(const std::vector<float>& a, const std::vector<float>& b,
                        const std::string& what, double rtol) {
  ASSERT_EQ(a.size(), b.size());
  double scale = 1e-8;
  for (float v : b) scale = std::max(scale, static_cast<double>(std::abs(v)));
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_NEAR(a[i], b[i], rtol * scale) << what << " entry " << i;
  }
}

TEST(MetaObjective, EngineMatchesTheReferenceAutogradComputation) {
  for (const Config& s : Configs()) {
    SCOPED_TRACE(s.name);
    Prepared run(s);
    auto& trainer = *run.trainer;
    const std::vector<float> theta(trainer.theta().begin(), trainer.theta().end());
    for (MixedTerm mixed : {MixedTerm::kExplicit, MixedTerm::kOperator, MixedTerm::kShared}) {
      SCOPED_TRACE(MixedTermName(mixed));
      MetaObjectiveOptions options = run.options.objective;
      options.mixed_term = mixed;
      MetaObjective engine(trainer.engine(), trainer.head(), theta, trainer.tasks(), options);
      EXPECT_EQ(engine.explicit_jacobians(),
                s.algorithm == MetaAlgorithm::kCavia && mixed == MixedTerm::kExplicit);
      EXPECT_EQ(engine.shared_pre_rows(),
                s.algorithm == MetaAlgorithm::kCavia && mixed == MixedTerm::kShared);
      AutogradMetaObjective reference(run.policy, theta, trainer.tasks(), run.options.objective,
                                      torch::kFloat64);
      // The inner losses agree with the reference's inner_loss.
      for (size_t i = 0; i < trainer.tasks().size(); ++i) {
        const auto adapted =
            reference.Adapt(torch::tensor(theta, torch::kFloat64).requires_grad_(true), i);
        EXPECT_NEAR(trainer.tasks()[i].inner_loss, adapted.inner_loss.item<double>(),
                    1e-5 * (1 + std::abs(adapted.inner_loss.item<double>())));
      }
      const size_t n = theta.size();
      std::vector<float> g1(n), g2(n);
      const double l1 = engine.LossAndGradient(g1);
      const double l2 = reference.LossAndGradient(g2);
      EXPECT_NEAR(l1, l2, 1e-6 * (1 + std::abs(l2)));
      ExpectVectorsClose(g1, g2, "meta-gradient", 2e-4);
      std::vector<float> v(n);
      Rng rng(5);
      for (float& x : v) x = static_cast<float>(rng.Normal());
      std::vector<float> h1(n), h2(n);
      engine.KlHessianVectorProduct(v, h1);
      reference.KlHessianVectorProduct(v, h2);
      ExpectVectorsClose(h1, h2, "Hessian-vector product", 2e-4);
      // The line search's evaluation at θ − 0.05·g/‖g‖.
      const double norm = std::sqrt(rl::Dot(g1, g1));
      std::vector<float> moved(theta);
      for (size_t k = 0; k < n; ++k) moved[k] -= static_cast<float>(0.05 * g1[k] / norm);
      const auto e1 = engine.Evaluate(moved);
      const auto e2 = reference.Evaluate(moved);
      EXPECT_NEAR(e1.loss, e2.loss, 1e-5 * (1 + std::abs(e2.loss)));
      EXPECT_NEAR(e1.kl, e2.kl, 1e-4 * e2.kl + 1e-9);
      EXPECT_GT(e1.kl, 0.0);
      EXPECT_LT(e1.loss, l1);  // a small step against the gradient improves the surrogate
    }
  }
}

TEST(MetaObjective, FiniteDifferenceProductApproximatesTheExactOne) {
  for (const Config& s : {Configs()[1], Configs()[3]}) {
    SCOPED_TRACE(s.name);
    Prepared run(s);
    auto& trainer = *run.trainer;
    const std::vector<float> theta(trainer.theta().begin(), trainer.theta().end());
    MetaObjectiveOptions fd_options = run.options.objective;
    fd_options.hvp = HvpMode::kFiniteDifference;
    fd_options.finite_difference_eps = 1e-2;  // large enough for float32 differences here
    MetaObjective exact(trainer.engine(), trainer.head(), theta, trainer.tasks(),
                        run.options.objective);
    MetaObjective fd(trainer.engine(), trainer.head(), theta, trainer.tasks(), fd_options);
    std::vector<float> g(theta.size());
    exact.LossAndGradient(g);
    fd.LossAndGradient(g);
    std::vector<float> v(theta.size()), h1(theta.size()), h2(theta.size());
    Rng rng(9);
    for (float& x : v) x = static_cast<float>(rng.Normal());
    exact.KlHessianVectorProduct(v, h1);
    fd.KlHessianVectorProduct(v, h2);
    const double cosine = rl::Dot(h1, h2) / std::sqrt(rl::Dot(h1, h1) * rl::Dot(h2, h2));
    EXPECT_GT(cosine, 0.999);
    EXPECT_NEAR(std::sqrt(rl::Dot(h2, h2) / rl::Dot(h1, h1)), 1.0, 0.02);
  }
}

TEST(MetaObjective, TrpoIterationStaysInsideTheKlBound) {
  for (const Config& s : Configs()) {
    SCOPED_TRACE(s.name);
    Prepared run(s);
    run.trainer->MetaUpdate(run.stats);
    const auto& r = run.stats.trpo;
    EXPECT_EQ(r.cg_iterations, 10);
    if (r.accepted) {
      EXPECT_LT(r.kl, run.options.trpo.max_kl);
      EXPECT_LT(r.new_loss, r.old_loss);
    }
    EXPECT_GT(run.stats.env_steps, 0);
  }
}

}  // namespace meta_objective_test
}  // namespace
}  // namespace neuromod::metarl
