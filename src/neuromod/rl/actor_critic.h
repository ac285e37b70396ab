// The actor-critic network interface PPO trains (thesis §5.4, §5.9.3).
//
// A network maps a batch of encoded observations (observation values / 255, concatenated with the
// one-hot task label) to categorical policy logits and a state value. Lifelong variants keep
// per-task parameters — masks (systems/masks), or one actor/critic head per task (multi-head
// EWC) — selected with `SetTask`; `EndTask` consolidates what the task learned (e.g. writes a
// linear combination of masks into the task's own scores). PPO itself is network-agnostic.
#ifndef NEUROMOD_RL_ACTOR_CRITIC_H_
#define NEUROMOD_RL_ACTOR_CRITIC_H_

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "neuromod/nn/libtorch.h"

namespace neuromod {
class SpinTeam;
}  // namespace neuromod

namespace neuromod::rl {

struct ActorCriticOutput {
  torch::Tensor logits;  // [B, num_actions]
  torch::Tensor value;   // [B]
};

class ActorCriticImpl : public torch::nn::Module {
 public:
  ~ActorCriticImpl() override = default;

  virtual ActorCriticOutput Forward(const torch::Tensor& encoded_obs) = 0;

  // Selects the parameters used for task `task_index` (0-based, order of first appearance).
  // `new_task` is true when training on the task starts for the first time.
  virtual void SetTask(int task_index, bool new_task) { (void)task_index, (void)new_task; }
  // Called once training on the current task ends.
  virtual void EndTask() {}
  // Optional hand-differentiated path (the masked network has one): when true, PPO calls
  // ManualForward/ManualBackward instead of Forward + autograd. Tested against autograd.
  virtual bool has_manual_gradients() const { return false; }
  // Logits per row ManualForward writes.
  virtual int64_t manual_num_actions() const { return 0; }
  // logits [batch, num_actions] and value [batch] of `encoded` [batch, D] (row-major), keeping
  // what ManualBackward needs. No autograd graph is built.
  virtual void ManualForward(const float* encoded, int64_t batch, float* logits, float* value) {
    (void)encoded, (void)batch, (void)logits, (void)value;
    throw std::logic_error("this network has no manual forward");
  }
  // Adds ∂L/∂θ of the last ManualForward, given ∂L/∂logits and ∂L/∂value, to the trainable
  // parameters' `.grad()` buffers.
  virtual void ManualBackward(const float* grad_logits, const float* grad_value) {
    (void)grad_logits, (void)grad_value;
    throw std::logic_error("this network has no manual backward");
  }
  // Splits the manual path's passes over `team` (nn/fused_mlp.h; same bits whatever its size).
  virtual void SetTeam(SpinTeam* team) { (void)team; }
  // Parameters the optimiser updates (frozen backbones excluded). Default: all that require grad.
  virtual std::vector<torch::Tensor> TrainableParameters() {
    std::vector<torch::Tensor> out;
    for (auto& p : parameters()) {
      if (p.requires_grad()) out.push_back(p);
    }
    return out;
  }
};

}  // namespace neuromod::rl

#endif  // NEUROMOD_RL_ACTOR_CRITIC_H_
