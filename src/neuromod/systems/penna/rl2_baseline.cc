#include "neuromod/systems/penna/rl2_baseline.h"

#include <ATen/CPUGeneratorImpl.h>

#include <algorithm>
#include <chrono>

#include "neuromod/core/error.h"
#include "neuromod/core/timing.h"

namespace neuromod::systems::penna {
namespace {

enum : uint64_t { kInitStream = 1, kActionStream = 2, kUpdateStream = 3, kStreamBase = 100 };

at::Generator Generator(uint64_t seed) { return at::make_generator<at::CPUGeneratorImpl>(seed); }

}  // namespace

Rl2Trainer::Rl2Trainer(const std::string& env_name, const Json& env_config,
                       const Rl2Options& options, uint64_t seed)
    : options_(options),
      action_generator_(Generator(DeriveSeed(seed, kActionStream))),
      rollout_(1, 1, 1, 1) {
  NEUROMOD_CHECK(options.streams > 0 && options.rollout_steps > 0, "RL²: bad options");
  for (int64_t i = 0; i < options.streams; ++i) {
    Stream s;
    s.env = evolution::MakeTaskEnvironment(env_name, env_config);
    s.rng.Seed(DeriveSeed(seed, kStreamBase + static_cast<uint64_t>(i)));
    streams_.push_back(std::move(s));
  }
  const evolution::TaskEnvironment& env = *streams_[0].env;
  options_.schedule.num_goals = env.num_goals();
  options_.schedule.trials = 1;
  evolution::ValidateScheduleOptions(options_.schedule);
  obs_dim_ = env.observation_space().numel();
  observation_table_.resize(static_cast<size_t>(env.num_observations() * obs_dim_));
  for (int id = 0; id < env.num_observations(); ++id) {
    const auto bytes = env.observation(id);
    for (int64_t k = 0; k < obs_dim_; ++k) {
      observation_table_[static_cast<size_t>(id * obs_dim_ + k)] =
          static_cast<float>(bytes[static_cast<size_t>(k)]) / 255.0f;
    }
  }
  input_size_ = obs_dim_ + (options.extra_input ? 2 + num_actions_ : 0);
  rl::GruActorCritic net(
      rl::GruActorCriticOptions(input_size_, num_actions_).hidden_size(options.hidden_size),
      Generator(DeriveSeed(seed, kInitStream)));
  ppo_ = std::make_unique<rl::RecurrentPpo>(net, options.ppo,
                                            Generator(DeriveSeed(seed, kUpdateStream)));
  rollout_ = rl::RecurrentRollout(options.rollout_steps, options.streams, input_size_,
                                  options.hidden_size);
  hidden_ = net->InitialHidden(options.streams);
  for (auto& s : streams_) BeginTrial(s);
}

void Rl2Trainer::BeginTrial(Stream& s) {
  s.trial = evolution::DrawSchedule(options_.schedule, s.rng)[0];
  s.episode = 0;
  s.env->SetGoal(s.trial.goals[0]);
  s.observation = s.env->Reset();
  s.previous_reward = 0.0;
  s.previous_done = false;
  s.previous_action = -1;
  s.starting = true;
  s.trial_reward = 0.0;
}

void Rl2Trainer::WriteInput(const Stream& s, float* row) const {
  std::copy_n(observation_table_.data() + static_cast<size_t>(s.observation * obs_dim_), obs_dim_,
              row);
  if (!options_.extra_input) return;
  float* extra = row + obs_dim_;
  extra[0] = static_cast<float>(s.previous_reward);
  extra[1] = s.previous_done ? 1.0f : 0.0f;
  for (int64_t a = 0; a < num_actions_; ++a) {
    extra[2 + a] = a == s.previous_action ? 1.0f : 0.0f;
  }
}

Rl2Iteration Rl2Trainer::Iterate() {
  torch::NoGradGuard no_grad;
  const auto start = std::chrono::steady_clock::now();
  Rl2Iteration out;
  const int64_t n = options_.streams;
  rl::GruActorCriticImpl& net = *ppo_->net();
  rollout_.initial_hidden.copy_(hidden_);
  float* inputs = rollout_.inputs.data_ptr<float>();
  float* starts = rollout_.starts.data_ptr<float>();
  float* continues = rollout_.continues.data_ptr<float>();
  float* rewards = rollout_.rewards.data_ptr<float>();
  float* values = rollout_.values.data_ptr<float>();
  float* log_probs = rollout_.log_probs.data_ptr<float>();
  int64_t* actions = rollout_.actions.data_ptr<int64_t>();
  torch::Tensor step_input = torch::empty({n, input_size_});
  torch::Tensor keep = torch::empty({n, 1});
  const auto act = [&](int64_t t, bool record) -> rl::RecurrentOutput {
    float* x = step_input.data_ptr<float>();
    float* k = keep.data_ptr<float>();
    for (int64_t i = 0; i < n; ++i) {
      const Stream& s = streams_[static_cast<size_t>(i)];
      WriteInput(s, x + i * input_size_);
      k[i] = s.starting ? 0.0f : 1.0f;
      if (record) {
        std::copy_n(x + i * input_size_, input_size_, inputs + (t * n + i) * input_size_);
        starts[t * n + i] = s.starting ? 1.0f : 0.0f;
      }
    }
    return net.Step(step_input, hidden_ * keep);
  };
  const int64_t steps = options_.rollout_steps;
  for (int64_t t = 0; t < steps; ++t) {
    const rl::RecurrentOutput o = act(t, true);
    hidden_ = o.hidden;
    const torch::Tensor log_pi = torch::log_softmax(o.logits, -1);
    const torch::Tensor sampled =
        torch::multinomial(log_pi.exp(), 1, /*replacement=*/false, action_generator_)
            .squeeze(-1)
            .contiguous();
    const torch::Tensor chosen_log_pi = log_pi.gather(1, sampled.unsqueeze(-1)).squeeze(-1);
    const int64_t* a = sampled.data_ptr<int64_t>();
    const float* v = o.values.data_ptr<float>();
    const float* lp = chosen_log_pi.data_ptr<float>();
    for (int64_t i = 0; i < n; ++i) {
      Stream& s = streams_[static_cast<size_t>(i)];
      const evolution::TaskStep r = s.env->Step(a[i]);
      actions[t * n + i] = a[i];
      values[t * n + i] = v[i];
      log_probs[t * n + i] = lp[i];
      rewards[t * n + i] = static_cast<float>(r.reward);
      continues[t * n + i] = 1.0f;
      s.trial_reward += r.reward;
      s.previous_reward = r.reward;
      s.previous_done = r.done;
      s.previous_action = a[i];
      s.starting = false;
      ++out.env_steps;
      if (!r.done) {
        s.observation = r.observation;
        continue;
      }
      ++s.episode;
      ++out.episodes;
      if (s.episode == options_.schedule.episodes) {
        continues[t * n + i] = 0.0f;
        out.trial_rewards.push_back(s.trial_reward);
        BeginTrial(s);
        continue;
      }
      for (size_t k = 0; k < s.trial.switches.size(); ++k) {
        if (s.episode == s.trial.switches[k]) s.env->SetGoal(s.trial.goals[k + 1]);
      }
      s.observation = s.env->Reset();
    }
  }
  // V after the last step (ignored where a trial ended there: continues = 0).
  const rl::RecurrentOutput last = act(steps, false);
  std::copy_n(last.values.data_ptr<float>(), n, values + steps * n);
  episodes_ += out.episodes;
  const auto collected = std::chrono::steady_clock::now();
  out.seconds_rollout = std::chrono::duration<double>(collected - start).count();
  {
    torch::AutoGradMode enable(true);
    out.update = ppo_->Update(rollout_);
  }
  out.seconds_update = SecondsSince(collected);
  return out;
}

}  // namespace neuromod::systems::penna
