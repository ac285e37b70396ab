// The policy interface: what acts in an environment, whatever learned it (thesis: the agent's
// controller — Ch.5 PPO actor-critics under masks, Ch.4 meta-learned SPN/NPN policies, Ch.3
// evolved Hebbian networks). Torch-free, so the protocol, the CLI, the evaluators and the
// evolved controllers share it without LibTorch.
//
// A policy acts on a batch of `batch` observations laid out contiguously (each
// `observation_space().bytes()` bytes, as VectorEnv holds them) and writes one action per row
// into an ActionBatch: an index per row for a Discrete action space, `numel()` floats per row for
// a Box. Greedy mode takes the most likely action (argmax, or the Gaussian mean); sample mode
// draws from the policy's distribution with the policy's own seeded generator. Stateful policies
// (recurrent, plastic, context-adapted) keep per-row state and clear it in ResetState.
#ifndef NEUROMOD_ENV_POLICY_H_
#define NEUROMOD_ENV_POLICY_H_

#include <cstddef>
#include <cstdint>
#include <span>

#include "neuromod/env/space.h"

namespace neuromod::env {

enum class ActMode { kSample, kGreedy };

// Where a policy writes a batch of actions: `discrete` (batch entries) for Discrete spaces,
// `continuous` (batch × action numel, row-major) for Box spaces.
struct ActionBatch {
  std::span<int64_t> discrete;
  std::span<float> continuous;
};

class Policy {
 public:
  virtual ~Policy() = default;

  virtual const Space& observation_space() const = 0;
  virtual const Space& action_space() const = 0;

  virtual void Act(std::span<const std::byte> observations, int batch, ActMode mode,
                   ActionBatch actions) = 0;

  // Clears the per-row state of a stateful policy (start of a trial or episode); row -1 clears
  // every row. Stateless policies ignore it.
  virtual void ResetState(int row) { (void)row; }
};

}  // namespace neuromod::env

#endif  // NEUROMOD_ENV_POLICY_H_
