#include "neuromod/rl/ppo/ppo.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <vector>

#include "neuromod/core/error.h"
#include "neuromod/core/timing.h"
#include "neuromod/nn/libtorch.h"
#include "neuromod/rl/advantages.h"

namespace neuromod::rl {

namespace {
void Grow(std::vector<float>& v, int64_t n) {
  if (static_cast<int64_t>(v.size()) < n) v.resize(static_cast<size_t>(n));
}

// log Σ exp(x_k), computed in double around the maximum.
double LogSumExp(const float* x, int64_t n) {
  double top = x[0];
  for (int64_t k = 1; k < n; ++k) top = std::max(top, static_cast<double>(x[k]));
  double z = 0.0;
  for (int64_t k = 0; k < n; ++k) z += std::exp(x[k] - top);
  return top + std::log(z);
}

// An inverse-CDF draw from softmax(logits) with uniform u ∈ [0, 1); writes log π(chosen).
int64_t SampleCategorical(const float* logits, int64_t num_actions, float u, double* log_prob) {
  const double lse = LogSumExp(logits, num_actions);
  double total = 0.0;
  for (int64_t a = 0; a < num_actions; ++a) total += std::exp(logits[a] - lse);
  const double target = static_cast<double>(u) * total;
  double cumulative = 0.0;
  int64_t chosen = num_actions - 1;
  for (int64_t a = 0; a < num_actions; ++a) {
    cumulative += std::exp(logits[a] - lse);
    if (target < cumulative) {
      chosen = a;
      break;
    }
  }
  *log_prob = logits[chosen] - lse;
  return chosen;
}

}  // namespace

const Schema<PpoOptions>& PpoSchema() {
  static const auto* schema =
      &(new Schema<PpoOptions>)
           ->Add("gamma", &PpoOptions::gamma, "discount factor", InRange(0.0, 1.0))
           .Add("use_gae", &PpoOptions::use_gae, "generalised advantage estimation")
           .Add("gae_tau", &PpoOptions::gae_tau, "GAE lambda", InRange(0.0, 1.0))
           .Add("entropy_weight", &PpoOptions::entropy_weight, "entropy bonus weight", AtLeast(0.0))
           .Add("value_loss_weight", &PpoOptions::value_loss_weight,
                "weight of the 0.5*MSE value loss", AtLeast(0.0))
           .Add("ppo_ratio_clip", &PpoOptions::ppo_ratio_clip, "clip range of the ratio",
                InRange(0.0, 1.0))
           .Add("learning_rate", &PpoOptions::learning_rate, "RMSprop learning rate", AtLeast(0.0))
           .Add("rmsprop_alpha", &PpoOptions::rmsprop_alpha, "RMSprop smoothing constant",
                InRange(0.0, 1.0))
           .Add("rmsprop_eps", &PpoOptions::rmsprop_eps, "RMSprop epsilon", InRange(0.0, 1.0))
           .Add("rollout_length", &PpoOptions::rollout_length, "steps per worker per iteration",
                InRange(1, 1 << 20))
           .Add("num_mini_batches", &PpoOptions::num_mini_batches,
                "minibatches per epoch (batch = samples / this)", InRange(1, 1 << 20))
           .Add("optimization_epochs", &PpoOptions::optimization_epochs, "PPO epochs",
                InRange(1, 10000))
           .Add("reference_batcher", &PpoOptions::reference_batcher,
                "reproduce the never-reset Batcher (one effective epoch)")
           .Add("gradient_clip", &PpoOptions::gradient_clip, "global gradient-norm clip",
                AtLeast(0.0))
           .Add("hidden_sizes", &PpoOptions::hidden_sizes, "trunk hidden layer sizes",
                Check<std::vector<int64_t>>(
                    [](const std::vector<int64_t>& sizes) -> std::optional<std::string> {
                      const bool ok = !sizes.empty() && sizes.size() <= 64 &&
                                      std::all_of(sizes.begin(), sizes.end(),
                                                  [](int64_t n) { return n >= 1 && n <= 65536; });
                      if (ok) return std::nullopt;
                      return "a non-empty list of at most 64 layer sizes, each in [1, 65536]";
                    }))
           .Add("observation_scale", &PpoOptions::observation_scale,
                "factor applied to uint8 observations (1/255: CT-graph; 1: MiniGrid indices)",
                InRange(0.0, 1.0))
           .Add("bootstrap_on_truncation", &PpoOptions::bootstrap_on_truncation,
                "bootstrap from V(final observation) when a time limit cuts an episode (the "
                "reference treats truncation as termination)");
  return *schema;
}

ObservationEncoder::ObservationEncoder(const env::Space& space, int label_dim, double uint8_scale)
    : dtype_(space.dtype),
      obs_dim_(space.numel()),
      label_dim_(label_dim),
      uint8_scale_(static_cast<float>(uint8_scale)) {
  NEUROMOD_CHECK(!space.is_discrete(), "observation space must be a Box");
  NEUROMOD_CHECK(label_dim >= 0, "negative label_dim");
}

void ObservationEncoder::Encode(std::span<const std::byte> obs, int batch, int label,
                                float* out) const {
  const size_t elem = env::DTypeSize(dtype_);
  NEUROMOD_CHECK(obs.size() >= static_cast<size_t>(batch * obs_dim_) * elem,
                 "observation buffer too small");
  NEUROMOD_CHECK(label_dim_ == 0 || (label >= 0 && label < label_dim_), "label ", label,
                 " out of range for label_dim ", label_dim_);
  const int64_t width = encoded_dim();
  for (int b = 0; b < batch; ++b) {
    float* row = out + b * width;
    if (dtype_ == env::DType::kUInt8) {
      const auto* src = reinterpret_cast<const uint8_t*>(obs.data()) + b * obs_dim_;
      for (int64_t i = 0; i < obs_dim_; ++i) row[i] = static_cast<float>(src[i]) * uint8_scale_;
    } else {
      std::memcpy(row, obs.data() + static_cast<size_t>(b * obs_dim_) * 4,
                  static_cast<size_t>(obs_dim_) * 4);
    }
    for (int64_t i = 0; i < label_dim_; ++i) row[obs_dim_ + i] = i == label ? 1.0f : 0.0f;
  }
}

torch::Tensor ObservationEncoder::Encode(std::span<const std::byte> obs, int batch,
                                         int label) const {
  torch::Tensor out = torch::empty({batch, encoded_dim()});
  Encode(obs, batch, label, out.data_ptr<float>());
  return out;
}

ReturnsAndAdvantages ComputeReturnsAndAdvantages(const torch::Tensor& rewards,
                                                 const torch::Tensor& masks,
                                                 const torch::Tensor& values, double gamma,
                                                 double gae_tau, bool use_gae,
                                                 const torch::Tensor& truncation_values) {
  const int64_t steps = rewards.size(0);
  const int64_t workers = rewards.size(1);
  NEUROMOD_CHECK(values.size(0) == steps + 1, "values must hold V(s_T) as the last row");
  const torch::Tensor r = rewards.contiguous(), m = masks.contiguous(), v = values.contiguous();
  torch::Tensor returns = torch::empty({steps, workers});
  torch::Tensor advantages = torch::empty({steps, workers});
  AdvantageInputs in;
  in.steps = steps;
  in.columns = workers;
  in.rewards = r.data_ptr<float>();
  in.continues = m.data_ptr<float>();
  in.values = v.data_ptr<float>();
  torch::Tensor u;
  if (truncation_values.defined()) {
    u = truncation_values.contiguous();
    NEUROMOD_CHECK(u.numel() == steps * workers, "truncation values must be [T, N]");
    in.truncation_values = u.data_ptr<float>();
  }
  AdvantageOptions o;
  o.gamma = gamma;
  o.tau = gae_tau;
  o.use_gae = use_gae;
  rl::ComputeReturnsAndAdvantages(in, o, returns.data_ptr<float>(), advantages.data_ptr<float>());
  return {returns, advantages};
}

torch::Tensor NormalizeAdvantages(const torch::Tensor& advantages) {
  return (advantages - advantages.mean()) / (advantages.std() + 1e-6);
}

const std::vector<std::string>& PpoIterationStats::Names() {
  static const std::vector<std::string> names = {"policy_loss", "value_loss", "entropy", "penalty",
                                                 "grad_norm"};
  return names;
}

std::vector<double> PpoIterationStats::Values() const {
  return {policy_loss, value_loss, entropy, penalty, grad_norm};
}

PpoSamples PpoSamples::IndexSelect(const torch::Tensor& index) const {
  return {states.index_select(0, index), actions.index_select(0, index),
          old_log_probs.index_select(0, index), returns.index_select(0, index),
          advantages.index_select(0, index)};
}

PpoSamples PpoSamples::Slice(int64_t start, int64_t length) const {
  return {states.narrow(0, start, length), actions.narrow(0, start, length),
          old_log_probs.narrow(0, start, length), returns.narrow(0, start, length),
          advantages.narrow(0, start, length)};
}

PpoLoss ComputePpoLoss(ActorCriticImpl& net, const PpoSamples& batch, const PpoOptions& options) {
  const ActorCriticOutput out = net.Forward(batch.states);
  const torch::Tensor log_probs_all = torch::log_softmax(out.logits, -1);
  const torch::Tensor log_probs = log_probs_all.gather(1, batch.actions.unsqueeze(1)).squeeze(1);
  const torch::Tensor entropy = -(log_probs_all.exp() * log_probs_all).sum(-1).mean();
  const torch::Tensor ratio = (log_probs - batch.old_log_probs).exp();
  const torch::Tensor surrogate = ratio * batch.advantages;
  const torch::Tensor clipped =
      ratio.clamp(1.0 - options.ppo_ratio_clip, 1.0 + options.ppo_ratio_clip) * batch.advantages;
  const torch::Tensor policy = -torch::min(surrogate, clipped).mean();
  const torch::Tensor value = 0.5 * (batch.returns - out.value).pow(2).mean();
  const torch::Tensor total =
      policy - options.entropy_weight * entropy + options.value_loss_weight * value;
  return {total, policy, value, entropy};
}

PpoLossValues PpoLossAndGradient(const float* logits, const float* values, const int64_t* actions,
                                 const float* old_log_probs, const float* returns,
                                 const float* advantages, int64_t batch, int64_t num_actions,
                                 const PpoOptions& options, float* grad_logits, float* grad_value) {
  const double clip = options.ppo_ratio_clip;
  const double entropy_weight = options.entropy_weight;
  const double value_weight = options.value_loss_weight;
  double policy = 0.0, value_loss = 0.0, entropy = 0.0;
  const double inv_b = 1.0 / static_cast<double>(batch);
  for (int64_t i = 0; i < batch; ++i) {
    const float* li = logits + i * num_actions;
    const double lse = LogSumExp(li, num_actions);
    // log p_k = l_k − lse; p_k = exp(log p_k) is recomputed where needed (A is tiny).
    double h = 0.0;
    for (int64_t k = 0; k < num_actions; ++k) {
      const double logp = li[k] - lse;
      h -= std::exp(logp) * logp;
    }
    const int64_t act = actions[i];
    const double ratio = std::exp((li[act] - lse) - old_log_probs[i]);
    const double A = advantages[i];
    const double clipped = std::clamp(ratio, 1.0 - clip, 1.0 + clip);
    const double s1 = ratio * A, s2 = clipped * A;
    policy -= std::min(s1, s2) * inv_b;
    entropy += h * inv_b;
    const double dv = values[i] - returns[i];
    value_loss += 0.5 * dv * dv * inv_b;
    // d obj / d ratio with torch's min() tie rule and clamp's inclusive pass-through.
    const double g1 = s1 < s2 ? 1.0 : (s1 == s2 ? 0.5 : 0.0);
    const double g2 = s2 < s1 ? 1.0 : (s1 == s2 ? 0.5 : 0.0);
    const bool inside = ratio >= 1.0 - clip && ratio <= 1.0 + clip;
    const double dobj_dratio = g1 * A + (inside ? g2 * A : 0.0);
    const double dpolicy_dlogp = -inv_b * dobj_dratio * ratio;
    for (int64_t k = 0; k < num_actions; ++k) {
      const double logp = li[k] - lse;
      const double pk = std::exp(logp);
      const double dlogp = (k == act ? 1.0 : 0.0) - pk;
      const double dh = -pk * (logp + h);
      grad_logits[i * num_actions + k] =
          static_cast<float>(dpolicy_dlogp * dlogp - entropy_weight * inv_b * dh);
    }
    grad_value[i] = static_cast<float>(value_weight * dv * inv_b);
  }
  PpoLossValues out;
  out.total = policy - entropy_weight * entropy + value_weight * value_loss;
  out.policy = policy;
  out.value = value_loss;
  out.entropy = entropy;
  return out;
}

namespace {

// Inputs: logits [B, A], value [B]; constants in saved_data. Output: [4] = {total, policy, value
// loss, entropy}; only the first element carries gradient.
class FusedPpoLossFunction : public torch::autograd::Function<FusedPpoLossFunction> {
 public:
  static torch::Tensor forward(torch::autograd::AutogradContext* ctx, const torch::Tensor& logits,
                               const torch::Tensor& value, const torch::Tensor& actions,
                               const torch::Tensor& old_log_probs, const torch::Tensor& returns,
                               const torch::Tensor& advantages, double clip, double entropy_weight,
                               double value_weight) {
    const torch::Tensor l = logits.contiguous(), v = value.contiguous();
    const torch::Tensor a = actions.contiguous(), o = old_log_probs.contiguous(),
                        r = returns.contiguous(), adv = advantages.contiguous();
    const int64_t batch = l.size(0), num_actions = l.size(1);
    torch::Tensor grad_logits = torch::empty({batch, num_actions});
    torch::Tensor grad_value = torch::empty({batch});
    PpoOptions options;
    options.ppo_ratio_clip = clip;
    options.entropy_weight = entropy_weight;
    options.value_loss_weight = value_weight;
    const PpoLossValues f = PpoLossAndGradient(
        l.data_ptr<float>(), v.data_ptr<float>(), a.data_ptr<int64_t>(), o.data_ptr<float>(),
        r.data_ptr<float>(), adv.data_ptr<float>(), batch, num_actions, options,
        grad_logits.data_ptr<float>(), grad_value.data_ptr<float>());
    ctx->save_for_backward({grad_logits, grad_value});
    return torch::tensor({static_cast<float>(f.total), static_cast<float>(f.policy),
                          static_cast<float>(f.value), static_cast<float>(f.entropy)});
  }

  static torch::autograd::variable_list backward(torch::autograd::AutogradContext* ctx,
                                                 torch::autograd::variable_list grads) {
    const auto saved = ctx->get_saved_variables();
    const double g = grads[0][0].item<double>();
    return {saved[0] * g,    saved[1] * g,    torch::Tensor(), torch::Tensor(), torch::Tensor(),
            torch::Tensor(), torch::Tensor(), torch::Tensor(), torch::Tensor()};
  }
};

}  // namespace

PpoLoss ComputePpoLossFused(ActorCriticImpl& net, const PpoSamples& batch,
                            const PpoOptions& options) {
  const ActorCriticOutput out = net.Forward(batch.states);
  const torch::Tensor figures = FusedPpoLossFunction::apply(
      out.logits, out.value, batch.actions, batch.old_log_probs, batch.returns, batch.advantages,
      options.ppo_ratio_clip, options.entropy_weight, options.value_loss_weight);
  return {figures[0], figures[1].detach(), figures[2].detach(), figures[3].detach()};
}

int64_t MinibatchPlan::num_updates() const {
  if (batch_size == 0) return 0;
  return static_cast<int64_t>(permutations.size()) * ((num_samples + batch_size - 1) / batch_size);
}

MinibatchPlan PlanMinibatches(int64_t num_samples, const PpoOptions& options,
                              at::Generator& generator) {
  MinibatchPlan plan;
  plan.num_samples = num_samples;
  plan.batch_size = std::max<int64_t>(1, num_samples / options.num_mini_batches);
  // Reference Batcher: epoch 1 shuffles and exhausts the batcher; later epochs find it at its
  // end (it is never reset), so they draw no minibatch.
  const int epochs = options.reference_batcher ? 1 : options.optimization_epochs;
  for (int e = 0; e < epochs; ++e) {
    plan.permutations.push_back(
        torch::randperm(num_samples, generator, torch::TensorOptions().dtype(torch::kLong)));
  }
  return plan;
}

RolloutStorage::RolloutStorage(int64_t steps, int64_t workers, int64_t obs_dim)
    : states(torch::zeros({steps, workers, obs_dim})),
      actions(torch::zeros({steps, workers}, torch::kLong)),
      log_probs(torch::zeros({steps, workers})),
      values(torch::zeros({steps + 1, workers})),
      rewards(torch::zeros({steps, workers})),
      masks(torch::zeros({steps, workers})),
      truncation_values(torch::zeros({steps, workers})) {}

Ppo::Ppo(const PpoOptions& options, std::shared_ptr<ActorCriticImpl> network,
         std::vector<torch::Tensor> trainable, at::Generator generator, ObservationEncoder encoder)
    : options_(options),
      network_(std::move(network)),
      generator_(std::move(generator)),
      encoder_(encoder),
      act_rng_(DeriveSeed(generator_.current_seed(), 0xAC7)) {
  SetTrainable(std::move(trainable));
}

void Ppo::SetTrainable(std::vector<torch::Tensor> trainable) {
  auto next = std::make_unique<FlatRmsprop>(std::move(trainable), RmspropOptions()
                                                                      .lr(options_.learning_rate)
                                                                      .alpha(options_.rmsprop_alpha)
                                                                      .eps(options_.rmsprop_eps));
  if (optimizer_) next->InheritState(*optimizer_);
  next->SetTeam(team_);
  optimizer_ = std::move(next);
}

void Ppo::SetTeam(SpinTeam* team) {
  team_ = team;
  network_->SetTeam(team);
  optimizer_->SetTeam(team);
}

void Ppo::CollectRollout(env::VectorEnv& envs, int label, PpoIterationStats& stats) {
  const int64_t steps = options_.rollout_length;
  const int workers = envs.num_envs();
  if (!storage_ || storage_->states.size(1) != workers) {
    storage_ = std::make_unique<RolloutStorage>(steps, workers, encoder_.encoded_dim());
    action_buffer_.assign(static_cast<size_t>(workers), 0);
    bootstrap_rows_.assign(static_cast<size_t>(workers * encoder_.encoded_dim()), 0.0f);
  }
  RolloutStorage& s = *storage_;
  torch::NoGradGuard no_grad;
  const int64_t width = encoder_.encoded_dim();
  float* states = s.states.data_ptr<float>();
  int64_t* actions = s.actions.data_ptr<int64_t>();
  float* log_probs = s.log_probs.data_ptr<float>();
  float* values = s.values.data_ptr<float>();
  float* rewards = s.rewards.data_ptr<float>();
  float* masks = s.masks.data_ptr<float>();
  float* truncation =
      options_.bootstrap_on_truncation ? s.truncation_values.data_ptr<float>() : nullptr;
  double seconds_env = 0.0, seconds_inference = 0.0;
  for (int64_t t = 0; t <= steps; ++t) {
    auto start = std::chrono::steady_clock::now();
    float* row = t == steps ? bootstrap_rows_.data() : states + t * workers * width;
    encoder_.Encode(envs.observations(), workers, label, row);
    const int64_t num_actions = InferenceForward(row, workers);
    if (t == steps) {  // V(s_T) for bootstrapping
      std::memcpy(values + steps * workers, values_.data(), sizeof(float) * workers);
      seconds_inference += SecondsSince(start);
      break;
    }
    const torch::Tensor u = torch::rand({workers}, generator_);
    const float* up = u.data_ptr<float>();
    for (int w = 0; w < workers; ++w) {
      const float* logits = logits_.data() + w * num_actions;
      double log_prob = 0.0;
      const int64_t chosen = SampleCategorical(logits, num_actions, up[w], &log_prob);
      action_buffer_[static_cast<size_t>(w)] = chosen;
      actions[t * workers + w] = chosen;
      log_probs[t * workers + w] = static_cast<float>(log_prob);
      values[t * workers + w] = values_[static_cast<size_t>(w)];
    }
    seconds_inference += SecondsSince(start);
    start = std::chrono::steady_clock::now();
    envs.Step(action_buffer_);
    const auto r = envs.rewards();
    const auto term = envs.terminated();
    const auto trunc = envs.truncated();
    int truncated = 0;
    for (int w = 0; w < workers; ++w) {
      rewards[t * workers + w] = static_cast<float>(r[static_cast<size_t>(w)]);
      const bool done = term[static_cast<size_t>(w)] || trunc[static_cast<size_t>(w)];
      masks[t * workers + w] = done ? 0.0f : 1.0f;
      if (done) stats.episode_returns.push_back(envs.episode_returns()[static_cast<size_t>(w)]);
      if (options_.bootstrap_on_truncation) {
        truncation[t * workers + w] = 0.0f;
        truncated += trunc[static_cast<size_t>(w)] && !term[static_cast<size_t>(w)];
      }
    }
    seconds_env += SecondsSince(start);
    if (truncated > 0) BootstrapTruncated(envs, label, truncation + t * workers);
  }
  stats.env_steps += steps * workers;
  stats.seconds_env += seconds_env;
  stats.seconds_inference += seconds_inference;
}

PpoSamples Ppo::ProcessRollout() const {
  NEUROMOD_CHECK(storage_ != nullptr, "no rollout collected");
  const RolloutStorage& s = *storage_;
  const ReturnsAndAdvantages ra = ComputeReturnsAndAdvantages(
      s.rewards, s.masks, s.values, options_.gamma, options_.gae_tau, options_.use_gae,
      options_.bootstrap_on_truncation ? s.truncation_values : torch::Tensor());
  const int64_t m = s.actions.numel();
  return {s.states.reshape({m, -1}).clone(), s.actions.reshape({m}).clone(),
          s.log_probs.reshape({m}).clone(), ra.returns.reshape({m}), ra.advantages.reshape({m})};
}

PpoLossValues PpoMinibatchGradient::operator()(ActorCriticImpl& net, const PpoSamples& samples,
                                               int64_t begin, int64_t length,
                                               const PpoOptions& options) {
  if (!net.has_manual_gradients()) {
    const PpoLoss loss = ComputePpoLossFused(net, samples.Slice(begin, length), options);
    const torch::Tensor figures =
        torch::stack({loss.total, loss.policy, loss.value, loss.entropy}).detach();
    const float* f = figures.data_ptr<float>();
    if (std::isfinite(f[0])) loss.total.backward();
    return {f[0], f[1], f[2], f[3]};
  }
  const int64_t width = samples.states.size(1);
  const int64_t num_actions = net.manual_num_actions();
  Grow(logits_, length * num_actions);
  Grow(grad_logits_, length * num_actions);
  Grow(values_, length);
  Grow(grad_values_, length);
  net.ManualForward(samples.states.data_ptr<float>() + begin * width, length, logits_.data(),
                    values_.data());
  const PpoLossValues f = PpoLossAndGradient(
      logits_.data(), values_.data(), samples.actions.data_ptr<int64_t>() + begin,
      samples.old_log_probs.data_ptr<float>() + begin, samples.returns.data_ptr<float>() + begin,
      samples.advantages.data_ptr<float>() + begin, length, num_actions, options,
      grad_logits_.data(), grad_values_.data());
  if (std::isfinite(f.total)) net.ManualBackward(grad_logits_.data(), grad_values_.data());
  return f;
}

int64_t Ppo::InferenceForward(const float* encoded, int64_t batch) {
  if (network_->has_manual_gradients()) {
    const int64_t num_actions = network_->manual_num_actions();
    Grow(logits_, batch * num_actions);
    Grow(values_, batch);
    network_->ManualForward(encoded, batch, logits_.data(), values_.data());
    return num_actions;
  }
  torch::NoGradGuard no_grad;
  const torch::Tensor x =
      torch::from_blob(const_cast<float*>(encoded), {batch, encoder_.encoded_dim()}, torch::kFloat);
  const ActorCriticOutput out = network_->Forward(x);
  const torch::Tensor l = out.logits.contiguous(), v = out.value.contiguous();
  const int64_t num_actions = l.size(1);
  Grow(logits_, batch * num_actions);
  Grow(values_, batch);
  std::memcpy(logits_.data(), l.data_ptr<float>(), sizeof(float) * batch * num_actions);
  std::memcpy(values_.data(), v.data_ptr<float>(), sizeof(float) * batch);
  return num_actions;
}

void Ppo::Update(const PpoSamples& samples, const Penalty& penalty, PpoIterationStats& stats) {
  const auto start = std::chrono::steady_clock::now();
  PpoSamples data = samples;
  data.advantages = NormalizeAdvantages(samples.advantages);
  torch::Tensor params_before, square_avg_before;
  {
    torch::NoGradGuard no_grad;
    params_before = optimizer_->flat_params().clone();
    square_avg_before = optimizer_->square_avg().clone();
  }
  const MinibatchPlan plan = PlanMinibatches(data.size(), options_, generator_);
  double sum_policy = 0.0, sum_value = 0.0, sum_entropy = 0.0, sum_penalty = 0.0, sum_norm = 0.0;
  int64_t updates = 0;
  for (const torch::Tensor& permutation : plan.permutations) {
    const PpoSamples shuffled = data.IndexSelect(permutation);
    for (int64_t begin = 0; begin < plan.num_samples; begin += plan.batch_size) {
      const int64_t length = std::min(plan.batch_size, plan.num_samples - begin);
      optimizer_->ZeroGrad();
      const PpoLossValues f = minibatch_gradient_(*network_, shuffled, begin, length, options_);
      double pen = 0.0;
      if (std::isfinite(f.total) && penalty) {
        torch::NoGradGuard no_grad;
        torch::Tensor grad = optimizer_->flat_grad();
        pen = penalty(optimizer_->flat_params(), grad);
      }
      const double norm =
          std::isfinite(f.total) && std::isfinite(pen) ? optimizer_->GradNorm() : f.total + pen;
      // A finite loss can still have a non-finite gradient; neither may reach the parameters.
      if (!std::isfinite(norm)) {
        RestoreAndFail(params_before, square_avg_before,
                       internal::Concat("PPO loss or gradient is not finite (loss ", f.total + pen,
                                        ", gradient norm ", norm, ") at update ", updates));
      }
      optimizer_->ClipGradNorm(options_.gradient_clip, norm);
      sum_norm += norm;
      optimizer_->Step();
      sum_policy += f.policy;
      sum_value += f.value;
      sum_entropy += f.entropy;
      sum_penalty += pen;
      ++updates;
    }
  }
  NEUROMOD_CHECK(optimizer_->GradientsBound(), "gradients left the flat buffer");
  // Finite losses and gradients can still step the parameters (or RMSprop's averages) to
  // infinity, e.g. with a huge learning rate: such an update is undone too.
  {
    torch::NoGradGuard no_grad;
    if (!optimizer_->flat_params().isfinite().all().item<bool>() ||
        !optimizer_->square_avg().isfinite().all().item<bool>()) {
      RestoreAndFail(params_before, square_avg_before,
                     "PPO update produced non-finite parameters (learning rate " +
                         std::to_string(options_.learning_rate) + ")");
    }
  }
  const double n = std::max<int64_t>(1, updates);
  stats.policy_loss = sum_policy / n;
  stats.value_loss = sum_value / n;
  stats.entropy = sum_entropy / n;
  stats.penalty = sum_penalty / n;
  stats.grad_norm = sum_norm / n;
  stats.seconds_update += SecondsSince(start);
}

void Ppo::ActGreedy(std::span<const std::byte> observations, int batch, int label,
                    std::span<int64_t> actions) {
  NEUROMOD_CHECK(static_cast<int>(actions.size()) >= batch, "action buffer too small");
  Grow(eval_rows_, batch * encoder_.encoded_dim());
  encoder_.Encode(observations, batch, label, eval_rows_.data());
  const int64_t num_actions = InferenceForward(eval_rows_.data(), batch);
  for (int i = 0; i < batch; ++i) {
    // argmax, first maximum on ties (as torch.argmax)
    const float* l = logits_.data() + i * num_actions;
    int64_t best = 0;
    for (int64_t a = 1; a < num_actions; ++a) {
      if (l[a] > l[best]) best = a;
    }
    actions[static_cast<size_t>(i)] = best;
  }
}

void Ppo::RestoreAndFail(const torch::Tensor& params, const torch::Tensor& square_avg,
                         const std::string& what) {
  {
    torch::NoGradGuard no_grad;
    optimizer_->flat_params().copy_(params);
    optimizer_->square_avg().copy_(square_avg);
    optimizer_->MarkParamsModified();
    optimizer_->ZeroGrad();
  }
  throw RuntimeFailure(what + "; parameters restored to before the update");
}

void Ppo::BootstrapTruncated(const env::VectorEnv& envs, int label, float* out) {
  const int workers = envs.num_envs();
  const int64_t width = encoder_.encoded_dim();
  const size_t bytes = envs.observation_bytes();
  Grow(truncated_rows_, workers * width);
  std::vector<int>& rows = truncated_workers_;
  rows.clear();
  for (int w = 0; w < workers; ++w) {
    if (envs.truncated()[static_cast<size_t>(w)] && !envs.terminated()[static_cast<size_t>(w)]) {
      encoder_.Encode(envs.final_observations().subspan(static_cast<size_t>(w) * bytes, bytes), 1,
                      label, truncated_rows_.data() + static_cast<int64_t>(rows.size()) * width);
      rows.push_back(w);
    }
  }
  InferenceForward(truncated_rows_.data(), static_cast<int64_t>(rows.size()));
  for (size_t k = 0; k < rows.size(); ++k) out[rows[k]] = values_[k];
}

void Ppo::ActSample(std::span<const std::byte> observations, int batch, int label,
                    std::span<int64_t> actions) {
  NEUROMOD_CHECK(static_cast<int>(actions.size()) >= batch, "action buffer too small");
  Grow(eval_rows_, batch * encoder_.encoded_dim());
  encoder_.Encode(observations, batch, label, eval_rows_.data());
  const int64_t num_actions = InferenceForward(eval_rows_.data(), batch);
  for (int i = 0; i < batch; ++i) {
    double log_prob = 0.0;
    actions[static_cast<size_t>(i)] =
        SampleCategorical(logits_.data() + i * num_actions, num_actions,
                          static_cast<float>(act_rng_.Uniform()), &log_prob);
  }
}

std::vector<float> Ppo::ActionProbabilities(std::span<const std::byte> observation, int label) {
  Grow(eval_rows_, encoder_.encoded_dim());
  encoder_.Encode(observation, 1, label, eval_rows_.data());
  const int64_t num_actions = InferenceForward(eval_rows_.data(), 1);
  const double lse = LogSumExp(logits_.data(), num_actions);
  std::vector<float> p(static_cast<size_t>(num_actions));
  for (int64_t a = 0; a < num_actions; ++a) {
    p[static_cast<size_t>(a)] = static_cast<float>(std::exp(logits_[a] - lse));
  }
  return p;
}

}  // namespace neuromod::rl
