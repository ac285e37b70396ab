// What the evolutionary evaluation needs from an environment (thesis §3.3): switchable goals
// (one task = one goal) and a small set of deterministic observations, each named by an id, so
// that the feature extractor encodes every distinct observation once per generation and the
// network reads precomputed inputs in its hot loop. Adapters for the CT-graph (penna configs)
// and the double T-maze are below; both run the registered environments themselves.
#ifndef NEUROMOD_EVOLUTION_TASK_ENV_H_
#define NEUROMOD_EVOLUTION_TASK_ENV_H_

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "neuromod/core/config.h"
#include "neuromod/env/environment.h"

namespace neuromod::evolution {

struct TaskStep {
  double reward = 0.0;
  bool done = false;
  int observation = 0;  // id of the new observation (meaningless when done)
};

class TaskEnvironment {
 public:
  virtual ~TaskEnvironment() = default;
  virtual int num_goals() const = 0;
  virtual void SetGoal(int goal) = 0;
  // Starts an episode; returns the observation id.
  virtual int Reset() = 0;
  virtual TaskStep Step(int64_t action) = 0;
  // Ids are 0..num_observations()−1; observation(id) holds its bytes (observation_space()).
  virtual int num_observations() const = 0;
  virtual std::span<const uint8_t> observation(int id) const = 0;
  virtual const env::Space& observation_space() const = 0;
  // The bytes of the observation the last Reset/Step emitted (for checks and analysis).
  virtual std::span<const std::byte> last_observation() const = 0;
  // Short label of the current state (e.g. CT-graph "wait", T-maze "junction").
  virtual std::string_view state_name() const = 0;
};

// Builds the adapter for registered environment `env_name` ("ctgraph" or "tmaze") with
// `config`; throws UsageError for other environments or configs whose observations are not
// deterministic.
std::unique_ptr<TaskEnvironment> MakeTaskEnvironment(const std::string& env_name,
                                                     const Json& config);

}  // namespace neuromod::evolution

#endif  // NEUROMOD_EVOLUTION_TASK_ENV_H_
