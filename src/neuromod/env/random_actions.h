// Uniformly random valid actions for any action space, from a seeded stream: an index below n
// for Discrete, a vector uniform inside the bounds for Box (standard normal along unbounded
// axes, clamped to a half-bounded side). What benchmarks, the conformance suite and
// `action_space.sample()`-style callers use.
#ifndef NEUROMOD_ENV_RANDOM_ACTIONS_H_
#define NEUROMOD_ENV_RANDOM_ACTIONS_H_

#include <cstdint>
#include <vector>

#include "neuromod/core/rng.h"
#include "neuromod/env/environment.h"
#include "neuromod/env/policy.h"
#include "neuromod/env/space.h"

namespace neuromod::env {

class RandomActions {
 public:
  RandomActions(const Space& space, uint64_t seed);

  // One action, valid until the next call.
  Action Next();
  // `n` actions into caller-owned buffers (resized), as a batch for VectorEnv::Step.
  ActionBatch Fill(int n, std::vector<int64_t>& discrete, std::vector<float>& continuous);

 private:
  void Draw(float* out);

  Space space_;
  Rng rng_;
  std::vector<float> values_;
};

}  // namespace neuromod::env

#endif  // NEUROMOD_ENV_RANDOM_ACTIONS_H_
