// A recurrent actor-critic: one GRU cell (Cho et al. 2014, PyTorch's gate convention) whose
// hidden state feeds a categorical policy head and a value head. It is the RL² policy of thesis
// §3.5.1 (Duan et al. 2016: "a GRU whose hidden state is kept across the episodes of a trial"),
// but nothing in it is RL²-specific: sequences are any time-major [T, N] batch, and a 0/1
// `starts` mask says where a new sequence begins, i.e. where the hidden state is zeroed before the
// step — so N parallel streams of back-to-back sequences (trials) are unrolled in one pass and
// give exactly what separate unrolls from a zero state would (tested).
//
//   r = σ(W_ir x + b_ir + W_hr h + b_hr)   z = σ(W_iz x + b_iz + W_hz h + b_hz)
//   n = tanh(W_in x + b_in + r ⊙ (W_hn h + b_hn))   h' = (1 − z) ⊙ n + z ⊙ h
#ifndef NEUROMOD_RL_RECURRENT_GRU_ACTOR_CRITIC_H_
#define NEUROMOD_RL_RECURRENT_GRU_ACTOR_CRITIC_H_

#include <ATen/core/Generator.h>
#include <torch/nn/modules/rnn.h>

#include <cstdint>

#include "neuromod/nn/libtorch.h"

namespace neuromod::rl {

struct GruActorCriticOptions {
  GruActorCriticOptions(int64_t input_size, int64_t num_actions)
      : input_size_(input_size), num_actions_(num_actions) {}
  TORCH_ARG(int64_t, input_size);
  TORCH_ARG(int64_t, num_actions);
  TORCH_ARG(int64_t, hidden_size) = 128;
  // The policy head's initial weights are scaled by this (a near-uniform initial policy).
  TORCH_ARG(double, policy_init_scale) = 0.01;
};

struct RecurrentOutput {
  torch::Tensor logits;  // [N, A] (Step) or [T, N, A] (Unroll)
  torch::Tensor values;  // [N] or [T, N]
  torch::Tensor hidden;  // [N, H]: the state after the last step
};

class GruActorCriticImpl : public torch::nn::Module {
 public:
  // Parameters drawn from `generator` as PyTorch's defaults draw them: U(±1/√H) for the GRU,
  // U(±1/√fan_in) for the heads (then the policy weights scaled by policy_init_scale).
  GruActorCriticImpl(const GruActorCriticOptions& options, at::Generator generator);

  const GruActorCriticOptions& options() const { return options_; }
  // One step: x [N, input], h [N, H].
  RecurrentOutput Step(const torch::Tensor& x, const torch::Tensor& h);
  // x [T, N, input], h0 [N, H], starts [T, N] (1: zero the state before step t).
  RecurrentOutput Unroll(const torch::Tensor& x, const torch::Tensor& h0,
                         const torch::Tensor& starts);
  torch::Tensor InitialHidden(int64_t n) const;

  torch::nn::GRUCell gru{nullptr};
  torch::nn::Linear policy{nullptr}, value{nullptr};

 private:
  GruActorCriticOptions options_;
};
TORCH_MODULE(GruActorCritic);

}  // namespace neuromod::rl

#endif  // NEUROMOD_RL_RECURRENT_GRU_ACTOR_CRITIC_H_
