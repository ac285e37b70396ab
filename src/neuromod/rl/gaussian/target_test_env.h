// A tiny continuous-control task for Gaussian PPO and continuous-agent tests (header-only, test
// use): every episode is one step from the observation (target, 1); the action a ∈ [−1, 1]^dims
// earns −Σ_k (a_k − target)². The best action is the target itself. Stateless.
#ifndef NEUROMOD_RL_GAUSSIAN_TARGET_TEST_ENV_H_
#define NEUROMOD_RL_GAUSSIAN_TARGET_TEST_ENV_H_

#include <cstring>
#include <memory>
#include <vector>

#include "neuromod/env/environment.h"
#include "neuromod/env/vector_env.h"

namespace neuromod::testing {

class TargetEnv : public env::Environment {
 public:
  explicit TargetEnv(float target, int64_t dims = 1)
      : target_(target),
        obs_space_(env::Space::Box({2}, env::DType::kFloat32, -10.0, 10.0)),
        action_space_(env::Space::Box({dims}, env::DType::kFloat32, -1.0, 1.0)) {}
  std::string_view name() const override { return "target"; }
  const env::Space& observation_space() const override { return obs_space_; }
  const env::Space& action_space() const override { return action_space_; }
  void Reset(uint64_t, std::span<std::byte> obs) override { Fill(obs); }
  void Reset(std::span<std::byte> obs) override { Fill(obs); }
  env::StepResult Step(const env::Action& action, std::span<std::byte> obs) override {
    ValidateAction(action);
    double r = 0.0;
    for (float a : action.values) r -= (a - target_) * (a - target_);
    Fill(obs);
    return {r, true, false};
  }

 private:
  void Fill(std::span<std::byte> obs) const {
    const float v[2] = {target_, 1.0f};
    std::memcpy(obs.data(), v, sizeof(v));
  }
  float target_;
  env::Space obs_space_;
  env::Space action_space_;
};

inline std::unique_ptr<env::VectorEnv> MakeTargets(float target, int workers = 4,
                                                   int64_t dims = 1) {
  std::vector<std::unique_ptr<env::Environment>> envs;
  for (int i = 0; i < workers; ++i) envs.push_back(std::make_unique<TargetEnv>(target, dims));
  auto v = std::make_unique<env::VectorEnv>(std::move(envs));
  v->Reset(0);
  return v;
}

}  // namespace neuromod::testing

#endif  // NEUROMOD_RL_GAUSSIAN_TARGET_TEST_ENV_H_
