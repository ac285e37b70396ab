// Actor-critic networks with a diagonal Gaussian policy for Box action spaces (thesis §5.5.3,
// §5.9.3, Table 5.17: the Continual World network; reference dlpbc/mask-lrl 584f785
// `deep_rl/network/network_heads.py` `GaussianActorCriticNet_CL`, `network_bodies.py`
// `FCBody_CL`, `train_continualworld.py`).
//
// Separate actor and critic bodies (obs + one-hot label) → 128 → 128 with tanh, then three
// linear heads: the mean (no squashing: the reference's tanh on the mean is commented out), the
// log standard deviation, clamped to [log_std_min, log_std_max] = [−0.6931, 0.4055] (σ ∈ [0.5,
// 1.5]), and the value. `log_std: head` is the reference (and Table 5.17's "actor output, log
// std" layer: state-dependent); `log_std: parameter` is one state-independent vector (DeepRL's
// older `GaussianActorCriticNet`), initialised at 0, clamped the same way. Bodies are initialised
// orthogonally (gain 1) with zero bias, heads orthogonally × 1e-3 (`layer_init(..., 1e-3)`).
// Multi-head (EWC_MH): one mean, log-std and value head per task. The masked variant is
// systems/masks/mask_gaussian_network.h.
#ifndef NEUROMOD_RL_GAUSSIAN_GAUSSIAN_ACTOR_CRITIC_H_
#define NEUROMOD_RL_GAUSSIAN_GAUSSIAN_ACTOR_CRITIC_H_

#include <ATen/core/Generator.h>
#include <torch/nn/module.h>
#include <torch/nn/modules/linear.h>

#include <string>
#include <vector>

namespace neuromod::rl {

struct GaussianOutput {
  torch::Tensor mean;     // [B, A]
  torch::Tensor log_std;  // [B, A] or [1, A] (state-independent), clamped
  torch::Tensor value;    // [B]
};

enum class Activation { kTanh, kRelu };
enum class LogStdKind { kHead, kParameter };

// The network interface Gaussian PPO trains; lifelong variants select per-task parameters.
class GaussianActorCriticImpl : public torch::nn::Module {
 public:
  ~GaussianActorCriticImpl() override = default;
  virtual GaussianOutput Forward(const torch::Tensor& encoded_obs) = 0;
  // As ActorCriticImpl: parameters of task `task_index`; `new_task` on its first training.
  virtual void SetTask(int task_index, bool new_task) { (void)task_index, (void)new_task; }
  virtual void EndTask() {}
  // Every parameter the optimiser holds (the reference's one Adam over `network.parameters()`).
  virtual std::vector<torch::Tensor> OptimizerParameters();
  // The parameters the current task's loss reaches (EWC's Fisher/anchor for plain nets).
  virtual std::vector<torch::Tensor> TrainableParameters() { return OptimizerParameters(); }
};

struct GaussianNetOptions {
  GaussianNetOptions(int64_t input_dim, int64_t action_dim)
      : input_dim_(input_dim), action_dim_(action_dim) {}
  TORCH_ARG(int64_t, input_dim);
  TORCH_ARG(int64_t, action_dim);
  TORCH_ARG(std::vector<int64_t>, hidden_sizes) = std::vector<int64_t>{128, 128};
  TORCH_ARG(Activation, activation) = Activation::kTanh;
  TORCH_ARG(LogStdKind, log_std) = LogStdKind::kHead;
  TORCH_ARG(double, log_std_min) = -0.6931;
  TORCH_ARG(double, log_std_max) = 0.4055;
  TORCH_ARG(int, num_heads) = 1;
  TORCH_ARG(double, head_init_scale) = 1e-3;
};

// "tanh" / "relu", "head" / "parameter" (ConfigError naming `key` otherwise).
Activation ParseActivation(const std::string& name, const std::string& key);
LogStdKind ParseLogStdKind(const std::string& name, const std::string& key);
torch::Tensor Activate(const torch::Tensor& x, Activation activation);

class GaussianMlpActorCriticImpl : public GaussianActorCriticImpl {
 public:
  // Draws from `generator` in the order actor body, critic body, then per head: mean, value,
  // log std (the reference's construction order: fc_action, fc_critic, then fc_log_std).
  GaussianMlpActorCriticImpl(const GaussianNetOptions& options, at::Generator generator);
  GaussianOutput Forward(const torch::Tensor& encoded_obs) override;
  // Multi-head: selects head `task_index`.
  void SetTask(int task_index, bool new_task) override;
  // Multi-head: the shared bodies and the current task's heads.
  std::vector<torch::Tensor> TrainableParameters() override;
  const GaussianNetOptions& options() const { return options_; }
  int head() const { return head_; }

 private:
  GaussianNetOptions options_;
  std::vector<torch::nn::Linear> actor_body_, critic_body_;
  std::vector<torch::nn::Linear> mean_heads_, log_std_heads_, value_heads_;
  std::vector<torch::Tensor> log_std_params_;
  int head_ = 0;
};
TORCH_MODULE(GaussianMlpActorCritic);

}  // namespace neuromod::rl

#endif  // NEUROMOD_RL_GAUSSIAN_GAUSSIAN_ACTOR_CRITIC_H_
