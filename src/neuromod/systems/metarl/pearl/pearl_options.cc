#include "neuromod/systems/metarl/pearl/pearl_options.h"

#include <torch/cuda.h>

#include "neuromod/core/error.h"

namespace neuromod::metarl {
namespace {
using internal::Concat;
constexpr int64_t kMax = 1000000000;
}  // namespace

const Schema<PearlOptions>& PearlSchema() {
  using O = PearlOptions;
  static const auto* schema =
      &(new Schema<O>)
           ->Add("env", &O::env, "environment (point-robot, cheetah-dir, cheetah-vel)",
                 OneOf({"point-robot", "cheetah-dir", "cheetah-vel"}))
           .Add("env_config", &O::env_config, "environment config (task_set/task_index are set)")
           .Add("num_train_tasks", &O::num_train_tasks, "training tasks: the first n",
                InRange<int64_t>(1, kMax))
           .Add("num_eval_tasks", &O::num_eval_tasks, "test tasks: the last n",
                InRange<int64_t>(1, kMax))
           .Add("latent_size", &O::latent_size, "context vector size", InRange<int64_t>(1, 1024))
           .Add("net_size", &O::net_size, "policy/Q/V hidden width", InRange<int64_t>(1, 65536))
           .Add("encoder_size", &O::encoder_size, "context encoder hidden width",
                InRange<int64_t>(1, 65536))
           .Add("meta_batch", &O::meta_batch, "tasks per gradient step", InRange<int64_t>(1, 4096))
           .Add("num_iterations", &O::num_iterations, "training iterations",
                InRange<int64_t>(1, kMax))
           .Add("num_initial_steps", &O::num_initial_steps, "steps per train task before training",
                InRange<int64_t>(0, kMax))
           .Add("num_tasks_sample", &O::num_tasks_sample, "tasks collected for per iteration",
                InRange<int64_t>(0, kMax))
           .Add("num_steps_prior", &O::num_steps_prior, "steps per task with z from the prior",
                InRange<int64_t>(0, kMax))
           .Add("num_steps_posterior", &O::num_steps_posterior,
                "steps per task with z from the posterior", InRange<int64_t>(0, kMax))
           .Add("num_extra_rl_steps_posterior", &O::num_extra_rl_steps_posterior,
                "posterior steps for the RL buffer only", InRange<int64_t>(0, kMax))
           .Add("num_train_steps_per_itr", &O::num_train_steps_per_itr,
                "gradient steps per iteration", InRange<int64_t>(0, kMax))
           .Add("num_evals", &O::num_evals, "independent evaluations per task",
                InRange<int64_t>(1, kMax))
           .Add("num_steps_per_eval", &O::num_steps_per_eval, "steps per evaluation",
                InRange<int64_t>(1, kMax))
           .Add("batch_size", &O::batch_size, "RL batch per task", InRange<int64_t>(1, 1 << 20))
           .Add("embedding_batch_size", &O::embedding_batch_size, "context transitions per task",
                InRange<int64_t>(1, 1 << 20))
           .Add("embedding_mini_batch_size", &O::embedding_mini_batch_size,
                "context transitions backpropagated per step", InRange<int64_t>(1, 1 << 20))
           .Add("max_path_length", &O::max_path_length, "trajectory length",
                InRange<int64_t>(1, kMax))
           .Add("discount", &O::discount, "discount", InRange(0.0, 1.0))
           .Add("soft_target_tau", &O::soft_target_tau, "target V Polyak rate", InRange(0.0, 1.0))
           .Add("policy_lr", &O::policy_lr, "Adam learning rate", InRange(0.0, 1.0))
           .Add("qf_lr", &O::qf_lr, "Adam learning rate", InRange(0.0, 1.0))
           .Add("vf_lr", &O::vf_lr, "Adam learning rate", InRange(0.0, 1.0))
           .Add("context_lr", &O::context_lr, "Adam learning rate", InRange(0.0, 1.0))
           .Add("reward_scale", &O::reward_scale, "reward scale in the Bellman target",
                InRange(0.0, 1e6))
           .Add("kl_lambda", &O::kl_lambda, "weight of the KL term", InRange(0.0, 1e6))
           .Add("use_information_bottleneck", &O::use_information_bottleneck,
                "probabilistic z (false: deterministic mean context)")
           .Add("update_post_train", &O::update_post_train,
                "trajectories between posterior updates while collecting",
                InRange<int64_t>(1, kMax))
           .Add("num_exp_traj_eval", &O::num_exp_traj_eval,
                "exploration trajectories before the posterior at test time",
                InRange<int64_t>(0, kMax))
           .Add("replay_buffer_size", &O::replay_buffer_size, "transitions per task buffer",
                InRange<int64_t>(1, kMax))
           .Add("eval_deterministic", &O::eval_deterministic, "evaluate with a = tanh(mean)")
           .Add("policy_mean_reg_weight", &O::policy_mean_reg_weight, "weight of mean(mu^2)",
                InRange(0.0, 1e6))
           .Add("policy_std_reg_weight", &O::policy_std_reg_weight, "weight of mean(log_std^2)",
                InRange(0.0, 1e6))
           .Add("policy", &O::policy, "actor: spn (standard) or npn (neuromodulated)",
                OneOf({"spn", "npn"}))
           .Add("nm_size", &O::nm_size, "neuromodulators per NM layer", InRange<int64_t>(1, 65536))
           .Add("device", &O::device, "where the networks run: cpu, or cuda (a CUDA LibTorch)",
                OneOf({"cpu", "cuda"}))
           .Add("engine", &O::engine,
                "gradient step: fast (hand-differentiated, CPU), libtorch (autograd; the "
                "reference path, and the one for device cuda) or auto (fast on the CPU)",
                OneOf({"auto", "fast", "libtorch"}))
           .Validate([](const O& o, const std::string& prefix) {
             if (o.embedding_batch_size % o.embedding_mini_batch_size != 0) {
               throw ConfigError(Concat("config key '", prefix, "embedding_mini_batch_size': ",
                                        o.embedding_mini_batch_size, " does not divide ",
                                        "embedding_batch_size ", o.embedding_batch_size));
             }
             if (o.device == "cuda" && !torch::cuda::is_available()) {
               throw ConfigError(Concat(
                   "config key '", prefix, "device': 'cuda', but the LibTorch this build uses ",
                   "has no CUDA device (built with CUDA: ", at::hasCUDA() ? "yes" : "no",
                   "; see docs/pearl.md, \"GPU\"); allowed here: cpu"));
             }
             if (o.device == "cuda" && o.engine == "fast") {
               throw ConfigError(Concat("config key '", prefix,
                                        "engine': 'fast' runs on the CPU; with device 'cuda' set ",
                                        "engine: libtorch"));
             }
             if (!o.use_information_bottleneck) {
               throw ConfigError(Concat("config key '", prefix,
                                        "use_information_bottleneck': false (deterministic z) "
                                        "is not implemented; the reference runs use true"));
             }
           });
  return *schema;
}

PearlOptions PearlPreset(const std::string& env) {
  PearlOptions o;
  o.env = env;
  if (env == "cheetah-dir") {  // configs/cheetah-dir.json
    o.num_train_tasks = 2;
    o.num_eval_tasks = 2;
    o.meta_batch = 4;
    o.num_initial_steps = 2000;
    o.num_steps_prior = 1000;
    o.num_extra_rl_steps_posterior = 1000;
    o.num_evals = 4;
    o.num_exp_traj_eval = 2;
    o.embedding_batch_size = o.embedding_mini_batch_size = 256;
  } else if (env == "cheetah-vel") {  // configs/cheetah-vel.json
    o.num_train_tasks = 100;
    o.num_eval_tasks = 30;
    o.num_initial_steps = 2000;
    o.num_steps_prior = 400;
    o.num_extra_rl_steps_posterior = 600;
    o.num_evals = 1;
    o.num_exp_traj_eval = 2;
    o.embedding_batch_size = o.embedding_mini_batch_size = 100;
  } else if (env == "point-robot") {  // nm_oyster configs/point-robot-v0.json
    o.num_train_tasks = 40;           // n_train_tasks 100 of 40 tasks: tasks[:100] = all 40
    o.num_eval_tasks = 40;
    o.num_initial_steps = 1000;
    o.num_steps_prior = 400;
    o.num_extra_rl_steps_posterior = 600;
    o.num_evals = 1;
    o.num_exp_traj_eval = 2;
    o.embedding_batch_size = o.embedding_mini_batch_size = 100;
    o.num_train_steps_per_itr = 1000;
    o.max_path_length = 100;
    o.nm_size = 4;
  } else {
    throw ConfigError(Concat("PEARL preset '", env,
                             "' is unknown; expected point-robot, cheetah-dir or cheetah-vel"));
  }
  if (env != "point-robot") o.env_config = Json{{"task_set", "pearl"}};
  return o;
}

}  // namespace neuromod::metarl
