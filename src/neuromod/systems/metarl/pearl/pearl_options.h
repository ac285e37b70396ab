// PEARL's hyper-parameters (thesis §4.5.2, Table 4.3). Defaults are oyster's
// `configs/default.py` (katerakelly/oyster 44e20fd, identical in dlpbc/nm-metarl e90252a
// `nm_oyster/configs/default.py`); the per-environment presets of Table 4.3 and the reference's
// JSON configs (cheetah-dir.json, cheetah-vel.json, point-robot-v0.json) are `PearlPreset`.
#ifndef NEUROMOD_SYSTEMS_METARL_PEARL_PEARL_OPTIONS_H_
#define NEUROMOD_SYSTEMS_METARL_PEARL_PEARL_OPTIONS_H_

#include <cstdint>
#include <string>

#include "neuromod/core/config.h"

namespace neuromod::metarl {

struct PearlOptions {
  std::string env = "cheetah-dir";  // a registered environment with PEARL task indices
  Json env_config = Json::object();
  int64_t num_train_tasks = 2;  // tasks[:n_train]
  int64_t num_eval_tasks = 2;   // tasks[-n_eval:]
  int64_t latent_size = 5;
  int64_t net_size = 300;      // policy, Q and V hidden width (3 layers)
  int64_t encoder_size = 200;  // context encoder hidden width (3 layers)
  int64_t meta_batch = 16;
  int64_t num_iterations = 500;
  int64_t num_initial_steps = 2000;
  int64_t num_tasks_sample = 5;
  int64_t num_steps_prior = 400;
  int64_t num_steps_posterior = 0;
  int64_t num_extra_rl_steps_posterior = 400;
  int64_t num_train_steps_per_itr = 2000;
  int64_t num_evals = 2;
  int64_t num_steps_per_eval = 600;
  int64_t batch_size = 256;
  int64_t embedding_batch_size = 64;
  int64_t embedding_mini_batch_size = 64;
  int64_t max_path_length = 200;
  double discount = 0.99;
  double soft_target_tau = 0.005;
  double policy_lr = 3e-4;
  double qf_lr = 3e-4;
  double vf_lr = 3e-4;
  double context_lr = 3e-4;
  double reward_scale = 5.0;
  double kl_lambda = 0.1;
  bool use_information_bottleneck = true;
  int64_t update_post_train = 1;
  int64_t num_exp_traj_eval = 1;
  int64_t replay_buffer_size = 1000000;
  bool eval_deterministic = true;
  double policy_mean_reg_weight = 1e-3;
  double policy_std_reg_weight = 1e-3;
  std::string policy = "spn";  // "spn" (TanhGaussian MLP) or "npn" (neuromodulated actor)
  int64_t nm_size = 32;
  // Where the LibTorch reference path runs the six networks: "cpu", or "cuda" (needs a LibTorch
  // built with CUDA and a visible device; refused otherwise). Initial weights and every noise
  // draw come from the same CPU generators on both, so a CUDA run starts from the CPU run's
  // weights and draws; its float results differ by the device's rounding.
  std::string device = "cpu";
  // Which engine takes the gradient step (pearl_learner.h): "fast" (hand-differentiated, CPU) or
  // "libtorch" (autograd: the reference path, and the one for `device: cuda`); "auto" (default):
  // fast on the CPU, libtorch on a GPU.
  std::string engine = "auto";
  bool fast_engine() const { return engine == "fast" || (engine == "auto" && device == "cpu"); }
};

const Schema<PearlOptions>& PearlSchema();

// Table 4.3 / the reference JSON configs for "point-robot", "cheetah-dir" or "cheetah-vel"
// (throws ConfigError naming the allowed names).
PearlOptions PearlPreset(const std::string& env);

}  // namespace neuromod::metarl

#endif  // NEUROMOD_SYSTEMS_METARL_PEARL_PEARL_OPTIONS_H_
