// PEARL's networks and its gradient step (thesis §4.3.3, Algorithm 2 lines 11-21), exactly in
// the order of oyster's `PEARLSoftActorCritic._take_step` (katerakelly/oyster 44e20fd,
// `rlkit/torch/sac/sac.py`; identical in dlpbc/nm-metarl e90252a):
//   1. posterior q(z|c) from the context batch, z ~ q (reparameterised), repeated per sample;
//   2. policy on [s, z̄] (z detached): ã, log π(ã); Q1, Q2 on [s, a, z] (z NOT detached: the
//      encoder learns through the critics), V on [s, z̄], target V̄ on [s', z] without gradient;
//   3. encoder gradient ← λ KL(q(z|c) || N(0, I)) + the twin-Q loss; Q1, Q2 and encoder Adam
//      steps;
//   4. min(Q1, Q2)(s, ã, z̄) with the *updated* critics; V loss against min Q − log π; V step;
//      V̄ ← (1 − τ) V̄ + τ V;
//   5. policy loss mean(log π − min Q) + 1e-3 mean(μ²) + 1e-3 mean(log σ²); policy step.
// Networks (launch_experiment.py): encoder rlkit MLP [200]×3 → 2·latent on (s, a, r); Q1, Q2
// [300]×3 on (s, a, z); V and V̄ [300]×3 on (s, z) (V̄ starts as a copy of V); the policy a
// tanh-Gaussian [300]×3 on (s, z). Every initial weight is drawn from one generator seeded from
// the run seed, networks in that construction order. Adam everywhere, learning rates 3e-4.
//
// Two engines take the step (`pearl.engine`): `fast` (the default on the CPU) the
// hand-differentiated step of fast/pearl_step.h, `libtorch` LibTorch's autograd (the reference
// path, and the one that runs on a GPU). The LibTorch modules and optimisers stay the learner's
// state of record: after fast steps they are brought up to date (weights and Adam moments) before
// anything reads them — acting, inferring, saving, the accessors — and the fast step re-reads them
// after anything may have changed them (an accessor, Load). Both engines draw the step's noise
// (ε for z, then for the actions) from the learner's generator in the same order, so the two give
// the same run up to float rounding.
#ifndef NEUROMOD_SYSTEMS_METARL_PEARL_PEARL_LEARNER_H_
#define NEUROMOD_SYSTEMS_METARL_PEARL_PEARL_LEARNER_H_

#include <ATen/core/Generator.h>
#include <torch/nn/module.h>
#include <torch/optim/adam.h>

#include <array>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "neuromod/rl/sac/rlkit_mlp.h"
#include "neuromod/rl/sac/tanh_gaussian_policy.h"
#include "neuromod/systems/metarl/pearl/fast/pearl_step.h"
#include "neuromod/systems/metarl/pearl/pearl_options.h"
#include "neuromod/systems/metarl/pearl/pearl_posterior.h"

namespace neuromod::metarl {

// One gradient step's data: T tasks × B transitions, and T × N context transitions.
struct PearlBatch {
  torch::Tensor obs;        // [T, B, obs]
  torch::Tensor actions;    // [T, B, act]
  torch::Tensor rewards;    // [T, B, 1] (unscaled env rewards)
  torch::Tensor next_obs;   // [T, B, obs]
  torch::Tensor terminals;  // [T, B, 1]
  torch::Tensor context;    // [T, N, obs + act + 1]
  // Fixed standard-normal draws for z = μ + σ ε ([T, latent]) and the policy's reparameterised
  // actions ([T·B, act]); undefined (the default): drawn from the learner's generator. Set only
  // by the golden test, which feeds the authors' code the same ε.
  torch::Tensor z_noise;
  torch::Tensor action_noise;
};

struct PearlLosses {
  double qf_loss = 0.0;
  double vf_loss = 0.0;
  double policy_loss = 0.0;
  double kl_div = 0.0;
  double z_mean_abs = 0.0;  // mean |μ| of task 0's posterior (oyster's "Z mean train")
  double z_variance = 0.0;  // mean σ² of task 0's posterior
};

// The fast step's shapes and settings for these options (obs and action sizes of the task).
fast::PearlStepShapes FastStepShapes(const PearlOptions& options, int64_t obs_dim,
                                     int64_t action_dim);
fast::PearlStepHyper FastStepHyper(const PearlOptions& options);
// The values of `tensors` (e.g. a module's parameters, in order) into one flat float vector.
void FlattenTensors(const std::vector<torch::Tensor>& tensors, std::vector<float>& flat);

class PearlLearner {
 public:
  PearlLearner(const PearlOptions& options, int64_t obs_dim, int64_t action_dim, uint64_t seed);
  ~PearlLearner();
  // Compute threads of the fast engine's step (its networks side by side; results do not depend
  // on it). The LibTorch engine uses LibTorch's intra-op threads instead.
  void set_threads(int threads);
  bool fast_engine() const { return fast_ != nullptr; }

  // Algorithm 2, lines 13-21 for one sampled batch.
  PearlLosses TrainStep(const PearlBatch& batch);

  // q(z|c) for contexts [T, N, obs + act + 1] (N may be 0: the prior).
  GaussianPosterior InferPosterior(const torch::Tensor& context);
  torch::Tensor SampleZ(const GaussianPosterior& posterior) {
    return SampleLatent(posterior, generator_);
  }
  // One action for one observation with latent z [1, latent], into `action` (act values in
  // [-1, 1]); stochastic unless `deterministic`.
  void Act(std::span<const float> obs, const torch::Tensor& z, bool deterministic,
           std::span<float> action);

  int64_t obs_dim() const { return obs_dim_; }
  int64_t action_dim() const { return action_dim_; }
  int64_t context_dim() const { return obs_dim_ + action_dim_ + 1; }
  const PearlOptions& options() const { return options_; }
  const torch::Device& device() const { return device_; }

  // The networks and optimisers, up to date (a caller may change them: the fast engine re-reads
  // them before its next step).
  rl::sac::RlkitMlp& encoder() { return Touch(encoder_); }
  rl::sac::TanhGaussianPolicy& policy() { return Touch(policy_); }
  rl::sac::RlkitMlp& qf1() { return Touch(qf1_); }
  rl::sac::RlkitMlp& qf2() { return Touch(qf2_); }
  rl::sac::RlkitMlp& vf() { return Touch(vf_); }
  rl::sac::RlkitMlp& target_vf() { return Touch(target_vf_); }
  at::Generator& generator() { return generator_; }
  torch::optim::Adam& policy_optimizer() { return *Touch(policy_opt_); }
  torch::optim::Adam& qf1_optimizer() { return *Touch(qf1_opt_); }
  torch::optim::Adam& qf2_optimizer() { return *Touch(qf2_opt_); }
  torch::optim::Adam& vf_optimizer() { return *Touch(vf_opt_); }
  torch::optim::Adam& context_optimizer() { return *Touch(context_opt_); }

  // Checkpoint (pearl_state.cc): the six networks, the five Adam states and the generator.
  void Save(const std::string& path);
  void Load(const std::string& path);  // RuntimeFailure if the file does not fit
  // Whether every parameter of every network is finite.
  bool ParametersFinite();

 private:
  // The six networks and their optimisers (null for the target V̄), in fast::PearlNet order.
  struct NetSlot {
    torch::nn::Module* module;
    torch::optim::Adam* optimizer;
  };
  std::array<NetSlot, fast::kPearlNets> NetSlots();
  template <class T>
  T& Touch(T& item) {
    SyncToTorch();
    fast_stale_ = true;
    return item;
  }
  // Fast engine: copy its weights and Adam moments into the modules / optimisers, or back.
  void SyncToTorch();
  void SyncToFast();
  PearlLosses FastTrainStep(const PearlBatch& batch);

  PearlOptions options_;
  int64_t obs_dim_;
  int64_t action_dim_;
  torch::Device device_;  // options.device; the generators stay on the CPU
  at::Generator generator_;
  rl::sac::RlkitMlp encoder_{nullptr};
  rl::sac::RlkitMlp qf1_{nullptr}, qf2_{nullptr}, vf_{nullptr}, target_vf_{nullptr};
  rl::sac::TanhGaussianPolicy policy_{nullptr};
  std::unique_ptr<torch::optim::Adam> policy_opt_, qf1_opt_, qf2_opt_, vf_opt_, context_opt_;
  std::unique_ptr<fast::PearlStep> fast_;  // engine "fast"
  bool fast_stale_ = true;                 // the modules may differ from the fast step's copy
  bool torch_stale_ = false;               // the fast step has moved past the modules
};

}  // namespace neuromod::metarl

#endif  // NEUROMOD_SYSTEMS_METARL_PEARL_PEARL_LEARNER_H_
