// RL² (Duan et al. 2016) on PENN-A's trial protocol, the memory-based baseline of thesis §3.5.1
// (Figs. 3.4, 3.5): a GRU policy (rl/recurrent/gru_actor_critic.h) acts through whole trials —
// `episodes` episodes of the CT-graph with the goal switched once inside (evolution/schedule.h,
// the same draw as PENN-A's fitness: 35..65 of 100) — its hidden state carried across the
// episodes of a trial and zeroed between trials; it is trained by recurrent PPO
// (rl/recurrent/recurrent_ppo.h) on the trial return (no discount cut at episode ends). The
// original RL² used TRPO; PPO is the choice (docs/penna.md).
//
// Input: the observation (uint8 pixels / 255) only — Fig. 3.4 — or, with `extra_input`, the
// observation ++ the previous step's reward ++ its done flag ++ the one-hot previous action
// (zeros at a trial's first step) — Fig. 3.5, "the vanilla RL² setup".
//
// `streams` trials run side by side (one TaskEnvironment each); a rollout is `rollout_steps`
// steps of every stream, and a stream starts its next trial (fresh schedule draw from its own
// generator) as soon as one ends, so trials straddle rollouts (the recorded hidden state carries
// them over). Everything is drawn from generators derived from the seed: same seed → same run.
#ifndef NEUROMOD_SYSTEMS_PENNA_RL2_BASELINE_H_
#define NEUROMOD_SYSTEMS_PENNA_RL2_BASELINE_H_

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "neuromod/core/config.h"
#include "neuromod/core/rng.h"
#include "neuromod/evolution/schedule.h"
#include "neuromod/evolution/task_env.h"
#include "neuromod/rl/recurrent/recurrent_ppo.h"

namespace neuromod::systems::penna {

struct Rl2Options {
  bool extra_input = false;
  int64_t streams = 16;
  int64_t rollout_steps = 128;
  int64_t hidden_size = 128;
  rl::RecurrentPpoOptions ppo;
  // Trial protocol: `trials` is unused (one trial is drawn at a time per stream).
  evolution::ScheduleOptions schedule;
};

struct Rl2Iteration {
  int64_t env_steps = 0;              // this iteration
  int64_t episodes = 0;               // episodes finished this iteration
  std::vector<double> trial_rewards;  // summed rewards of the trials finished this iteration
  rl::RecurrentPpoStats update;
  double seconds_rollout = 0.0;  // acting and environment steps
  double seconds_update = 0.0;   // the PPO update
};

class Rl2Trainer {
 public:
  // `env_config` is the resolved CT-graph (or T-maze) config of `env_name`.
  Rl2Trainer(const std::string& env_name, const Json& env_config, const Rl2Options& options,
             uint64_t seed);

  // One rollout of every stream, then one PPO update.
  Rl2Iteration Iterate();
  int64_t episodes() const { return episodes_; }
  int64_t input_size() const { return input_size_; }
  rl::GruActorCritic& net() { return ppo_->net(); }
  // The last iteration's rollout (inputs, actions, rewards, sequence marks).
  const rl::RecurrentRollout& rollout() const { return rollout_; }

 private:
  struct Stream {
    std::unique_ptr<evolution::TaskEnvironment> env;
    Rng rng;
    evolution::Trial trial;
    int episode = 0;  // episode index within the trial
    int observation = 0;
    double previous_reward = 0.0;
    bool previous_done = false;
    int64_t previous_action = -1;  // none at a trial's first step
    bool starting = true;          // the next step begins a trial
    double trial_reward = 0.0;
  };
  void BeginTrial(Stream& s);
  void WriteInput(const Stream& s, float* row) const;

  Rl2Options options_;
  int64_t num_actions_ = 3;
  int64_t obs_dim_ = 0;
  int64_t input_size_ = 0;
  std::vector<float> observation_table_;  // [ids, obs_dim], pixels / 255
  std::vector<Stream> streams_;
  std::unique_ptr<rl::RecurrentPpo> ppo_;
  at::Generator action_generator_;
  rl::RecurrentRollout rollout_;
  torch::Tensor hidden_;  // [N, H], the state after the last step taken
  int64_t episodes_ = 0;
};

}  // namespace neuromod::systems::penna

#endif  // NEUROMOD_SYSTEMS_PENNA_RL2_BASELINE_H_
