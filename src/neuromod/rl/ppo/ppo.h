// Proximal Policy Optimisation as mask-lrl runs it (thesis §5.4, Table 5.14; reference
// `PPOContinualLearnerAgent.iteration`, DeepRL).
//
// One iteration: every worker of a VectorEnv steps `rollout_length` times under the current
// policy (one batched forward per step), then
//   R_t = r_t + γ m_t R_{t+1} (bootstrapped from V(s_T)) are the value targets,
//   δ_t = r_t + γ m_t V_{t+1} − V_t and A_t = δ_t + γτ m_t A_{t+1} (GAE), m = 1 − done,
//   advantages are normalised over all samples: (A − mean) / (std + 1e-6),
//   loss = −mean(min(ρA, clip(ρ, 1±ε)A)) − c_H·mean(H) + c_V·0.5·mean((R − V)²),
// minimised by RMSprop after global-norm clipping. Minibatches: the reference's `Batcher` is never
// reset, so of its 8 epochs only the first draws minibatches — 64 of 8 samples from one shuffle —
// and that is the default (`reference_batcher`); `reference_batcher: false` runs true multi-epoch
// PPO (a fresh shuffle and all minibatches in every epoch). Observations are encoded as uint8
// values × `observation_scale` (1/255 by default; float spaces as is) followed by the one-hot task
// label.
#ifndef NEUROMOD_RL_PPO_PPO_H_
#define NEUROMOD_RL_PPO_PPO_H_

#include <ATen/core/Generator.h>
#include <torch/types.h>

#include <cstddef>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "neuromod/core/config.h"
#include "neuromod/core/rng.h"
#include "neuromod/env/space.h"
#include "neuromod/env/vector_env.h"
#include "neuromod/rl/actor_critic.h"
#include "neuromod/rl/flat_rmsprop.h"

namespace neuromod::rl {

struct PpoOptions {
  double gamma = 0.99;
  bool use_gae = true;
  double gae_tau = 0.99;
  double entropy_weight = 0.1;
  double value_loss_weight = 1.0;  // weight of the 0.5·MSE value loss
  double ppo_ratio_clip = 0.1;
  double learning_rate = 1.5e-4;
  double rmsprop_alpha = 0.99;
  double rmsprop_eps = 1e-8;
  int rollout_length = 128;
  int num_mini_batches = 64;
  int optimization_epochs = 8;
  bool reference_batcher = true;
  double gradient_clip = 5.0;
  std::vector<int64_t> hidden_sizes{200, 200, 200};
  // uint8 observations are multiplied by this before entering the network: 1/255 is mask-lrl's
  // `ImageNormalizer` (CT-graph); MiniGrid's 0–10 object/colour/state indices go in unscaled
  // (DeepRL's `RescaleNormalizer(1)`), see configs/experiments/mg10.yaml.
  double observation_scale = 1.0 / 255.0;
  // The reference's `done` includes the time limit (MG10's episodes end at 324 steps), so GAE
  // and the returns stop at a truncation as at a termination: the default. True bootstraps from
  // V(final observation) instead (rl/advantages.h's truncation values).
  bool bootstrap_on_truncation = false;
};

// Keys: gamma, use_gae, gae_tau, entropy_weight, value_loss_weight, ppo_ratio_clip,
// learning_rate, rmsprop_alpha, rmsprop_eps, rollout_length, num_mini_batches,
// optimization_epochs, reference_batcher, gradient_clip, hidden_sizes, observation_scale,
// bootstrap_on_truncation.
const Schema<PpoOptions>& PpoSchema();

// What one PPO iteration (rollout + update) measured; losses are means over the minibatch
// updates, grad_norm the mean global norm before clipping.
struct PpoIterationStats {
  int64_t env_steps = 0;                // environment steps of the rollout
  std::vector<double> episode_returns;  // returns of the training episodes that ended
  double policy_loss = 0.0, value_loss = 0.0, entropy = 0.0, penalty = 0.0, grad_norm = 0.0;
  // Seconds in environment stepping, rollout inference and the update.
  double seconds_env = 0.0, seconds_inference = 0.0, seconds_update = 0.0;

  // train.csv's statistic columns: policy_loss, value_loss, entropy, penalty, grad_norm.
  static const std::vector<std::string>& Names();
  std::vector<double> Values() const;  // in the order of Names()
};

// obs (uint8 × scale, or float32 as is) ++ one-hot(label, label_dim).
class ObservationEncoder {
 public:
  ObservationEncoder(const env::Space& space, int label_dim, double uint8_scale = 1.0 / 255.0);
  int64_t obs_dim() const { return obs_dim_; }
  int64_t encoded_dim() const { return obs_dim_ + label_dim_; }
  // Writes `batch` encoded rows to `out` (batch × encoded_dim floats).
  void Encode(std::span<const std::byte> obs, int batch, int label, float* out) const;
  torch::Tensor Encode(std::span<const std::byte> obs, int batch, int label) const;

 private:
  env::DType dtype_;
  int64_t obs_dim_;
  int64_t label_dim_;
  float uint8_scale_;
};

struct ReturnsAndAdvantages {
  torch::Tensor returns;     // [T, N]
  torch::Tensor advantages;  // [T, N], not normalised
};
// rewards, masks (1 − done): [T, N]; values: [T + 1, N] with V(s_T) last; truncation_values
// (optional, [T, N]): V(final observation) where a time limit cut the episode. float32. Calls
// rl/advantages.h.
ReturnsAndAdvantages ComputeReturnsAndAdvantages(
    const torch::Tensor& rewards, const torch::Tensor& masks, const torch::Tensor& values,
    double gamma, double gae_tau, bool use_gae,
    const torch::Tensor& truncation_values = torch::Tensor());
// (a − mean) / (std + 1e-6), unbiased std over all entries.
torch::Tensor NormalizeAdvantages(const torch::Tensor& advantages);

// Flat samples of one rollout (M = T·N, time-major).
struct PpoSamples {
  torch::Tensor states;         // [M, D]
  torch::Tensor actions;        // [M] int64
  torch::Tensor old_log_probs;  // [M]
  torch::Tensor returns;        // [M]
  torch::Tensor advantages;     // [M] (normalised when fed to the loss)
  PpoSamples IndexSelect(const torch::Tensor& index) const;
  PpoSamples Slice(int64_t start, int64_t length) const;
  int64_t size() const { return actions.size(0); }
};

struct PpoLoss {
  torch::Tensor total;    // policy − c_H·entropy + c_V·value
  torch::Tensor policy;   // −mean(min(ρA, clip(ρ)A))
  torch::Tensor value;    // 0.5·mean((R − V)²)
  torch::Tensor entropy;  // mean entropy
};
PpoLoss ComputePpoLoss(ActorCriticImpl& net, const PpoSamples& batch, const PpoOptions& options);
// The same loss as one autograd node over (logits, value) with a hand-written backward (PyTorch's
// derivative conventions, e.g. min() splits the gradient on ties), computed in double: the update
// uses it, as the ~40 tiny autograd ops of the generic graph cost more than the network itself
// on minibatches of 8. Tested against ComputePpoLoss.
PpoLoss ComputePpoLossFused(ActorCriticImpl& net, const PpoSamples& batch,
                            const PpoOptions& options);

// The same loss on raw buffers — logits [batch, A], values [batch], the minibatch's actions, old
// log-probabilities, returns and (normalised) advantages — with its gradient w.r.t. logits and
// values written to `grad_logits` / `grad_value`. ComputePpoLossFused and the networks with a
// manual backward use it.
struct PpoLossValues {
  double total = 0, policy = 0, value = 0, entropy = 0;
};
PpoLossValues PpoLossAndGradient(const float* logits, const float* values, const int64_t* actions,
                                 const float* old_log_probs, const float* returns,
                                 const float* advantages, int64_t batch, int64_t num_actions,
                                 const PpoOptions& options, float* grad_logits, float* grad_value);

// The loss of minibatch samples[begin, begin + length) with its gradient added to the trainable
// parameters' `.grad()` buffers when the loss is finite: the network's manual path when it has
// one, autograd over ComputePpoLossFused otherwise. The update and EWC's Fisher use it; scratch
// buffers are kept between calls.
class PpoMinibatchGradient {
 public:
  PpoLossValues operator()(ActorCriticImpl& net, const PpoSamples& samples, int64_t begin,
                           int64_t length, const PpoOptions& options);

 private:
  std::vector<float> logits_, values_, grad_logits_, grad_values_;
};

// The permutations an iteration's update walks through: minibatch k of epoch e is
// permutations[e][k·batch_size, (k+1)·batch_size) (the last one may be shorter).
struct MinibatchPlan {
  std::vector<torch::Tensor> permutations;
  int64_t batch_size = 0;
  int64_t num_samples = 0;
  int64_t num_updates() const;
};
MinibatchPlan PlanMinibatches(int64_t num_samples, const PpoOptions& options,
                              at::Generator& generator);

// Rollout buffers for N workers × T steps, allocated once.
struct RolloutStorage {
  RolloutStorage(int64_t steps, int64_t workers, int64_t obs_dim);
  torch::Tensor states;             // [T, N, D]
  torch::Tensor actions;            // [T, N] int64
  torch::Tensor log_probs;          // [T, N]
  torch::Tensor values;             // [T + 1, N]
  torch::Tensor rewards;            // [T, N]
  torch::Tensor masks;              // [T, N]  1 − done
  torch::Tensor truncation_values;  // [T, N]  V(final obs) of truncated steps, else 0
};

class Ppo {
 public:
  // `trainable` are the parameters the optimiser updates (re-pointed into one flat buffer).
  Ppo(const PpoOptions& options, std::shared_ptr<ActorCriticImpl> network,
      std::vector<torch::Tensor> trainable, at::Generator generator, ObservationEncoder encoder);

  // Steps `envs` rollout_length times, sampling actions from the network (label `label`).
  void CollectRollout(env::VectorEnv& envs, int label, PpoIterationStats& stats);
  // Returns, raw advantages and the flattened samples of the last rollout.
  PpoSamples ProcessRollout() const;
  // A regulariser added to every minibatch loss before clipping (EWC): given the optimiser's
  // flat parameters, adds its gradient into the flat gradient and returns its value.
  using Penalty = std::function<double(const torch::Tensor& flat_params, torch::Tensor& flat_grad)>;
  // PPO update on `samples` (advantages are normalised here). Throws RuntimeFailure on a NaN/Inf
  // loss, gradient or resulting parameter, restoring the parameters and optimiser state from
  // before the update.
  void Update(const PpoSamples& samples, const Penalty& penalty, PpoIterationStats& stats);
  // Rebinds the optimiser to another parameter set, keeping the running averages of shared ones.
  void SetTrainable(std::vector<torch::Tensor> trainable);
  // Splits the network's manual passes and the optimiser's element-wise steps over `team`
  // (results unchanged, bit for bit, whatever its size); nullptr: the calling thread alone.
  void SetTeam(SpinTeam* team);

  // Greedy actions (argmax of logits) for raw observations.
  void ActGreedy(std::span<const std::byte> observations, int batch, int label,
                 std::span<int64_t> actions);
  // Actions drawn from the policy with a generator of their own (seeded from the training
  // generator's initial seed), so acting outside training never shifts the training stream.
  void ActSample(std::span<const std::byte> observations, int batch, int label,
                 std::span<int64_t> actions);
  std::vector<float> ActionProbabilities(std::span<const std::byte> observation, int label);

  const PpoOptions& options() const { return options_; }
  ActorCriticImpl& network() { return *network_; }
  FlatRmsprop& optimizer() { return *optimizer_; }
  const ObservationEncoder& encoder() const { return encoder_; }
  at::Generator& generator() { return generator_; }
  RolloutStorage& storage() { return *storage_; }

 private:
  PpoOptions options_;
  std::shared_ptr<ActorCriticImpl> network_;
  std::unique_ptr<FlatRmsprop> optimizer_;
  at::Generator generator_;
  ObservationEncoder encoder_;
  std::unique_ptr<RolloutStorage> storage_;
  PpoMinibatchGradient minibatch_gradient_;
  SpinTeam* team_ = nullptr;
  // logits_ / values_ of `batch` encoded rows; returns the number of actions.
  int64_t InferenceForward(const float* encoded, int64_t batch);
  // Puts the parameters and RMSprop state back and throws RuntimeFailure(what).
  [[noreturn]] void RestoreAndFail(const torch::Tensor& params, const torch::Tensor& square_avg,
                                   const std::string& what);
  // V(final observation) of the workers a time limit just cut, written to out[worker].
  void BootstrapTruncated(const env::VectorEnv& envs, int label, float* out);

  Rng act_rng_;
  std::vector<int64_t> action_buffer_;
  // Scratch reused across steps and minibatches (grown, never shrunk).
  std::vector<float> bootstrap_rows_, eval_rows_;
  std::vector<float> logits_, values_;
  std::vector<float> truncated_rows_;
  std::vector<int> truncated_workers_;
};

}  // namespace neuromod::rl

#endif  // NEUROMOD_RL_PPO_PPO_H_
