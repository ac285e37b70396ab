// PPO with a diagonal Gaussian policy for Box action spaces: the Continual World learner
// (thesis §5.5.3, Tables 5.14 and 5.17; reference dlpbc/mask-lrl 584f785
// `deep_rl/agent/PPO_agent.py` `PPOContinualLearnerAgent`, `train_continualworld.py`,
// `deep_rl/utils/normalizer.py`).
//
// The update is rl/ppo/ppo.h's (returns, GAE, advantages normalised over the rollout, clipped
// surrogate − c_H·H + c_V·½MSE, global-norm clipping, the reference Batcher) with
//   - the Gaussian log-probability and entropy of rl/gaussian/diagonal_gaussian.h;
//   - Adam (PyTorch defaults β = (0.9, 0.999), ε = 1e-8) over every parameter of the network,
//     as the reference's one `torch.optim.Adam(network.parameters())`. PyTorch 1.12's
//     `zero_grad()` leaves zero gradients, so Adam keeps moving a parameter that no longer gets a
//     gradient (an earlier task's mask scores) by its decaying momentum:
//     `reference_adam_drift: true` reproduces it, false leaves such parameters untouched;
//   - running observation and reward statistics (`RunningStatsNormalizer`,
//     `RewardRunningStatsNormalizer`): per sample, m ← m + (x − m)/(n+1),
//     v ← v·n/(n+1) + (x − m_old)(x − m_new)/(n+1); observations enter as (x − m)/√(v + 1e-6) and
//     rewards as r/√(v + 1e-6) (not centred), statistics updated before use, over the whole
//     curriculum (never reset), read-only when acting outside training;
//   - actions sampled unclipped (their log-probability is of the sample) and clipped to the
//     Box only when sent to the environment (the reference's task wrapper).
#ifndef NEUROMOD_RL_GAUSSIAN_GAUSSIAN_PPO_H_
#define NEUROMOD_RL_GAUSSIAN_GAUSSIAN_PPO_H_

#include <ATen/core/Generator.h>
#include <torch/optim/adam.h>
#include <torch/serialize/archive.h>

#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "neuromod/core/config.h"
#include "neuromod/env/space.h"
#include "neuromod/env/vector_env.h"
#include "neuromod/rl/gaussian/gaussian_actor_critic.h"
#include "neuromod/rl/ppo/ppo.h"

namespace neuromod::rl {

// The method config's `continuous:` section (used when the action space is a Box).
struct GaussianOptions {
  std::vector<int64_t> hidden_sizes{128, 128};  // each of the actor and critic bodies
  std::string activation = "tanh";              // tanh | relu
  std::string log_std = "head";                 // head (reference) | parameter
  double log_std_min = -0.6931;
  double log_std_max = 0.4055;
  bool normalize_observations = true;
  bool normalize_rewards = true;
  // Evaluation episodes act with a sample of the policy (reference: `run_episode_metaworld`
  // defaults to deterministic=False) or with its mean.
  std::string eval_actions = "sample";  // sample | mean
  bool reference_adam_drift = true;
};
// Keys: hidden_sizes, activation, log_std, log_std_min, log_std_max, normalize_observations,
// normalize_rewards, eval_actions, reference_adam_drift.
const Schema<GaussianOptions>& GaussianSchema();
// The network options these settings give for `input_dim` → `action_dim` with `num_heads`.
GaussianNetOptions MakeGaussianNetOptions(const GaussianOptions& options, int64_t input_dim,
                                          int64_t action_dim, int num_heads = 1);

// The reference's running statistics of `dim`-vectors (see above); `center`: (x − m)/std, else
// x/std.
class RunningNormalizer {
 public:
  RunningNormalizer(int64_t dim, bool center);
  // Normalises `batch` rows of `dim` values at `stride` floats apart, in place, each row first
  // updating the statistics when `update`.
  void Normalize(float* rows, int64_t batch, int64_t stride, bool update);
  torch::Tensor State() const;  // [2·dim + 1] float64: m, v, n
  void SetState(const torch::Tensor& state);
  double count() const { return n_; }

 private:
  bool center_;
  std::vector<double> m_, v_;
  double n_ = 0.0;
};

struct GaussianSamples {
  torch::Tensor states;         // [M, D] (normalised, with the label)
  torch::Tensor actions;        // [M, A] unclipped samples
  torch::Tensor old_log_probs;  // [M]
  torch::Tensor returns;        // [M]
  torch::Tensor advantages;     // [M]
  GaussianSamples IndexSelect(const torch::Tensor& index) const;
  GaussianSamples Slice(int64_t start, int64_t length) const;
  int64_t size() const { return states.size(0); }
};

// The PPO loss of `batch` (advantages as given), differentiable w.r.t. the network.
PpoLoss ComputeGaussianPpoLoss(GaussianActorCriticImpl& net, const GaussianSamples& batch,
                               const PpoOptions& options);

class GaussianPpo {
 public:
  GaussianPpo(const PpoOptions& options, const GaussianOptions& gaussian,
              std::shared_ptr<GaussianActorCriticImpl> network, at::Generator generator,
              ObservationEncoder encoder, env::Space action_space);

  void CollectRollout(env::VectorEnv& envs, int label, PpoIterationStats& stats);
  GaussianSamples ProcessRollout() const;
  // A regulariser added to every minibatch loss before clipping (EWC), as an autograd scalar.
  using Penalty = std::function<torch::Tensor()>;
  // Normalises the advantages and runs the minibatch updates. Throws RuntimeFailure on a
  // non-finite loss or gradient, with the parameters restored to before the update.
  void Update(const GaussianSamples& samples, const Penalty& penalty, PpoIterationStats& stats);

  // Actions for raw observations (normalised read-only), clipped to the Box: the mean, or a
  // sample from a generator of its own (never shifting the training stream).
  void Act(std::span<const std::byte> observations, int batch, int label, bool mean,
           std::span<float> actions);

  void Save(torch::serialize::OutputArchive& archive) const;
  void Load(torch::serialize::InputArchive& archive, const std::string& what);

  const PpoOptions& options() const { return options_; }
  const GaussianOptions& gaussian() const { return gaussian_; }
  GaussianActorCriticImpl& network() { return *network_; }
  at::Generator& generator() { return generator_; }
  const RunningNormalizer& observation_normalizer() const { return obs_norm_; }
  const RunningNormalizer& reward_normalizer() const { return reward_norm_; }

 private:
  // Encodes raw observations and normalises their observation part.
  void EncodeRows(std::span<const std::byte> observations, int batch, int label, bool update,
                  float* out);
  void ZeroGrad();
  void Clip(const float* in, int64_t rows, float* out) const;

  PpoOptions options_;
  GaussianOptions gaussian_;
  std::shared_ptr<GaussianActorCriticImpl> network_;
  std::vector<torch::Tensor> params_;
  std::unique_ptr<torch::optim::Adam> optimizer_;
  at::Generator generator_;
  at::Generator act_generator_;
  ObservationEncoder encoder_;
  env::Space action_space_;
  int64_t action_dim_;
  RunningNormalizer obs_norm_;
  RunningNormalizer reward_norm_;
  std::vector<double> low_, high_;
  // The last rollout: [T+1, N, D] states (row T: the states after it), [T, N, A] actions, ...
  torch::Tensor states_, actions_, log_probs_, values_, rewards_, masks_, truncation_values_;
  // Raw bytes and label of the observations `states_[T]` encodes, to carry them over.
  std::vector<std::byte> carried_obs_;
  int carried_label_ = -1;
};

}  // namespace neuromod::rl

#endif  // NEUROMOD_RL_GAUSSIAN_GAUSSIAN_PPO_H_
