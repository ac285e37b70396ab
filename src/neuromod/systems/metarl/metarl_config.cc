#include "neuromod/systems/metarl/metarl_config.h"

#include <limits>

#include "neuromod/core/error.h"

namespace neuromod::metarl {
namespace {

const Schema<PolicyConfig>& PolicySchema() {
  static const auto* schema =
      &(new Schema<PolicyConfig>)
           ->Add("context_size", &PolicyConfig::context_size,
                 "CAVIA context parameters, concatenated to the observation at layer 1 (0: MAML)",
                 InRange<int64_t>(0, 100000))
           .Add("hidden_size", &PolicyConfig::hidden_size, "units per hidden layer (SPN/NPN)",
                InRange<int64_t>(1, 100000))
           .Add("num_layers", &PolicyConfig::num_layers, "hidden layers (SPN/NPN)",
                InRange<int64_t>(1, 100))
           .Add("nm_size", &PolicyConfig::nm_size,
                "neuromodulators per hidden layer of the NPN (also sizes spn-wide/spn-deep)",
                InRange<int64_t>(1, 100000))
           .Add("gate", &PolicyConfig::gate, "NM gate: hard (sign, the reference's) or soft (tanh)",
                OneOf({"hard", "soft"}))
           .Add("hard_gradient", &PolicyConfig::hard_gradient,
                "gradient of the hard gate: zero (the reference's) or straight-through",
                OneOf({"zero", "straight-through"}));
  return *schema;
}

const Schema<TrpoConfig>& TrpoSchema() {
  static const auto* schema =
      &(new Schema<TrpoConfig>)
           ->Add("max_kl", &TrpoConfig::max_kl, "KL bound of the meta-update", InRange(1e-12, 1e6))
           .Add("cg_iterations", &TrpoConfig::cg_iterations, "conjugate gradient iterations",
                InRange<int64_t>(1, 10000))
           .Add("cg_damping", &TrpoConfig::cg_damping, "damping added to the Hessian products",
                InRange(0.0, 1e6))
           .Add("line_search_steps", &TrpoConfig::line_search_steps, "backtracking tries",
                InRange<int64_t>(1, 10000))
           .Add("backtrack_ratio", &TrpoConfig::backtrack_ratio, "step shrink per try",
                InRange(1e-6, 0.999999))
           .Add("shs", &TrpoConfig::shs,
                "where shs's (H + δI)s comes from: cg (accumulated from the conjugate gradient's "
                "products) or product (the reference's extra Hessian product)",
                OneOf({"cg", "product"}));
  return *schema;
}

const Schema<AnalysisConfig>& AnalysisSchema() {
  static const auto* schema =
      &(new Schema<AnalysisConfig>)
           ->Add("tasks", &AnalysisConfig::tasks,
                 "tasks in the representation analysis (navigation; CT-graph uses every leaf)",
                 InRange<int64_t>(2, 1000))
           .Add("trajectories", &AnalysisConfig::trajectories,
                "trajectories per task in the CKA samples", InRange<int64_t>(1, 100000));
  return *schema;
}

}  // namespace

const Schema<MetaRlConfig>& MetaRlSchema() {
  static const auto* schema =
      &(new Schema<MetaRlConfig>)
           ->Add("env", &MetaRlConfig::env,
                 "environment (nav2d, ctgraph, or cheetah-dir/cheetah-vel with MuJoCo)",
                 OneOf({"nav2d", "ctgraph", "cheetah-dir", "cheetah-vel"}))
           .Add("env_config", &MetaRlConfig::env_config, "the environment's config")
           .Add("algorithm", &MetaRlConfig::algorithm, "cavia (context) or maml (all parameters)",
                OneOf({"cavia", "maml"}))
           .Add("iterations", &MetaRlConfig::iterations, "meta-training iterations",
                InRange<int64_t>(1, 100000000))
           .Add("meta_batch", &MetaRlConfig::meta_batch, "tasks per iteration",
                InRange<int64_t>(1, 100000))
           .Add("batch", &MetaRlConfig::batch, "trajectories per task before and after the step",
                InRange<int64_t>(1, 100000))
           .Add("fast_lr", &MetaRlConfig::fast_lr, "inner-loop learning rate", InRange(0.0, 1e6))
           .Add("gamma", &MetaRlConfig::gamma, "discount", InRange(0.0, 1.0))
           .Add("tau", &MetaRlConfig::tau, "GAE λ", InRange(0.0, 1.0))
           .Add("test_every", &MetaRlConfig::test_every, "iterations between meta-tests",
                InRange<int64_t>(1, 100000000))
           .Add("test_tasks", &MetaRlConfig::test_tasks, "tasks per meta-test",
                InRange<int64_t>(1, 100000))
           .Add("test_batch", &MetaRlConfig::test_batch, "trajectories per task per update step",
                InRange<int64_t>(2, 100000))
           .Add("test_updates", &MetaRlConfig::test_updates, "inner updates in a meta-test",
                InRange<int64_t>(0, 1000))
           .Add("halve_test_lr", &MetaRlConfig::halve_test_lr,
                "halve the first meta-test update's learning rate (the reference's MAML flag)")
           .Add("hvp", &MetaRlConfig::hvp,
                "Hessian-vector products: exact (the code's) or finite-difference (the text's)",
                OneOf({"exact", "finite-difference"}))
           .Add("mixed_term", &MetaRlConfig::mixed_term,
                "CAVIA's inner-step Jacobians: auto, explicit, operator or shared (same results)",
                OneOf({"auto", "explicit", "operator", "shared"}))
           .Add("dedup", &MetaRlConfig::dedup,
                "aggregate steps with equal (observation, action) into one engine row: auto (when "
                "it removes >= 10% of the rows), on, off (same results up to summation order)",
                OneOf({"auto", "on", "off"}))
           .Add("finite_difference_eps", &MetaRlConfig::finite_difference_eps,
                "base ε of finite-difference products (scaled by 1/‖θ‖)", InRange(1e-12, 1.0))
           .AddSection("policy", &MetaRlConfig::policy, PolicySchema(), "policy network")
           .AddSection("trpo", &MetaRlConfig::trpo, TrpoSchema(), "outer-loop TRPO")
           .AddSection("analysis", &MetaRlConfig::analysis, AnalysisSchema(),
                       "representation analysis")
           .Add("checkpoint_interval", &MetaRlConfig::checkpoint_interval,
                "iterations between checkpoints", InRange<int64_t>(1, 100000000))
           .Validate([](const MetaRlConfig& c, const std::string& prefix) {
             if (c.algorithm == "cavia" && c.policy.context_size <= 0) {
               throw ConfigError(internal::Concat("config key '", prefix,
                                                  "policy.context_size': CAVIA needs a positive "
                                                  "context size (got 0)"));
             }
           });
  return *schema;
}

MlpSpec BaseSpec(const MetaRlConfig& config, const env::Space& observation_space,
                 const env::Space& action_space) {
  MlpSpec s;
  s.obs_dim = observation_space.numel();
  s.context_dim = config.algorithm == "cavia" ? config.policy.context_size : 0;
  s.hidden.assign(static_cast<size_t>(config.policy.num_layers), config.policy.hidden_size);
  s.nm_size = config.policy.nm_size;
  s.gate = nn::ParseNMGate(config.policy.gate);
  s.hard_gradient = nn::ParseHardGateGradient(config.policy.hard_gradient);
  if (action_space.is_discrete()) {
    s.head = HeadKind::kCategorical;
    s.action_dim = action_space.n;
  } else {
    s.head = HeadKind::kGaussian;
    s.action_dim = action_space.numel();
  }
  return s;
}

MetaTrainerOptions TrainerOptions(const MetaRlConfig& c) {
  MetaTrainerOptions o;
  o.objective.algorithm = ParseMetaAlgorithm(c.algorithm);
  o.objective.fast_lr = c.fast_lr;
  o.objective.hvp = ParseHvpMode(c.hvp);
  o.objective.mixed_term = ParseMixedTerm(c.mixed_term);
  o.dedup = ParseRowDedup(c.dedup);
  o.objective.finite_difference_eps = c.finite_difference_eps;
  o.trpo.max_kl = c.trpo.max_kl;
  o.trpo.cg_iterations = static_cast<int>(c.trpo.cg_iterations);
  o.trpo.cg_damping = c.trpo.cg_damping;
  o.trpo.line_search_steps = static_cast<int>(c.trpo.line_search_steps);
  o.trpo.backtrack_ratio = c.trpo.backtrack_ratio;
  o.trpo.shs = rl::ParseShsProduct(c.trpo.shs);
  o.gamma = c.gamma;
  o.tau = c.tau;
  o.meta_batch = c.meta_batch;
  o.batch = c.batch;
  return o;
}

MetaTestOptions TestOptions(const MetaRlConfig& c, bool keep_rollouts) {
  MetaTestOptions o;
  o.algorithm = ParseMetaAlgorithm(c.algorithm);
  o.fast_lr = c.fast_lr;
  o.halve_first_lr = c.halve_test_lr;
  o.num_tasks = c.test_tasks;
  o.batch = c.test_batch;
  o.updates = static_cast<int>(c.test_updates);
  o.gamma = c.gamma;
  o.tau = c.tau;
  o.dedup = ParseRowDedup(c.dedup);
  o.keep_rollouts = keep_rollouts;
  return o;
}

}  // namespace neuromod::metarl
