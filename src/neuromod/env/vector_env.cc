#include "neuromod/env/vector_env.h"

#include <cstring>

#include "neuromod/core/error.h"
#include "neuromod/core/rng.h"

namespace neuromod::env {

VectorEnv::VectorEnv(std::vector<std::unique_ptr<Environment>> envs) : envs_(std::move(envs)) {
  if (envs_.empty()) throw UsageError("VectorEnv needs at least one environment");
  obs_bytes_ = envs_[0]->observation_space().bytes();
  for (const auto& e : envs_) {
    NEUROMOD_CHECK(e->observation_space().bytes() == obs_bytes_,
                   "all copies of a VectorEnv must share one observation space");
  }
  const size_t n = envs_.size();
  obs_.assign(n * obs_bytes_, std::byte{0});
  final_obs_.assign(n * obs_bytes_, std::byte{0});
  rewards_.assign(n, 0.0);
  terminated_.assign(n, 0);
  truncated_.assign(n, 0);
  running_returns_.assign(n, 0.0);
  running_lengths_.assign(n, 0);
  episode_returns_.assign(n, 0.0);
  episode_lengths_.assign(n, 0);
}

void VectorEnv::Reset(uint64_t seed) {
  for (size_t i = 0; i < envs_.size(); ++i) {
    envs_[i]->Reset(DeriveSeed(seed, i), Slot(obs_, i));
    rewards_[i] = 0.0;
    terminated_[i] = truncated_[i] = 0;
    running_returns_[i] = 0.0;
    running_lengths_[i] = 0;
  }
}

void VectorEnv::AfterStep(size_t i, const StepResult& r) {
  rewards_[i] = r.reward;
  terminated_[i] = r.terminated;
  truncated_[i] = r.truncated;
  running_returns_[i] += r.reward;
  running_lengths_[i] += 1;
  if (r.done()) {
    episode_returns_[i] = running_returns_[i];
    episode_lengths_[i] = running_lengths_[i];
    running_returns_[i] = 0.0;
    running_lengths_[i] = 0;
    std::memcpy(final_obs_.data() + i * obs_bytes_, obs_.data() + i * obs_bytes_, obs_bytes_);
    envs_[i]->Reset(Slot(obs_, i));
  }
}

void VectorEnv::Step(std::span<const int64_t> actions) {
  if (actions.size() != envs_.size()) {
    throw UsageError(internal::Concat("VectorEnv::Step: got ", actions.size(), " actions for ",
                                      envs_.size(), " environments"));
  }
  for (size_t i = 0; i < envs_.size(); ++i) {
    AfterStep(i, envs_[i]->Step(Action::Discrete(actions[i]), Slot(obs_, i)));
  }
}

void VectorEnv::StepContinuous(std::span<const float> actions) {
  const size_t dim = static_cast<size_t>(single_action_space().numel());
  if (actions.size() != envs_.size() * dim) {
    throw UsageError(internal::Concat("VectorEnv::StepContinuous: got ", actions.size(),
                                      " values; expected ", envs_.size() * dim));
  }
  for (size_t i = 0; i < envs_.size(); ++i) {
    AfterStep(i, envs_[i]->Step(Action::Continuous(actions.subspan(i * dim, dim)), Slot(obs_, i)));
  }
}

void VectorEnv::Step(const ActionBatch& actions) {
  if (single_action_space().is_discrete()) {
    Step(std::span<const int64_t>(actions.discrete));
  } else {
    StepContinuous(actions.continuous);
  }
}

nlohmann::json VectorEnv::GetState() const {
  nlohmann::json copies = nlohmann::json::array();
  for (const auto& e : envs_) copies.push_back(e->GetState());
  std::vector<uint8_t> obs(obs_bytes_ * envs_.size());
  std::memcpy(obs.data(), obs_.data(), obs.size());
  return {{"copies", copies},
          {"observations", obs},
          {"running_returns", running_returns_},
          {"running_lengths", running_lengths_}};
}

void VectorEnv::SetState(const nlohmann::json& state) {
  const auto& copies = state.at("copies");
  if (copies.size() != envs_.size()) {
    throw RuntimeFailure(internal::Concat("VectorEnv checkpoint has ", copies.size(),
                                          " copies; this VectorEnv has ", envs_.size()));
  }
  for (size_t i = 0; i < envs_.size(); ++i) envs_[i]->SetState(copies[i]);
  const auto obs = state.at("observations").get<std::vector<uint8_t>>();
  NEUROMOD_CHECK(obs.size() == obs_.size(), "VectorEnv checkpoint observation size mismatch");
  std::memcpy(obs_.data(), obs.data(), obs.size());
  running_returns_ = state.at("running_returns").get<std::vector<double>>();
  running_lengths_ = state.at("running_lengths").get<std::vector<int64_t>>();
}

}  // namespace neuromod::env
