// The lifelong-learning agent interface the curriculum protocol drives (thesis §5.3.1, §5.4).
//
// A method (PPO, online EWC, Mask RI/LC/BLC, single-task expert) is an agent that learns tasks
// one after another, told the task boundaries and labels by an oracle: BeginTask → repeated
// TrainIteration on that task's vectorised environment → EndTask. Between iterations the
// protocol evaluates every task of the curriculum greedily with `SelectTask` + `Act` (an agent is
// an env::Policy acting for the selected task). Agents are built by name from the method
// registry, whose entries carry the method's metadata (single-task expert, forward transfer).
// This header is torch-free so the protocol, CLI and tests do not pay for LibTorch headers.
#ifndef NEUROMOD_LIFELONG_AGENT_H_
#define NEUROMOD_LIFELONG_AGENT_H_

#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "neuromod/core/config.h"
#include "neuromod/core/registry.h"
#include "neuromod/env/policy.h"
#include "neuromod/env/space.h"
#include "neuromod/env/vector_env.h"

namespace neuromod::lifelong {

// What an agent is built for.
struct AgentContext {
  env::Space observation_space;  // one environment's observation space (all tasks share it)
  env::Space action_space;       // ... and its action space
  int num_tasks = 0;             // tasks in the curriculum (masks/heads to allocate)
  int label_dim = 0;             // one-hot task label size appended to observations (0: none)
  uint64_t seed = 0;
  int threads = 1;  // this run's compute threads (its own; runs side by side have one each)
  // Discrete action count (0 for a Box action space).
  int64_t num_actions() const { return action_space.n; }
};

// Identifies a task: its position in the curriculum (internal index, order of first appearance)
// and its one-hot label index.
struct TaskId {
  int index = 0;
  int label = 0;
};

// Figures from one training iteration (one rollout + one update).
struct IterationStats {
  int64_t env_steps = 0;                // environment steps taken in this iteration
  std::vector<double> episode_returns;  // returns of training episodes that ended
  // The algorithm's own statistics (losses, norms, ...), in the order of the agent's
  // StatisticNames(); they become train.csv's last columns.
  std::vector<double> values;
  // Seconds spent in environment stepping, rollout inference and updates (for benchmarks).
  double seconds_env = 0.0;
  double seconds_inference = 0.0;
  double seconds_update = 0.0;
};

class Agent : public env::Policy {
 public:
  ~Agent() override = default;

  // Names of IterationStats::values (e.g. policy_loss, value_loss, entropy, penalty, grad_norm).
  virtual std::vector<std::string> StatisticNames() const = 0;

  virtual void BeginTask(const TaskId& task) = 0;
  // Collects one rollout from `envs` (already reset for the task) and updates. Throws
  // RuntimeFailure if a loss becomes NaN/Inf (parameters are left as before the update).
  // Always trains the task given to BeginTask, whatever SelectTask calls (evaluations) came in
  // between.
  virtual IterationStats TrainIteration(env::VectorEnv& envs) = 0;
  virtual void EndTask() = 0;

  // Selects the task whose parameters (mask, head, label) evaluation uses. A task not yet seen is
  // evaluated as the reference does (documented by each method).
  virtual void SelectTask(const TaskId& task) = 0;
  // env::Policy::Act acts for the selected task. Greedy discrete actions, for convenience:
  void ActGreedy(std::span<const std::byte> observations, int batch, std::span<int64_t> actions) {
    Act(observations, batch, env::ActMode::kGreedy, {actions, {}});
  }
  // Action probabilities for one observation under the selected task (analysis, Fig. 5.8).
  virtual std::vector<float> ActionProbabilities(std::span<const std::byte> observation) = 0;

  // Checkpointing: everything needed to continue training bit-identically (parameters, optimiser
  // state, RNG state, task bookkeeping) into/from directory `dir`.
  virtual void Save(const std::string& dir) const = 0;
  virtual void Load(const std::string& dir) = 0;

  // Method-specific analysis outputs (e.g. β coefficients, mask statistics) as JSON.
  virtual Json Analysis() const { return Json::object(); }
};

struct MethodType {
  std::string name;  // e.g. "mask-blc"
  std::string summary;
  // Default method config and its key paths (for --set validation and experiment.yaml).
  std::function<Json()> default_config;
  std::function<std::unique_ptr<Agent>(const Json& config, const AgentContext& context)> factory;
  // A single-task expert: the protocol trains a fresh agent on each task alone (forward
  // transfer's reference). The `ste` method is one.
  bool single_task_expert = false;
  // Whether the report shows forward transfer for the method (Mask RI learns each task from its
  // own random init, so the thesis reports none for it; experts are the reference).
  bool reports_forward_transfer = true;
  // Validates a method config completely (unknown keys, types, ranges, cross-field checks) and
  // throws ConfigError naming the key as `prefix` + its path — so that a run directory is never
  // created for a config the factory would reject. Optional.
  std::function<void(const Json& config, const std::string& prefix)> validate = nullptr;
  // Environment steps per worker that one training iteration takes with `config` (PPO's
  // rollout_length): the protocol checks that every task is a whole number of iterations.
  // Optional.
  std::function<int64_t(const Json& config)> rollout_length = nullptr;
};

using MethodRegistry = Registry<MethodType>;

struct MethodRegistrar {
  explicit MethodRegistrar(MethodType type) { MethodRegistry::Global().Register(std::move(type)); }
};

}  // namespace neuromod::lifelong

#define NEUROMOD_REGISTER_METHOD(type_expr)                                               \
  namespace {                                                                             \
  const ::neuromod::lifelong::MethodRegistrar NEUROMOD_CONCAT(neuromod_method_registrar_, \
                                                              __COUNTER__)(type_expr);    \
  }

#endif  // NEUROMOD_LIFELONG_AGENT_H_
