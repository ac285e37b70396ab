// PPO for recurrent policies (Schulman et al. 2017 with truncated backpropagation through time):
// the update behind RL² in thesis §3.5.1 (Figs. 3.4, 3.5), where Duan et al. used TRPO.
//
// A rollout is N parallel streams × T steps, time-major, recorded with the hidden state each
// stream had before its first step; a stream's sequences (RL²: trials) follow each other, and
// `starts` marks the steps that begin one (the hidden state is zeroed there, gru_actor_critic.h).
// The update:
//  - value targets and advantages by GAE from rl/advantages.h, with `continues` = 0 at the last
//    step of a sequence (so an RL² trial is one discounted return across its episodes) and
//    bootstrapped from V after the rollout's last step;
//  - advantages normalised over the rollout, (A − mean) / (std + 1e-8);
//  - `epochs` passes; each shuffles the N streams into `minibatches` groups and, per group,
//    unrolls the whole T steps from the recorded initial state (gradients flow through the
//    rollout; truncated at its start), then takes one Adam step on the clipped objective
//      L = −mean(min(ρA, clip(ρ, 1 ± ε)A)) − c_H·mean(H) + c_V·0.5·mean((R − V)²)
//    (rl/ppo/ppo.h's PpoLossAndGradient, the one PPO loss of the project), after clipping the
//    global gradient norm.
#ifndef NEUROMOD_RL_RECURRENT_RECURRENT_PPO_H_
#define NEUROMOD_RL_RECURRENT_RECURRENT_PPO_H_

#include <ATen/core/Generator.h>

#include <cstdint>
#include <memory>
#include <vector>

#include "neuromod/nn/libtorch.h"
#include "neuromod/rl/ppo/ppo.h"
#include "neuromod/rl/recurrent/gru_actor_critic.h"

namespace neuromod::rl {

struct RecurrentPpoOptions {
  double gamma = 0.99;
  double gae_lambda = 0.95;
  double clip = 0.2;
  double entropy_weight = 0.01;
  double value_loss_weight = 0.5;  // weight of the 0.5·MSE value loss
  double learning_rate = 5e-4;     // Adam
  double adam_eps = 1e-5;
  int epochs = 4;
  int minibatches = 4;  // groups of streams per epoch (must divide nothing; sizes differ by ≤ 1)
  double gradient_clip = 0.5;
};

// Buffers of one rollout (allocated once, overwritten by each collection).
struct RecurrentRollout {
  RecurrentRollout(int64_t steps, int64_t streams, int64_t input_size, int64_t hidden_size);
  int64_t steps() const { return inputs.size(0); }
  int64_t streams() const { return inputs.size(1); }
  torch::Tensor inputs;          // [T, N, D]
  torch::Tensor starts;          // [T, N]  1: a sequence begins at step t (state zeroed before it)
  torch::Tensor actions;         // [T, N]  int64
  torch::Tensor log_probs;       // [T, N]  log π(a_t) when acting
  torch::Tensor values;          // [T + 1, N]  V(s_t); row T: V after the last step
  torch::Tensor rewards;         // [T, N]
  torch::Tensor continues;       // [T, N]  0 where a sequence ended at step t
  torch::Tensor initial_hidden;  // [N, H]  the state before step 0
};

struct RecurrentTargets {
  torch::Tensor returns;     // [T, N]
  torch::Tensor advantages;  // [T, N], normalised
};
// GAE over the rollout (rl/advantages.h), then normalisation.
RecurrentTargets ComputeRecurrentTargets(const RecurrentRollout& rollout,
                                         const RecurrentPpoOptions& options);

// The loss of the streams `columns` of the rollout, unrolled from their initial states, with its
// gradient accumulated into the network's parameters' .grad(). Returns the loss figures.
PpoLossValues RecurrentPpoLossAndBackward(GruActorCriticImpl& net, const RecurrentRollout& rollout,
                                          const RecurrentTargets& targets,
                                          const torch::Tensor& columns,
                                          const RecurrentPpoOptions& options);

struct RecurrentPpoStats {
  double policy_loss = 0, value_loss = 0, entropy = 0, grad_norm = 0;  // means over updates
};

class RecurrentPpo {
 public:
  RecurrentPpo(GruActorCritic net, const RecurrentPpoOptions& options, at::Generator generator);
  RecurrentPpoStats Update(const RecurrentRollout& rollout);
  GruActorCritic& net() { return net_; }
  torch::optim::Adam& optimizer() { return optimizer_; }

 private:
  GruActorCritic net_;
  RecurrentPpoOptions options_;
  at::Generator generator_;
  torch::optim::Adam optimizer_;
};

}  // namespace neuromod::rl

#endif  // NEUROMOD_RL_RECURRENT_RECURRENT_PPO_H_
