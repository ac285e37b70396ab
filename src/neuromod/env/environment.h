// The environment interface: Gymnasium semantics in C++.
//
// `Reset(seed)` reseeds the instance's own RNG and starts an episode; `Reset()` starts a new
// episode continuing the RNG stream; `Step(action)` returns reward, `terminated` (the MDP ended)
// and `truncated` (a time limit cut the episode). Observations are written into a caller-owned
// buffer of `observation_space().bytes()` bytes, so stepping allocates nothing. An invalid action
// throws UsageError. `state_name()` is env-specific info (e.g. CT-graph's home/wait/decision/
// end/crash) for the step just taken. Instances are cheap and independent: a population or a
// vector of workers owns one per member.
#ifndef NEUROMOD_ENV_ENVIRONMENT_H_
#define NEUROMOD_ENV_ENVIRONMENT_H_

#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "neuromod/env/space.h"

namespace neuromod::env {

// A discrete action index, or a continuous action vector (continuous spaces).
struct Action {
  int64_t index = 0;
  std::span<const float> values;

  static Action Discrete(int64_t i) { return Action{i, {}}; }
  static Action Continuous(std::span<const float> v) { return Action{0, v}; }
};

struct StepResult {
  double reward = 0.0;
  bool terminated = false;
  bool truncated = false;
  bool done() const { return terminated || truncated; }
};

// One distinct observation an environment can emit, for rendering and dumps.
struct LabelledObservation {
  std::string label;            // e.g. "12 leaf"
  std::vector<uint8_t> pixels;  // the observation's bytes (uint8 spaces) ...
  std::vector<float> values;    // ... or values (float spaces)
};

// A picture for humans (`neuromod env <name> --render`): 8-bit RGB, row-major, with a caption.
struct RgbImage {
  std::string label;
  int width = 0;
  int height = 0;
  std::vector<uint8_t> rgb;  // width * height * 3
};

class Environment {
 public:
  virtual ~Environment() = default;

  virtual std::string_view name() const = 0;
  virtual const Space& observation_space() const = 0;
  virtual const Space& action_space() const = 0;
  // Gymnasium's TimeLimit, if the environment has one.
  virtual std::optional<int64_t> max_episode_steps() const { return std::nullopt; }

  virtual void Reset(uint64_t seed, std::span<std::byte> obs) = 0;
  virtual void Reset(std::span<std::byte> obs) = 0;
  virtual StepResult Step(const Action& action, std::span<std::byte> obs) = 0;

  // Name of the state the last Reset/Step led to (env-specific; may be empty).
  virtual std::string_view state_name() const { return {}; }
  // Env-specific keys for `neuromod env <name> --info` (name, spaces are added by the caller).
  virtual nlohmann::json Describe() const { return nlohmann::json::object(); }
  // Every distinct observation the environment can show (may be empty if not enumerable).
  virtual std::vector<LabelledObservation> DistinctObservations() const { return {}; }
  // Pictures of the environment for --render. The default shows each distinct observation: 2-D
  // uint8 observations as grayscale images, 1-D ones as a one-row strip.
  virtual std::vector<RgbImage> RenderImages() const;

  // Full mutable state (episode position, RNG), so a run can checkpoint mid-episode and resume
  // bit-identically. Environments that cannot be checkpointed keep the defaults, which throw.
  virtual nlohmann::json GetState() const;
  virtual void SetState(const nlohmann::json& state);

 protected:
  // Throws UsageError unless `action` is valid for `action_space()`.
  void ValidateAction(const Action& action) const;
};

// Convenience for typed observation buffers.
template <class T>
std::span<std::byte> AsBytes(std::vector<T>& buffer) {
  return std::as_writable_bytes(std::span<T>(buffer));
}

}  // namespace neuromod::env

#endif  // NEUROMOD_ENV_ENVIRONMENT_H_
