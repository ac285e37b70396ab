// A tiny environment for PPO and agent tests (header-only, test use): every episode is one step
// from a constant uint8 observation; action `paying_action` earns 1, the others 0. Stateless, so
// any two copies behave identically at any time (checkpoint tests need no env state).
#ifndef NEUROMOD_RL_PPO_BANDIT_TEST_ENV_H_
#define NEUROMOD_RL_PPO_BANDIT_TEST_ENV_H_

#include <cstring>
#include <memory>
#include <vector>

#include "neuromod/env/environment.h"
#include "neuromod/env/vector_env.h"

namespace neuromod::testing {

class BanditEnv : public env::Environment {
 public:
  explicit BanditEnv(int64_t paying_action, int64_t num_actions = 3, int64_t obs_size = 4)
      : paying_(paying_action),
        obs_space_(env::Space::Box({obs_size}, env::DType::kUInt8, 0, 255)),
        action_space_(env::Space::Discrete(num_actions)) {}
  std::string_view name() const override { return "bandit"; }
  const env::Space& observation_space() const override { return obs_space_; }
  const env::Space& action_space() const override { return action_space_; }
  void Reset(uint64_t, std::span<std::byte> obs) override { Fill(obs); }
  void Reset(std::span<std::byte> obs) override { Fill(obs); }
  env::StepResult Step(const env::Action& action, std::span<std::byte> obs) override {
    ValidateAction(action);
    Fill(obs);
    return {action.index == paying_ ? 1.0 : 0.0, true, false};
  }

 private:
  static void Fill(std::span<std::byte> obs) {
    for (size_t i = 0; i < obs.size(); ++i) obs[i] = static_cast<std::byte>(40 * (i + 1));
  }
  int64_t paying_;
  env::Space obs_space_;
  env::Space action_space_;
};

inline std::unique_ptr<env::VectorEnv> MakeBandits(int64_t paying_action, int workers = 4,
                                                   int64_t num_actions = 3) {
  std::vector<std::unique_ptr<env::Environment>> envs;
  for (int i = 0; i < workers; ++i)
    envs.push_back(std::make_unique<BanditEnv>(paying_action, num_actions));
  auto v = std::make_unique<env::VectorEnv>(std::move(envs));
  v->Reset(0);
  return v;
}

}  // namespace neuromod::testing

#endif  // NEUROMOD_RL_PPO_BANDIT_TEST_ENV_H_
