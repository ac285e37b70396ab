// PEARL: the product-of-Gaussians posterior and the KL against closed forms, the gradient step's
// target update, determinism, and a miniature meta-training run on point-robot.
#include <ATen/CPUGeneratorImpl.h>
#include <gtest/gtest.h>

#include <cmath>

#include "neuromod/core/error.h"
#include "neuromod/env/registry.h"
#include "neuromod/nn/libtorch.h"
#include "neuromod/systems/metarl/pearl/pearl_algorithm.h"
#include "neuromod/systems/metarl/pearl/pearl_posterior.h"

namespace neuromod::metarl {
namespace {
namespace pearl_test {

TEST(PearlPosterior, ProductOfGaussiansMatchesClosedForm) {
  // Task 0: factors N(1, 1), N(3, 3): σ² = 1/(1 + 1/3) = 0.75, μ = 0.75 (1/1 + 3/3) = 1.5.
  // Task 1: N(2, 0) (clamped to 1e-7) and N(0, 1): σ² = 1/(1e7 + 1), μ = σ² · 2e7.
  const auto means = torch::tensor({1.0f, 3.0f, 2.0f, 0.0f}).reshape({2, 2, 1});
  const auto variances = torch::tensor({1.0f, 3.0f, 0.0f, 1.0f}).reshape({2, 2, 1});
  const auto p = ProductOfGaussians(means, variances);
  EXPECT_NEAR(p.variance[0][0].item<double>(), 0.75, 1e-6);
  EXPECT_NEAR(p.mean[0][0].item<double>(), 1.5, 1e-6);
  EXPECT_NEAR(p.variance[1][0].item<double>(), 1.0 / (1e7 + 1.0), 1e-12);
  EXPECT_NEAR(p.mean[1][0].item<double>(), 2e7 / (1e7 + 1.0), 1e-5);
  // Encoder outputs: [μ | pre-softplus]; softplus(0) = log 2 for both factors of one dim:
  // σ² = log2 / 2, μ = (1 + 3)/2 = 2.
  const auto params = torch::tensor({1.0f, 0.0f, 3.0f, 0.0f}).reshape({1, 2, 2});
  const auto q = PosteriorFromEncoderOutput(params, 1);
  EXPECT_NEAR(q.variance.item<double>(), std::log(2.0) / 2.0, 1e-6);
  EXPECT_NEAR(q.mean.item<double>(), 2.0, 1e-6);
}

TEST(PearlPosterior, KlToUnitPriorIsSummedOverDimensionsAndTasks) {
  // KL(N(1, 2) || N(0, 1)) = ½(2 + 1 − 1) − ½ log 2 = 0.653426; KL(N(0, 1) || N(0, 1)) = 0.
  GaussianPosterior p{torch::tensor({1.0f, 0.0f, 1.0f, 0.0f}).reshape({2, 2}),
                      torch::tensor({2.0f, 1.0f, 2.0f, 1.0f}).reshape({2, 2})};
  EXPECT_NEAR(KlToUnitPrior(p).item<double>(), 2 * (1.0 - 0.5 * std::log(2.0)), 1e-6);
  EXPECT_NEAR(KlToUnitPrior(UnitPrior(3, 5)).item<double>(), 0.0, 1e-9);
}

TEST(PearlPosterior, SamplesAreReparameterised) {
  auto gen = at::make_generator<at::CPUGeneratorImpl>(3);
  GaussianPosterior p{torch::full({1, 4}, 2.0f), torch::full({1, 4}, 0.25f)};
  const auto z = SampleLatent(p, gen);
  auto gen2 = at::make_generator<at::CPUGeneratorImpl>(3);
  const auto eps = at::normal(0.0, 1.0, {1, 4}, gen2, torch::TensorOptions().dtype(torch::kFloat));
  EXPECT_TRUE(torch::allclose(z, 2.0 + 0.5 * eps));
}

PearlOptions Tiny() {
  PearlOptions o = PearlPreset("point-robot");
  o.num_train_tasks = 3;
  o.num_eval_tasks = 2;
  o.env_config = Json{{"num_tasks", 4}};
  o.net_size = 16;
  o.encoder_size = 8;
  o.meta_batch = 2;
  o.batch_size = 8;
  o.embedding_batch_size = o.embedding_mini_batch_size = 10;
  o.num_initial_steps = 150;  // rounded up to whole trajectories: 2 × 100
  o.num_tasks_sample = 1;
  o.num_steps_prior = 50;
  o.num_extra_rl_steps_posterior = 150;
  o.num_train_steps_per_itr = 3;
  o.num_steps_per_eval = 200;
  return o;
}

TEST(PearlLearner, TrainStepUpdatesEveryNetworkAndPolyakAveragesTheTargetV) {
  PearlAlgorithm pearl(Tiny(), 7);
  for (int64_t task : pearl.train_tasks()) pearl.CollectData(task, 100, 0, true);
  PearlLearner& learner = pearl.learner();
  auto snapshot = [](torch::nn::Module& m) {
    std::vector<torch::Tensor> out;
    for (auto& p : m.parameters()) out.push_back(p.detach().clone());
    return out;
  };
  const auto encoder0 = snapshot(*learner.encoder()), policy0 = snapshot(*learner.policy());
  const auto qf0 = snapshot(*learner.qf1()), target0 = snapshot(*learner.target_vf());
  const PearlLosses losses = pearl.TrainStep();
  EXPECT_TRUE(std::isfinite(losses.qf_loss) && std::isfinite(losses.vf_loss) &&
              std::isfinite(losses.policy_loss) && losses.kl_div >= 0.0);
  auto changed = [](const std::vector<torch::Tensor>& before, torch::nn::Module& m) {
    const auto now = m.parameters();
    for (size_t i = 0; i < now.size(); ++i) {
      if (!torch::equal(before[i], now[i])) return true;
    }
    return false;
  };
  EXPECT_TRUE(changed(encoder0, *learner.encoder()));
  EXPECT_TRUE(changed(policy0, *learner.policy()));
  EXPECT_TRUE(changed(qf0, *learner.qf1()));
  // V̄ ← 0.995 V̄ + 0.005 V (V already stepped).
  const auto target = learner.target_vf()->parameters();
  const auto v = learner.vf()->parameters();
  for (size_t i = 0; i < target.size(); ++i) {
    EXPECT_TRUE(torch::allclose(target[i], target0[i] * 0.995 + v[i] * 0.005, 1e-6, 1e-7)) << i;
  }
}

TEST(PearlAlgorithm, MiniatureRunCollectsAsOysterDoesAndIsDeterministic) {
  PearlAlgorithm a(Tiny(), 11), b(Tiny(), 11);
  EXPECT_EQ(a.train_tasks(), (std::vector<int64_t>{0, 1, 2}));
  EXPECT_EQ(a.eval_tasks(), (std::vector<int64_t>{2, 3}));  // tasks[-2:] of 4
  const auto sa = a.RunIteration();
  const auto sb = b.RunIteration();
  // Initial pool: 3 tasks × 200 (150 rounded up to 2 trajectories of 100); then one task with
  // 100 prior steps (50 rounded up) and 200 extra posterior steps.
  EXPECT_EQ(sa.env_steps, 3 * 200 + 100 + 200);
  int64_t replay = 0, encoder = 0;
  for (int64_t t : a.train_tasks()) {
    replay += a.replay_buffer(t).size();
    encoder += a.encoder_buffer(t).size();
  }
  EXPECT_EQ(replay, 900);
  // The sampled task's encoder buffer was cleared and refilled with its 100 prior steps only.
  EXPECT_EQ(encoder, 2 * 200 + 100);
  EXPECT_EQ(sa.last_losses.qf_loss, sb.last_losses.qf_loss);
  EXPECT_EQ(sa.last_losses.policy_loss, sb.last_losses.policy_loss);
  // Meta-test: per task and trajectory; posterior after trajectory n >= 2.
  const auto test = a.MetaTest(a.eval_tasks(), 4);
  ASSERT_EQ(test.returns.size(), 2u);
  ASSERT_EQ(test.returns[0].size(), 4u);
  EXPECT_NEAR(test.mean_per_trajectory[3], (test.returns[0][3] + test.returns[1][3]) / 2, 1e-9);
  for (const auto& task : test.returns) {
    for (double r : task) EXPECT_LT(r, 0.0);  // −distance every step
  }
  EXPECT_TRUE(std::isfinite(a.EvaluateTasks(a.eval_tasks())));
}

TEST(PearlOptions, BadConfigsAreConfigErrorsNamingTheKey) {
  auto expect_error = [](const Json& config, const std::string& key) {
    try {
      PearlSchema().Parse(config);
      FAIL() << config.dump();
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
    }
  };
  expect_error({{"env", "ant-dir"}}, "env");
  expect_error({{"meta_batch", 0}}, "meta_batch");
  expect_error({{"embedding_batch_size", 100}, {"embedding_mini_batch_size", 30}},
               "embedding_mini_batch_size");
  EXPECT_THROW(PearlPreset("humanoid-dir"), ConfigError);
  // A cheetah without PEARL's task set has no task indices.
  if (env::EnvironmentRegistry::Global().entries().count("cheetah-vel")) {
    PearlOptions o = PearlPreset("cheetah-vel");
    o.env_config = Json::object();
    EXPECT_THROW(PearlAlgorithm(o, 0), ConfigError);
  }
}

}  // namespace pearl_test
}  // namespace
}  // namespace neuromod::metarl
