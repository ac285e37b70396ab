// One PEARL gradient step hand-differentiated over BLAS (thesis §4.5.2, Table 4.3; issue 22 §3):
// the same update as the LibTorch reference path (pearl_learner.h, PearlLearner::TrainStep; oyster
// `rlkit/torch/sac/sac.py: PEARLSoftActorCritic._take_step`), in the same order:
//   1. posterior of every task from its context (encoder, product of Gaussians), z = μ + σ ε;
//   2. Q1, Q2 on (s, a, z), V on (s, z̄), V̄ on (s', z̄), the actor on (s, z̄) (z̄: z detached);
//   3. the encoder (λ·KL + the critics' loss through z) and Q1, Q2 take an Adam step;
//   4. V against min(Q1, Q2)(s, ã, z̄) − log π of the *updated* critics, V̄ ← (1 − τ)V̄ + τV;
//   5. the actor on log π − min Q + the mean / log σ regularisers (the critics' weight gradients
//      along this loss, which the reference discards, are not formed).
// Equal to the reference path up to float summation order (tested on the cheetah and point-robot
// shapes, SPN and NM actor: losses, every network's gradient and its parameters after steps).
//
// Threads: the networks are independent within each stage (e.g. Q1, Q2, V, V̄ and the actor's
// forward passes), so a stage's networks are spread over the pool; every network's arithmetic is
// the same whichever thread runs it, so results do not depend on the thread count.
//
// Torch-free; the noise draws (ε for z and for the actions) come from the caller, so the LibTorch
// learner can feed both paths the same draws.
#ifndef NEUROMOD_SYSTEMS_METARL_PEARL_FAST_PEARL_STEP_H_
#define NEUROMOD_SYSTEMS_METARL_PEARL_FAST_PEARL_STEP_H_

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include "neuromod/systems/metarl/pearl/fast/adam.h"
#include "neuromod/systems/metarl/pearl/fast/dense_net.h"

namespace neuromod {
class ThreadPool;
}  // namespace neuromod

namespace neuromod::metarl::fast {

struct PearlStepShapes {
  int64_t obs_dim = 0, action_dim = 0, latent = 5;
  int64_t net_size = 300, encoder_size = 200;
  int64_t nm_size = 0;  // > 0: the neuromodulated actor
  int64_t context_dim() const { return obs_dim + action_dim + 1; }
};

struct PearlStepHyper {
  double discount = 0.99, soft_target_tau = 0.005, reward_scale = 5.0, kl_lambda = 0.1;
  double policy_mean_reg_weight = 1e-3, policy_std_reg_weight = 1e-3;
  double policy_lr = 3e-4, qf_lr = 3e-4, vf_lr = 3e-4, context_lr = 3e-4;
};

// Row-major views of one step's data: T tasks × B transitions, T × N context transitions.
struct PearlStepBatch {
  int64_t tasks = 0, batch = 0, context = 0;
  const float* obs = nullptr;           // [T·B, obs]
  const float* actions = nullptr;       // [T·B, act]
  const float* rewards = nullptr;       // [T·B]
  const float* next_obs = nullptr;      // [T·B, obs]
  const float* terminals = nullptr;     // [T·B]
  const float* context_rows = nullptr;  // [T·N, obs + act + 1]
  const float* z_noise = nullptr;       // [T, latent]
  const float* action_noise = nullptr;  // [T·B, act]
};

struct PearlStepLosses {
  double qf_loss = 0.0, vf_loss = 0.0, policy_loss = 0.0, kl_div = 0.0;
  double z_mean_abs = 0.0, z_variance = 0.0;  // task 0's posterior: mean |μ|, mean σ²
};

enum PearlNet { kEncoder = 0, kQ1, kQ2, kV, kTargetV, kPolicy, kPearlNets };

class PearlStep {
 public:
  PearlStep(const PearlStepShapes& shapes, const PearlStepHyper& hyper);
  ~PearlStep();
  // Compute threads for the stages (1: the calling thread only).
  void set_threads(int threads);

  const DenseNet& net(PearlNet n) const { return *nets_[n]; }
  // Parameters in LibTorch's `parameters()` order of the matching module (dense_net.h).
  std::vector<float>& parameters(PearlNet n) { return params_[n]; }
  // Adam state (none for the target V̄).
  AdamState& adam(PearlNet n) { return adam_[n]; }
  // The gradients of the last step (∂ of each network's loss; the target's stays zero).
  const std::vector<float>& gradients(PearlNet n) const { return grads_[n]; }

  PearlStepLosses Step(const PearlStepBatch& batch);

 private:
  struct Work;
  void RunStage(const std::vector<void (PearlStep::*)(Work&)>& parts, Work& w);
  // Stage parts (each touches one network's state).
  void ForwardQ1(Work& w);
  void ForwardQ2(Work& w);
  void ForwardV(Work& w);
  void ForwardTargetV(Work& w);
  void ForwardPolicy(Work& w);
  void CriticStepQ1(Work& w);
  void CriticStepQ2(Work& w);
  void EncoderStep(Work& w);
  void NewQ1(Work& w);
  void NewQ2(Work& w);
  void ValueStep(Work& w);
  void ActionGradQ1(Work& w);
  void ActionGradQ2(Work& w);
  void PolicyStep(Work& w);
  void Posterior(Work& w);

  PearlStepShapes shapes_;
  PearlStepHyper hyper_;
  std::array<std::unique_ptr<DenseNet>, kPearlNets> nets_;
  std::array<std::vector<float>, kPearlNets> params_, grads_;
  std::array<AdamState, kPearlNets> adam_;
  std::unique_ptr<Work> work_;
  std::unique_ptr<ThreadPool> pool_;
};

}  // namespace neuromod::metarl::fast

#endif  // NEUROMOD_SYSTEMS_METARL_PEARL_FAST_PEARL_STEP_H_
