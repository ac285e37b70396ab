#include "neuromod/rl/gaussian/gaussian_ppo.h"

#include <ATen/CPUGeneratorImpl.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>

#include "neuromod/core/error.h"
#include "neuromod/core/rng.h"
#include "neuromod/core/timing.h"
#include "neuromod/nn/checked_load.h"
#include "neuromod/nn/libtorch.h"
#include "neuromod/rl/gaussian/diagonal_gaussian.h"

namespace neuromod::rl {

const Schema<GaussianOptions>& GaussianSchema() {
  using O = GaussianOptions;
  static const auto* schema =
      &(new Schema<O>)
           ->Add("hidden_sizes", &O::hidden_sizes,
                 "hidden layer sizes of each of the actor and critic bodies (Table 5.17)",
                 Check<std::vector<int64_t>>(
                     [](const std::vector<int64_t>& sizes) -> std::optional<std::string> {
                       const bool ok = !sizes.empty() && sizes.size() <= 64 &&
                                       std::all_of(sizes.begin(), sizes.end(),
                                                   [](int64_t n) { return n >= 1 && n <= 65536; });
                       if (ok) return std::nullopt;
                       return "a non-empty list of at most 64 layer sizes, each in [1, 65536]";
                     }))
           .Add("activation", &O::activation, "body activation", OneOf({"tanh", "relu"}))
           .Add("log_std", &O::log_std,
                "head: a linear layer of the actor body (reference); parameter: one "
                "state-independent vector",
                OneOf({"head", "parameter"}))
           .Add("log_std_min", &O::log_std_min, "lower clamp of log sigma", InRange(-20.0, 20.0))
           .Add("log_std_max", &O::log_std_max, "upper clamp of log sigma", InRange(-20.0, 20.0))
           .Add("normalize_observations", &O::normalize_observations,
                "running mean/std observation normaliser (reference RunningStatsNormalizer)")
           .Add("normalize_rewards", &O::normalize_rewards,
                "running-std reward scaling (reference RewardRunningStatsNormalizer)")
           .Add("eval_actions", &O::eval_actions,
                "evaluation episodes act with a policy sample (reference) or its mean",
                OneOf({"sample", "mean"}))
           .Add("reference_adam_drift", &O::reference_adam_drift,
                "keep zero gradients so Adam moves parameters that no longer get gradient "
                "(PyTorch 1.12 zero_grad)")
           .Validate([](const O& o, const std::string& prefix) {
             if (o.log_std_min > o.log_std_max) {
               throw ConfigError(internal::Concat(
                   "config key '", prefix, "log_std_min': ", o.log_std_min, " is above ", prefix,
                   "log_std_max (", o.log_std_max, "); allowed: log_std_min <= log_std_max"));
             }
           });
  return *schema;
}

GaussianNetOptions MakeGaussianNetOptions(const GaussianOptions& o, int64_t input_dim,
                                          int64_t action_dim, int num_heads) {
  if (o.log_std_min > o.log_std_max) {
    throw ConfigError("continuous.log_std_min: " + std::to_string(o.log_std_min) +
                      " is above continuous.log_std_max " + std::to_string(o.log_std_max));
  }
  return GaussianNetOptions(input_dim, action_dim)
      .hidden_sizes(o.hidden_sizes)
      .activation(ParseActivation(o.activation, "continuous.activation"))
      .log_std(ParseLogStdKind(o.log_std, "continuous.log_std"))
      .log_std_min(o.log_std_min)
      .log_std_max(o.log_std_max)
      .num_heads(num_heads);
}

// ---------------------------------------------------------------------------------------------

RunningNormalizer::RunningNormalizer(int64_t dim, bool center)
    : center_(center), m_(static_cast<size_t>(dim), 0.0), v_(static_cast<size_t>(dim), 0.0) {}

void RunningNormalizer::Normalize(float* rows, int64_t batch, int64_t stride, bool update) {
  const size_t dim = m_.size();
  for (int64_t b = 0; b < batch; ++b) {
    float* row = rows + b * stride;
    if (update) {
      const double keep = n_ / (n_ + 1.0), add = 1.0 / (n_ + 1.0);
      for (size_t i = 0; i < dim; ++i) {
        const double x = row[i];
        const double m_new = m_[i] * keep + x * add;
        v_[i] = v_[i] * keep + (x - m_[i]) * (x - m_new) * add;
        m_[i] = m_new;
      }
      n_ += 1.0;
    }
    for (size_t i = 0; i < dim; ++i) {
      const double x = row[i];
      const double scale = 1.0 / std::sqrt(v_[i] + 1e-6);
      row[i] = static_cast<float>(center_ ? (x - m_[i]) * scale : x * scale);
    }
  }
}

torch::Tensor RunningNormalizer::State() const {
  const auto dim = static_cast<int64_t>(m_.size());
  torch::Tensor s = torch::empty({2 * dim + 1}, torch::kDouble);
  double* p = s.data_ptr<double>();
  std::copy(m_.begin(), m_.end(), p);
  std::copy(v_.begin(), v_.end(), p + dim);
  p[2 * dim] = n_;
  return s;
}

void RunningNormalizer::SetState(const torch::Tensor& state) {
  const auto dim = static_cast<int64_t>(m_.size());
  NEUROMOD_CHECK(state.numel() == 2 * dim + 1, "normaliser state has ", state.numel(),
                 " values, expected ", 2 * dim + 1);
  const torch::Tensor s = state.to(torch::kDouble).contiguous();
  const double* p = s.data_ptr<double>();
  std::copy(p, p + dim, m_.begin());
  std::copy(p + dim, p + 2 * dim, v_.begin());
  n_ = p[2 * dim];
}

// ---------------------------------------------------------------------------------------------

GaussianSamples GaussianSamples::IndexSelect(const torch::Tensor& index) const {
  return {states.index_select(0, index), actions.index_select(0, index),
          old_log_probs.index_select(0, index), returns.index_select(0, index),
          advantages.index_select(0, index)};
}

GaussianSamples GaussianSamples::Slice(int64_t start, int64_t length) const {
  return {states.narrow(0, start, length), actions.narrow(0, start, length),
          old_log_probs.narrow(0, start, length), returns.narrow(0, start, length),
          advantages.narrow(0, start, length)};
}

PpoLoss ComputeGaussianPpoLoss(GaussianActorCriticImpl& net, const GaussianSamples& batch,
                               const PpoOptions& options) {
  const GaussianOutput out = net.Forward(batch.states);
  const torch::Tensor log_probs = GaussianLogProb(out.mean, out.log_std, batch.actions);
  const torch::Tensor entropy = GaussianEntropy(out.log_std).mean();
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

// ---------------------------------------------------------------------------------------------

GaussianPpo::GaussianPpo(const PpoOptions& options, const GaussianOptions& gaussian,
                         std::shared_ptr<GaussianActorCriticImpl> network, at::Generator generator,
                         ObservationEncoder encoder, env::Space action_space)
    : options_(options),
      gaussian_(gaussian),
      network_(std::move(network)),
      generator_(std::move(generator)),
      act_generator_(
          at::make_generator<at::CPUGeneratorImpl>(DeriveSeed(generator_.current_seed(), 0xAC7))),
      encoder_(encoder),
      action_space_(std::move(action_space)),
      action_dim_(action_space_.numel()),
      obs_norm_(encoder.obs_dim(), /*center=*/true),
      reward_norm_(1, /*center=*/false) {
  NEUROMOD_CHECK(!action_space_.is_discrete(), "Gaussian PPO needs a Box action space");
  for (int64_t i = 0; i < action_dim_; ++i) {
    low_.push_back(action_space_.low_at(i));
    high_.push_back(action_space_.high_at(i));
  }
  params_ = network_->OptimizerParameters();
  optimizer_ = std::make_unique<torch::optim::Adam>(
      params_, torch::optim::AdamOptions(options_.learning_rate));
}

void GaussianPpo::EncodeRows(std::span<const std::byte> observations, int batch, int label,
                             bool update, float* out) {
  encoder_.Encode(observations, batch, label, out);
  if (gaussian_.normalize_observations) {
    obs_norm_.Normalize(out, batch, encoder_.encoded_dim(), update);
  }
}

void GaussianPpo::Clip(const float* in, int64_t rows, float* out) const {
  for (int64_t r = 0; r < rows; ++r) {
    for (int64_t k = 0; k < action_dim_; ++k) {
      const auto i = static_cast<size_t>(k);
      out[r * action_dim_ + k] =
          static_cast<float>(std::clamp<double>(in[r * action_dim_ + k], low_[i], high_[i]));
    }
  }
}

void GaussianPpo::CollectRollout(env::VectorEnv& envs, int label, PpoIterationStats& stats) {
  const int64_t steps = options_.rollout_length;
  const int workers = envs.num_envs();
  const int64_t width = encoder_.encoded_dim();
  NEUROMOD_CHECK(envs.single_action_space().numel() == action_dim_, "action space mismatch");
  torch::NoGradGuard no_grad;
  const bool fresh = !states_.defined() || states_.size(1) != workers;
  if (fresh) {
    states_ = torch::zeros({steps + 1, workers, width});
    actions_ = torch::zeros({steps, workers, action_dim_});
    log_probs_ = torch::zeros({steps, workers});
    values_ = torch::zeros({steps + 1, workers});
    rewards_ = torch::zeros({steps, workers});
    masks_ = torch::zeros({steps, workers});
    truncation_values_ = torch::zeros({steps, workers});
  }
  float* states = states_.data_ptr<float>();
  const auto obs = envs.observations();
  // The reference normalises each observation once, when it arrives: the states after the last
  // rollout start this one unless the environments were reset (evaluation, a new task) since.
  const bool carry = !fresh && carried_label_ == label && carried_obs_.size() == obs.size() &&
                     std::memcmp(carried_obs_.data(), obs.data(), obs.size()) == 0;
  if (carry) {
    std::memcpy(states, states + steps * workers * width, sizeof(float) * workers * width);
  } else {
    EncodeRows(obs, workers, label, true, states);
  }
  std::vector<float> clipped(static_cast<size_t>(workers * action_dim_));
  float* truncation = truncation_values_.data_ptr<float>();
  double seconds_env = 0.0, seconds_inference = 0.0;
  for (int64_t t = 0; t < steps; ++t) {
    auto start = std::chrono::steady_clock::now();
    const torch::Tensor x =
        torch::from_blob(states + t * workers * width, {workers, width}, torch::kFloat);
    const GaussianOutput out = network_->Forward(x);
    const torch::Tensor a = SampleGaussian(out.mean, out.log_std, generator_);
    actions_[t].copy_(a);
    log_probs_[t].copy_(GaussianLogProb(out.mean, out.log_std, a));
    values_[t].copy_(out.value);
    Clip(actions_[t].data_ptr<float>(), workers, clipped.data());
    seconds_inference += SecondsSince(start);
    start = std::chrono::steady_clock::now();
    envs.StepContinuous(clipped);
    seconds_env += SecondsSince(start);
    start = std::chrono::steady_clock::now();
    const auto r = envs.rewards();
    const auto term = envs.terminated();
    const auto trunc = envs.truncated();
    float* rewards = rewards_[t].data_ptr<float>();
    float* masks = masks_[t].data_ptr<float>();
    for (int w = 0; w < workers; ++w) {
      const auto i = static_cast<size_t>(w);
      rewards[w] = static_cast<float>(r[i]);
      if (gaussian_.normalize_rewards) reward_norm_.Normalize(rewards + w, 1, 1, true);
      const bool done = term[i] || trunc[i];
      masks[w] = done ? 0.0f : 1.0f;
      if (done) stats.episode_returns.push_back(envs.episode_returns()[i]);
      truncation[t * workers + w] = 0.0f;
      if (options_.bootstrap_on_truncation && trunc[i] && !term[i]) {
        std::vector<float> row(static_cast<size_t>(width));
        EncodeRows(envs.final_observations().subspan(i * envs.observation_bytes(),
                                                     envs.observation_bytes()),
                   1, label, false, row.data());
        truncation[t * workers + w] =
            network_->Forward(torch::from_blob(row.data(), {1, width}, torch::kFloat))
                .value[0]
                .item<float>();
      }
    }
    EncodeRows(envs.observations(), workers, label, true, states + (t + 1) * workers * width);
    seconds_inference += SecondsSince(start);
  }
  const auto start = std::chrono::steady_clock::now();
  const torch::Tensor last =
      torch::from_blob(states + steps * workers * width, {workers, width}, torch::kFloat);
  values_[steps].copy_(network_->Forward(last).value);
  seconds_inference += SecondsSince(start);
  const auto now = envs.observations();
  carried_obs_.assign(now.begin(), now.end());
  carried_label_ = label;
  stats.env_steps += steps * workers;
  stats.seconds_env += seconds_env;
  stats.seconds_inference += seconds_inference;
}

GaussianSamples GaussianPpo::ProcessRollout() const {
  NEUROMOD_CHECK(states_.defined(), "no rollout collected");
  const int64_t steps = rewards_.size(0), workers = rewards_.size(1);
  const ReturnsAndAdvantages ra = ComputeReturnsAndAdvantages(
      rewards_, masks_, values_, options_.gamma, options_.gae_tau, options_.use_gae,
      options_.bootstrap_on_truncation ? truncation_values_ : torch::Tensor());
  const int64_t m = steps * workers;
  return {states_.narrow(0, 0, steps).reshape({m, -1}).clone(),
          actions_.reshape({m, action_dim_}).clone(), log_probs_.reshape({m}).clone(),
          ra.returns.reshape({m}), ra.advantages.reshape({m})};
}

void GaussianPpo::ZeroGrad() {
  for (auto& p : params_) {
    if (!p.mutable_grad().defined()) continue;
    if (gaussian_.reference_adam_drift) {
      p.mutable_grad().detach_();
      p.mutable_grad().zero_();
    } else {
      p.mutable_grad().reset();
    }
  }
}

void GaussianPpo::Update(const GaussianSamples& samples, const Penalty& penalty,
                         PpoIterationStats& stats) {
  const auto start = std::chrono::steady_clock::now();
  GaussianSamples data = samples;
  data.advantages = NormalizeAdvantages(samples.advantages);
  std::vector<torch::Tensor> before;
  {
    torch::NoGradGuard no_grad;
    for (const auto& p : params_) before.push_back(p.detach().clone());
  }
  const auto restore_and_fail = [&](const std::string& what) {
    torch::NoGradGuard no_grad;
    for (size_t i = 0; i < params_.size(); ++i) params_[i].copy_(before[i]);
    ZeroGrad();
    throw RuntimeFailure(what + "; parameters restored to before the update");
  };
  const MinibatchPlan plan = PlanMinibatches(data.size(), options_, generator_);
  double sum_policy = 0, sum_value = 0, sum_entropy = 0, sum_penalty = 0, sum_norm = 0;
  int64_t updates = 0;
  for (const torch::Tensor& permutation : plan.permutations) {
    const GaussianSamples shuffled = data.IndexSelect(permutation);
    for (int64_t begin = 0; begin < plan.num_samples; begin += plan.batch_size) {
      const int64_t length = std::min(plan.batch_size, plan.num_samples - begin);
      ZeroGrad();
      const PpoLoss loss =
          ComputeGaussianPpoLoss(*network_, shuffled.Slice(begin, length), options_);
      torch::Tensor total = loss.total;
      double pen = 0.0;
      if (penalty) {
        const torch::Tensor p = penalty();
        pen = p.item<double>();
        total = total + p;
      }
      const double value = total.item<double>();
      if (!std::isfinite(value)) {
        restore_and_fail(
            internal::Concat("PPO loss is not finite (", value, ") at update ", updates));
      }
      total.backward();
      double sq = 0.0;
      for (const auto& p : params_) {
        if (p.grad().defined()) sq += p.grad().pow(2).sum().item<double>();
      }
      const double norm = std::sqrt(sq);
      if (!std::isfinite(norm)) {
        restore_and_fail(internal::Concat("PPO gradient norm is not finite at update ", updates));
      }
      // torch.nn.utils.clip_grad_norm_: scale by max_norm / (norm + 1e-6) when that is < 1.
      const double coef = options_.gradient_clip / (norm + 1e-6);
      if (coef < 1.0) {
        torch::NoGradGuard no_grad;
        for (auto& p : params_) {
          if (p.grad().defined()) p.mutable_grad().mul_(coef);
        }
      }
      optimizer_->step();
      sum_norm += norm;
      sum_policy += loss.policy.item<double>();
      sum_value += loss.value.item<double>();
      sum_entropy += loss.entropy.item<double>();
      sum_penalty += pen;
      ++updates;
    }
  }
  {
    torch::NoGradGuard no_grad;
    for (const auto& p : params_) {
      if (!p.isfinite().all().item<bool>()) {
        restore_and_fail("PPO update produced non-finite parameters (learning rate " +
                         std::to_string(options_.learning_rate) + ")");
      }
    }
  }
  const double n = static_cast<double>(std::max<int64_t>(1, updates));
  stats.policy_loss = sum_policy / n;
  stats.value_loss = sum_value / n;
  stats.entropy = sum_entropy / n;
  stats.penalty = sum_penalty / n;
  stats.grad_norm = sum_norm / n;
  stats.seconds_update += SecondsSince(start);
}

void GaussianPpo::Act(std::span<const std::byte> observations, int batch, int label, bool mean,
                      std::span<float> actions) {
  NEUROMOD_CHECK(static_cast<int64_t>(actions.size()) >= batch * action_dim_,
                 "action buffer too small");
  torch::NoGradGuard no_grad;
  std::vector<float> rows(static_cast<size_t>(batch * encoder_.encoded_dim()));
  EncodeRows(observations, batch, label, false, rows.data());
  const GaussianOutput out = network_->Forward(
      torch::from_blob(rows.data(), {batch, encoder_.encoded_dim()}, torch::kFloat));
  const torch::Tensor a =
      (mean ? out.mean : SampleGaussian(out.mean, out.log_std, act_generator_)).contiguous();
  Clip(a.data_ptr<float>(), batch, actions.data());
}

void GaussianPpo::Save(torch::serialize::OutputArchive& archive) const {
  torch::serialize::OutputArchive adam;
  optimizer_->save(adam);
  archive.write("adam", adam);
  archive.write("obs_norm", obs_norm_.State(), true);
  archive.write("reward_norm", reward_norm_.State(), true);
  archive.write("generator", generator_.get_state(), true);
  archive.write("act_generator", act_generator_.get_state(), true);
  torch::Tensor carried = torch::empty({static_cast<int64_t>(carried_obs_.size())}, torch::kUInt8);
  if (!carried_obs_.empty())
    std::memcpy(carried.data_ptr(), carried_obs_.data(), carried_obs_.size());
  archive.write("carried_obs", carried, true);
  archive.write("carried_label", torch::tensor({static_cast<int64_t>(carried_label_)}), true);
  // Which parameters hold a (zero) gradient: under reference_adam_drift Adam keeps stepping
  // exactly those, so a resumed run must have the same ones.
  torch::Tensor has_grad = torch::zeros({static_cast<int64_t>(params_.size())}, torch::kLong);
  for (size_t i = 0; i < params_.size(); ++i) {
    has_grad[static_cast<int64_t>(i)] = params_[i].grad().defined() ? 1 : 0;
  }
  archive.write("has_grad", has_grad, true);
  archive.write("carried_rows",
                states_.defined() ? states_[states_.size(0) - 1].clone() : torch::empty({0}), true);
}

void GaussianPpo::Load(torch::serialize::InputArchive& archive, const std::string& what) {
  torch::serialize::InputArchive adam;
  if (!archive.try_read("adam", adam)) throw RuntimeFailure(what + ": the optimiser is missing");
  optimizer_->load(adam);
  obs_norm_.SetState(nn::ReadTensorChecked(archive, "obs_norm", true, what));
  reward_norm_.SetState(nn::ReadTensorChecked(archive, "reward_norm", true, what));
  generator_.set_state(nn::ReadTensorChecked(archive, "generator", true, what));
  act_generator_.set_state(nn::ReadTensorChecked(archive, "act_generator", true, what));
  const torch::Tensor carried = nn::ReadTensorChecked(archive, "carried_obs", true, what);
  carried_obs_.resize(static_cast<size_t>(carried.numel()));
  if (carried.numel() > 0) {
    std::memcpy(carried_obs_.data(), carried.contiguous().data_ptr(), carried_obs_.size());
  }
  carried_label_ =
      static_cast<int>(nn::ReadTensorChecked(archive, "carried_label", true, what).item<int64_t>());
  const std::vector<int64_t> n_params = {static_cast<int64_t>(params_.size())};
  const torch::Tensor has_grad = nn::ReadTensorChecked(archive, "has_grad", true, what, &n_params);
  for (size_t i = 0; i < params_.size(); ++i) {
    if (has_grad[static_cast<int64_t>(i)].item<int64_t>() != 0) {
      params_[i].mutable_grad() = torch::zeros_like(params_[i]);
    } else {
      params_[i].mutable_grad().reset();
    }
  }
  torch::Tensor rows;
  if (archive.try_read("carried_rows", rows, true) && rows.dim() == 2 && rows.numel() > 0) {
    const int64_t steps = options_.rollout_length;
    const int64_t workers = rows.size(0), width = rows.size(1);
    states_ = torch::zeros({steps + 1, workers, width});
    actions_ = torch::zeros({steps, workers, action_dim_});
    log_probs_ = torch::zeros({steps, workers});
    values_ = torch::zeros({steps + 1, workers});
    rewards_ = torch::zeros({steps, workers});
    masks_ = torch::zeros({steps, workers});
    truncation_values_ = torch::zeros({steps, workers});
    states_[steps].copy_(rows);
  } else {
    carried_label_ = -1;
  }
}

}  // namespace neuromod::rl
