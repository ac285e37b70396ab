#include "neuromod/rl/gaussian/gaussian_ppo.h"

#include <ATen/CPUGeneratorImpl.h>
#include <gtest/gtest.h>

#include <cmath>

#include "neuromod/core/error.h"
#include "neuromod/nn/libtorch.h"
#include "neuromod/rl/gaussian/diagonal_gaussian.h"
#include "neuromod/rl/gaussian/target_test_env.h"

namespace neuromod::rl {
namespace {
namespace gaussian_ppo_test {

at::Generator Gen(uint64_t seed) { return at::make_generator<at::CPUGeneratorImpl>(seed); }

TEST(RunningNormalizer, MatchesTheReferenceRecurrence) {
  // Reference RunningStatsNormalizer on 1, 2, 4: after each update, (x − m)/√(v + 1e-6) with the
  // population variance of the samples so far.
  RunningNormalizer centred(1, true);
  const float xs[3] = {1.0f, 2.0f, 4.0f};
  const double means[3] = {1.0, 1.5, 7.0 / 3.0};
  const double vars[3] = {0.0, 0.25, (1 + 4 + 16) / 3.0 - 49.0 / 9.0};
  for (int i = 0; i < 3; ++i) {
    float x = xs[i];
    centred.Normalize(&x, 1, 1, true);
    EXPECT_NEAR(x, (xs[i] - means[i]) / std::sqrt(vars[i] + 1e-6), 1e-4) << i;
  }
  // Read-only use leaves the statistics; rewards are scaled, not centred.
  float y = 4.0f;
  centred.Normalize(&y, 1, 1, false);
  EXPECT_EQ(centred.count(), 3.0);
  RunningNormalizer scaled(1, false);
  float r1 = 2.0f, r2 = 4.0f;
  scaled.Normalize(&r1, 1, 1, true);
  scaled.Normalize(&r2, 1, 1, true);
  EXPECT_NEAR(r2, 4.0 / std::sqrt(1.0 + 1e-6), 1e-5);  // v = 1 after {2, 4}
  // State round trip; only the first `dim` values of each strided row are touched.
  RunningNormalizer copy(1, true);
  copy.SetState(centred.State());
  float row[2] = {3.0f, 9.0f}, row2[2] = {3.0f, 9.0f};
  centred.Normalize(row, 1, 2, false);
  copy.Normalize(row2, 1, 2, false);
  EXPECT_EQ(row[0], row2[0]);
  EXPECT_EQ(row[1], 9.0f);
}

// Mean, log σ and value are free parameters (input ignored).
class FreeGaussian : public GaussianActorCriticImpl {
 public:
  FreeGaussian() {
    mean = register_parameter("mean", torch::tensor({0.2f}));
    log_std = register_parameter("log_std", torch::tensor({-0.5f}));
    value = register_parameter("value", torch::tensor({0.3f}));
  }
  GaussianOutput Forward(const torch::Tensor& x) override {
    const int64_t b = x.size(0);
    return {mean.expand({b, 1}), log_std.expand({b, 1}), value.expand({b})};
  }
  torch::Tensor mean, log_std, value;
};

TEST(GaussianPpo, LossMatchesHandComputedValues) {
  FreeGaussian net;
  PpoOptions o;
  o.ppo_ratio_clip = 0.2;
  o.entropy_weight = 0.01;
  // Two samples: a = 0.2 (at the mean), a = 1.2; old log-probs chosen so ratio 1 and e^0.5.
  const double sigma = std::exp(-0.5);
  const double half_log_2pi = 0.5 * std::log(2 * M_PI);
  const double lp0 = 0.5 - half_log_2pi;  // −log σ − ½ln2π
  const double lp1 = -0.5 / (sigma * sigma) + 0.5 - half_log_2pi;
  GaussianSamples s;
  s.states = torch::zeros({2, 1});
  s.actions = torch::tensor({{0.2f}, {1.2f}});
  s.old_log_probs = torch::tensor({static_cast<float>(lp0), static_cast<float>(lp1 - 0.5)});
  s.returns = torch::tensor({1.0f, -1.0f});
  s.advantages = torch::tensor({1.0f, 2.0f});
  const PpoLoss loss = ComputeGaussianPpoLoss(net, s, o);
  // ρ = (1, e^0.5 ≈ 1.65): the second is clipped to 1.2 (A > 0): policy = −(1 + 2.4)/2.
  EXPECT_NEAR(loss.policy.item<double>(), -(1.0 + 1.2 * 2.0) / 2.0, 1e-5);
  EXPECT_NEAR(loss.entropy.item<double>(), 0.5 + half_log_2pi - 0.5, 1e-6);
  EXPECT_NEAR(loss.value.item<double>(), 0.5 * (0.49 + 1.69) / 2.0, 1e-6);
  EXPECT_NEAR(
      loss.total.item<double>(),
      loss.policy.item<double>() - 0.01 * loss.entropy.item<double>() + loss.value.item<double>(),
      1e-6);
  // Gradient w.r.t. the mean: only the unclipped first sample (a = μ) contributes through ρ, and
  // ∂log π/∂μ = (a − μ)/σ² = 0 there.
  loss.total.backward();
  EXPECT_NEAR(net.mean.grad().item<double>(), 0.0, 1e-6);
  // ∂/∂log σ: −½·A_0·((a−μ)²/σ² − 1) − c_H = 0.5 − 0.01.
  EXPECT_NEAR(net.log_std.grad().item<double>(), 0.5 - 0.01, 1e-5);
}

GaussianNetOptions SmallNet() {
  return GaussianNetOptions(4, 1).hidden_sizes({16, 16});  // obs (2) + label (2)
}

TEST(GaussianMlpActorCritic, ShapesClampAndHeads) {
  GaussianMlpActorCriticImpl net(SmallNet().num_heads(2), Gen(1));
  const auto out = net.Forward(torch::ones({3, 4}));
  EXPECT_EQ(out.mean.sizes(), (std::vector<int64_t>{3, 1}));
  EXPECT_EQ(out.value.sizes(), (std::vector<int64_t>{3}));
  // Heads start at 1e-3 scale: log σ ≈ 0 (σ ≈ 1), inside the clamp.
  EXPECT_NEAR(out.log_std.abs().max().item<double>(), 0.0, 0.05);
  {
    torch::NoGradGuard no_grad;
    for (auto& item : net.named_parameters()) {
      if (item.key().find("log_std_1.bias") != std::string::npos) item.value().fill_(5.0f);
    }
  }
  net.SetTask(1, true);
  EXPECT_NEAR(net.Forward(torch::ones({1, 4})).log_std.item<double>(), 0.4055, 1e-5);
  net.SetTask(0, false);
  EXPECT_LT(net.Forward(torch::ones({1, 4})).log_std.item<double>(), 0.1);
  // State-independent log σ: one [1, A] parameter starting at 0.
  GaussianMlpActorCriticImpl flat(SmallNet().log_std(LogStdKind::kParameter), Gen(1));
  EXPECT_EQ(flat.Forward(torch::ones({5, 4})).log_std.sizes(), (std::vector<int64_t>{1, 1}));
  EXPECT_EQ(flat.Forward(torch::ones({5, 4})).log_std.item<float>(), 0.0f);
}

struct Trained {
  double mean_action = 0.0;
  std::vector<float> first_params;
};

Trained TrainOnTarget(float target, int iterations, uint64_t seed, double lr = 3e-3) {
  PpoOptions o;
  o.learning_rate = lr;
  o.rollout_length = 32;
  o.num_mini_batches = 4;
  o.entropy_weight = 0.0;
  o.ppo_ratio_clip = 0.2;
  o.gae_tau = 0.97;
  GaussianOptions g;
  auto net = std::make_shared<GaussianMlpActorCriticImpl>(SmallNet(), Gen(seed));
  auto envs = testing::MakeTargets(target);
  GaussianPpo ppo(o, g, net, Gen(seed + 1), ObservationEncoder(envs->single_observation_space(), 2),
                  envs->single_action_space());
  for (int i = 0; i < iterations; ++i) {
    PpoIterationStats stats;
    ppo.CollectRollout(*envs, 0, stats);
    ppo.Update(ppo.ProcessRollout(), {}, stats);
  }
  std::vector<float> mean(4);
  ppo.Act(envs->observations(), 4, 0, /*mean=*/true, mean);
  Trained t;
  t.mean_action = mean[0];
  const auto p = net->parameters()[0].flatten();
  for (int i = 0; i < 8; ++i) t.first_params.push_back(p[i].item<float>());
  return t;
}

TEST(GaussianPpo, LearnsTheTargetOfATinyContinuousTask) {
  // The mean starts near 0 (heads at 1e-3 scale). The environment sees clipped actions, so the
  // best mean with σ at its floor 0.5 maximises E[−(clip(μ + 0.5ε, −1, 1) − target)²]: ≈ 1.0 for
  // target 0.6 and ≈ −0.76 for −0.5 (numerical, 4e5 samples). A sign error in the
  // log-probability, the surrogate or the update sends the mean the other way (or nowhere).
  const Trained t = TrainOnTarget(0.6f, 150, 3);
  EXPECT_GT(t.mean_action, 0.8);
  const Trained neg = TrainOnTarget(-0.5f, 150, 3);
  EXPECT_NEAR(neg.mean_action, -0.76, 0.12);
}

TEST(GaussianPpo, SameSeedSameBits) {
  const Trained a = TrainOnTarget(0.6f, 3, 11), b = TrainOnTarget(0.6f, 3, 11);
  EXPECT_EQ(a.first_params, b.first_params);
  EXPECT_EQ(a.mean_action, b.mean_action);
  EXPECT_NE(a.first_params, TrainOnTarget(0.6f, 3, 12).first_params);
}

TEST(GaussianPpo, ActionsAreClippedForTheEnvironmentButNotForTheLogProbability) {
  // A huge mean bias: samples are ~5, the environment sees 1 (its bound), the stored actions keep
  // the sample so the ratio is of the sampled action.
  PpoOptions o;
  o.rollout_length = 4;
  GaussianOptions g;
  auto net = std::make_shared<GaussianMlpActorCriticImpl>(SmallNet(), Gen(5));
  {
    torch::NoGradGuard no_grad;
    for (auto& item : net->named_parameters()) {
      if (item.key() == "mean.bias") item.value().fill_(5.0f);
    }
  }
  auto envs = testing::MakeTargets(0.0f, 2);
  GaussianPpo ppo(o, g, net, Gen(6), ObservationEncoder(envs->single_observation_space(), 2),
                  envs->single_action_space());
  PpoIterationStats stats;
  ppo.CollectRollout(*envs, 1, stats);
  const GaussianSamples s = ppo.ProcessRollout();
  EXPECT_GT(s.actions.min().item<float>(), 1.5f);
  for (double r : stats.episode_returns) EXPECT_DOUBLE_EQ(r, -1.0);  // −(1 − 0)²
  std::vector<float> a(2);
  ppo.Act(envs->observations(), 2, 1, true, a);
  EXPECT_EQ(a[0], 1.0f);
}

TEST(GaussianPpo, NonFiniteLossRestoresTheParameters) {
  PpoOptions o;
  o.rollout_length = 4;
  o.learning_rate = 1e-3;
  GaussianOptions g;
  auto net = std::make_shared<GaussianMlpActorCriticImpl>(SmallNet(), Gen(5));
  auto envs = testing::MakeTargets(0.0f, 2);
  GaussianPpo ppo(o, g, net, Gen(6), ObservationEncoder(envs->single_observation_space(), 2),
                  envs->single_action_space());
  PpoIterationStats stats;
  ppo.CollectRollout(*envs, 0, stats);
  GaussianSamples s = ppo.ProcessRollout();
  s.returns[0] = std::numeric_limits<float>::quiet_NaN();
  const torch::Tensor before = net->parameters()[0].clone();
  EXPECT_THROW(ppo.Update(s, {}, stats), RuntimeFailure);
  EXPECT_TRUE(torch::equal(before, net->parameters()[0]));
}

TEST(GaussianSchema, NamesTheKeyAndTheAllowedValues) {
  try {
    GaussianOptions d;
    GaussianSchema().Parse(Json{{"log_std", "state"}}, d, "continuous.");
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("continuous.log_std"), std::string::npos) << what;
    EXPECT_NE(what.find("parameter"), std::string::npos) << what;
  }
}

}  // namespace gaussian_ppo_test
}  // namespace
}  // namespace neuromod::rl
