// One PEARL gradient step against the authors' own code (thesis §4.3.3, Algorithm 2 lines 13-21;
// dlpbc/nm-metarl e90252a `nm_oyster/rlkit/torch/sac/sac.py` PEARLSoftActorCritic._do_training /
// _take_step, `agent.py` PEARLAgent, `policies.py` TanhGaussianPolicy and NMTanhGaussianPolicy,
// `networks.py`, `nmlinear.py`), run by tools/golden/pearl_update.py, which wrote
// testdata/pearl_golden.json: from the fixture's initial weights of all six networks (encoder,
// Q1, Q2, V, target V, actor), its context batch, its RL batch and its standard-normal draws
// (the z and the reparameterised actions, fed to both codes), PearlLearner must reproduce the
// per-task posterior (μ, σ²), z, the KL term, the Q/V/V̄ predictions and the actor's outputs,
// the Q1, Q2, twin-Q, V, policy and KL losses, the gradient each Adam step used (Adam's first
// moment after its first step is 0.1·g), every network's parameters after the step and the
// target V after the soft update — for the standard actor (spn) and the NM actor (npn).
// Relative error ≤ 1e-4 (vectors: max |Δ| / max |reference|), with the learner in float64 (the
// fixture's precision: the comparison is of algorithms) and in float32 (the production path) —
// with the LibTorch engine, and in float32 with the hand-differentiated one (engine "fast"),
// whose gradients, Adam moments and parameters the learner writes back into its modules.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "neuromod/core/config.h"
#include "neuromod/nn/libtorch.h"
#include "neuromod/rl/sac/sac_losses.h"
#include "neuromod/systems/metarl/pearl/pearl_learner.h"
#include "neuromod/systems/metarl/pearl/pearl_posterior.h"
#include "testing/golden_fixtures.h"

namespace neuromod::metarl {
namespace {
namespace pearl_golden_test {

constexpr double kTolerance = 1e-4;

constexpr const char* kFixture = "src/neuromod/systems/metarl/pearl/testdata/pearl_golden.json";

const Json& Golden() { return testing::GoldenFixture(kFixture); }
const Json& Case(const std::string& name) { return testing::GoldenCase(kFixture, name); }

int64_t Dim(const std::string& key) { return Golden().at("dims").at(key).get<int64_t>(); }

PearlOptions Options(const std::string& policy) {
  const Json& s = Golden().at("settings");
  PearlOptions o;  // configs/default.py's defaults, then the fixture's sizes and settings
  o.latent_size = Dim("latent");
  o.net_size = Dim("net_size");
  o.encoder_size = Dim("encoder_size");
  o.nm_size = Dim("nm_size");
  o.policy = policy;
  o.meta_batch = Dim("tasks");
  o.batch_size = Dim("batch");
  o.embedding_batch_size = Dim("context");
  o.embedding_mini_batch_size = Dim("context");
  o.discount = s.at("discount");
  o.soft_target_tau = s.at("soft_target_tau");
  o.policy_lr = s.at("policy_lr");
  o.qf_lr = s.at("qf_lr");
  o.vf_lr = s.at("vf_lr");
  o.context_lr = s.at("context_lr");
  o.reward_scale = s.at("reward_scale");
  o.kl_lambda = s.at("kl_lambda");
  o.policy_mean_reg_weight = s.at("policy_mean_reg_weight");
  o.policy_std_reg_weight = s.at("policy_std_reg_weight");
  return o;
}

torch::Tensor Tensor(const Json& values, std::vector<int64_t> shape, torch::Dtype dtype) {
  const std::vector<double> v = values.get<std::vector<double>>();
  return torch::tensor(v, torch::kDouble).reshape(shape).to(dtype);
}

double VectorError(const torch::Tensor& got, const Json& want) {
  const std::vector<double> w = want.get<std::vector<double>>();
  const torch::Tensor g = got.detach().to(torch::kDouble).reshape(-1).contiguous();
  EXPECT_EQ(static_cast<size_t>(g.numel()), w.size());
  if (static_cast<size_t>(g.numel()) != w.size()) return INFINITY;
  double scale = 0.0, diff = 0.0;
  const double* p = g.data_ptr<double>();
  for (size_t i = 0; i < w.size(); ++i) {
    scale = std::max(scale, std::abs(w[i]));
    diff = std::max(diff, std::abs(p[i] - w[i]));
  }
  return scale > 0.0 ? diff / scale : diff;
}

double ScalarError(double got, double want) {
  return std::abs(got - want) / std::max(std::abs(want), 1e-30);
}

// Sets every parameter of `module` from a state dict {name: flat values}; the names and shapes
// must be the reference's (shapes from the fixture's `shapes`).
void LoadState(torch::nn::Module& module, const Json& state, const Json& shapes,
               torch::Dtype dtype) {
  torch::NoGradGuard no_grad;
  auto params = module.named_parameters();
  ASSERT_EQ(params.size(), state.size());
  for (const auto& [name, values] : state.items()) {
    ASSERT_TRUE(params.contains(name)) << "no parameter " << name;
    torch::Tensor p = params[name];
    const std::vector<int64_t> shape = shapes.at(name).get<std::vector<int64_t>>();
    ASSERT_EQ(p.sizes().vec(), shape) << name;
    p.copy_(Tensor(values, shape, dtype));
  }
}

struct Net {
  const char* name;
  torch::nn::Module* module;
  torch::optim::Adam* optimizer;  // null for the target V
};

std::vector<Net> Nets(PearlLearner& l) {
  return {{"encoder", l.encoder().get(), &l.context_optimizer()},
          {"qf1", l.qf1().get(), &l.qf1_optimizer()},
          {"qf2", l.qf2().get(), &l.qf2_optimizer()},
          {"vf", l.vf().get(), &l.vf_optimizer()},
          {"policy", l.policy().get(), &l.policy_optimizer()},
          {"target_vf", l.target_vf().get(), nullptr}};
}

struct GoldenCase {
  std::string policy;
  torch::Dtype dtype;
  std::string engine = "libtorch";  // the fast engine is float32 only
};
void PrintTo(const GoldenCase& c, std::ostream* os) {
  *os << c.policy << (c.dtype == torch::kDouble ? " float64 " : " float32 ") << c.engine;
}

std::string CaseName(const ::testing::TestParamInfo<GoldenCase>& info) {
  return info.param.policy + (info.param.dtype == torch::kDouble ? "_float64" : "_float32") +
         (info.param.engine == "fast" ? "_fast" : "");
}

class PearlGolden : public ::testing::TestWithParam<GoldenCase> {};

TEST_P(PearlGolden, OneGradientStepMatchesTheAuthorsCode) {
  const auto [policy, dtype, engine] = GetParam();
  const Json& c = Case(policy);
  const int64_t t = Dim("tasks"), b = Dim("batch"), n = Dim("context"), obs = Dim("obs"),
                act = Dim("action"), latent = Dim("latent");
  PearlOptions options = Options(policy);
  options.engine = engine;
  PearlLearner learner(options, obs, act, /*seed=*/0);
  ASSERT_EQ(learner.fast_engine(), engine == "fast");
  for (const Net& net : Nets(learner)) {
    net.module->to(dtype);
    LoadState(*net.module, c.at("initial").at(net.name), c.at("shapes").at(net.name), dtype);
  }
  const Json& data = c.at("batch");
  PearlBatch batch;
  batch.obs = Tensor(data.at("obs"), {t, b, obs}, dtype);
  batch.actions = Tensor(data.at("actions"), {t, b, act}, dtype);
  batch.rewards = Tensor(data.at("rewards"), {t, b, 1}, dtype);
  batch.next_obs = Tensor(data.at("next_obs"), {t, b, obs}, dtype);
  batch.terminals = Tensor(data.at("terminals"), {t, b, 1}, dtype);
  batch.context = Tensor(data.at("context"), {t, n, obs + act + 1}, dtype);
  batch.z_noise = Tensor(c.at("z_eps"), {t, latent}, dtype);
  batch.action_noise = Tensor(c.at("action_eps"), {t * b, act}, dtype);

  // The step's pieces on the initial weights (PearlLearner's own functions and networks).
  const torch::Tensor flat_obs = batch.obs.reshape({t * b, obs});
  const torch::Tensor flat_actions = batch.actions.reshape({t * b, act});
  torch::Tensor z_rep;
  {
    torch::NoGradGuard no_grad;
    const GaussianPosterior posterior = learner.InferPosterior(batch.context);
    EXPECT_LE(VectorError(posterior.mean, c.at("posterior_mean")), kTolerance);
    EXPECT_LE(VectorError(posterior.variance, c.at("posterior_variance")), kTolerance);
    EXPECT_LE(ScalarError(KlToUnitPrior(posterior).item<double>(), c.at("kl_div")), kTolerance);
    const torch::Tensor z = LatentFromNoise(posterior, batch.z_noise);
    EXPECT_LE(VectorError(z, c.at("z")), kTolerance);
    z_rep = z.repeat_interleave(b, 0);
    const auto pi =
        learner.policy()->ForwardWithNoise(torch::cat({flat_obs, z_rep}, 1), batch.action_noise);
    EXPECT_LE(VectorError(pi.action, c.at("new_actions")), kTolerance);
    EXPECT_LE(VectorError(pi.mean, c.at("policy_mean")), kTolerance);
    EXPECT_LE(VectorError(pi.log_std, c.at("policy_log_std")), kTolerance);
    EXPECT_LE(VectorError(pi.log_prob, c.at("log_pi")), kTolerance);
    const torch::Tensor q1 = learner.qf1()->forward(torch::cat({flat_obs, flat_actions, z_rep}, 1));
    const torch::Tensor q2 = learner.qf2()->forward(torch::cat({flat_obs, flat_actions, z_rep}, 1));
    const torch::Tensor target_v =
        learner.target_vf()->forward(torch::cat({batch.next_obs.reshape({t * b, obs}), z_rep}, 1));
    EXPECT_LE(VectorError(q1, c.at("q1_pred")), kTolerance);
    EXPECT_LE(VectorError(q2, c.at("q2_pred")), kTolerance);
    EXPECT_LE(VectorError(learner.vf()->forward(torch::cat({flat_obs, z_rep}, 1)), c.at("v_pred")),
              kTolerance);
    EXPECT_LE(VectorError(target_v, c.at("target_v")), kTolerance);
    const torch::Tensor q_target =
        rl::sac::QTarget(batch.rewards.reshape({t * b, 1}), batch.terminals.reshape({t * b, 1}),
                         target_v, learner.options().reward_scale, learner.options().discount);
    EXPECT_LE(ScalarError((q1 - q_target).pow(2).mean().item<double>(), c.at("q1_loss")),
              kTolerance);
    EXPECT_LE(ScalarError((q2 - q_target).pow(2).mean().item<double>(), c.at("q2_loss")),
              kTolerance);
  }

  // The step itself.
  const PearlLosses losses = learner.TrainStep(batch);
  EXPECT_LE(ScalarError(losses.kl_div, c.at("kl_div")), kTolerance);
  EXPECT_LE(ScalarError(learner.options().kl_lambda * losses.kl_div, c.at("kl_loss")), kTolerance);
  EXPECT_LE(ScalarError(losses.qf_loss, c.at("qf_loss")), kTolerance);
  EXPECT_LE(ScalarError(losses.vf_loss, c.at("vf_loss")), kTolerance);
  EXPECT_LE(ScalarError(losses.policy_loss, c.at("policy_loss")), kTolerance);
  for (const Net& net : Nets(learner)) {
    SCOPED_TRACE(net.name);
    const auto params = net.module->named_parameters();
    for (const auto& item : params) {
      SCOPED_TRACE(item.key());
      EXPECT_LE(VectorError(item.value(), c.at("after").at(net.name).at(item.key())), kTolerance);
      if (net.optimizer == nullptr) continue;
      auto& states = net.optimizer->state();
      const auto it = states.find(c10::guts::to_string(item.value().unsafeGetTensorImpl()));
      ASSERT_NE(it, states.end()) << "no Adam state: the optimiser did not step this parameter";
      const auto& adam = static_cast<const torch::optim::AdamParamState&>(*it->second);
      EXPECT_EQ(adam.step(), 1);
      const double beta1 = std::get<0>(
          static_cast<const torch::optim::AdamOptions&>(net.optimizer->defaults()).betas());
      EXPECT_LE(VectorError(adam.exp_avg() / (1.0 - beta1),
                            c.at("step_grads").at(net.name).at(item.key())),
                kTolerance);
    }
  }
  // min(Q1, Q2) on the actor's actions with the updated critics (what the V target and the policy
  // loss used).
  torch::NoGradGuard no_grad;
  const torch::Tensor new_in =
      torch::cat({flat_obs, Tensor(c.at("new_actions"), {t * b, act}, dtype), z_rep}, 1);
  EXPECT_LE(VectorError(torch::min(learner.qf1()->forward(new_in), learner.qf2()->forward(new_in)),
                        c.at("min_q_new")),
            kTolerance);
}

INSTANTIATE_TEST_SUITE_P(Cases, PearlGolden,
                         ::testing::Values(GoldenCase{"spn", torch::kDouble},
                                           GoldenCase{"npn", torch::kDouble},
                                           GoldenCase{"spn", torch::kFloat},
                                           GoldenCase{"npn", torch::kFloat},
                                           GoldenCase{"spn", torch::kFloat, "fast"},
                                           GoldenCase{"npn", torch::kFloat, "fast"}),
                         CaseName);

}  // namespace pearl_golden_test
}  // namespace
}  // namespace neuromod::metarl
