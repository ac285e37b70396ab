// The meta-RL policy as an env::Policy over the hand-differentiated engine, for batched sampling
// (sampler.h): rows are grouped by task; each task has its context (CAVIA) and parameters (shared
// θ, or MAML's per-task adapted θ'). With shared θ one forward pass covers every row, the
// contexts entering as per-task biases of layer 1, and each distinct (context, observation) is
// computed once. Actions are drawn from the policy's own seeded
// generator in row order (categorical: inverse CDF; Gaussian: μ + σ·N(0, 1), unclipped) or taken
// greedily.
#ifndef NEUROMOD_SYSTEMS_METARL_CAVIA_ENGINE_POLICY_H_
#define NEUROMOD_SYSTEMS_METARL_CAVIA_ENGINE_POLICY_H_

#include <cstdint>
#include <span>
#include <unordered_map>
#include <vector>

#include "neuromod/core/rng.h"
#include "neuromod/systems/metarl/cavia/sampler.h"
#include "neuromod/systems/metarl/engine/mlp_engine.h"
#include "neuromod/systems/metarl/engine/policy_head.h"

namespace neuromod::metarl {

class EnginePolicy : public TaskBatchPolicy {
 public:
  EnginePolicy(const MlpLayout& layout, const env::Space& observation_space,
               const env::Space& action_space, uint64_t seed);

  const env::Space& observation_space() const override { return observation_space_; }
  const env::Space& action_space() const override { return action_space_; }

  // Every task uses θ (must stay valid while acting).
  void SetSharedParameters(const float* theta);
  // Task i uses per_task[i] (MAML's adapted parameters).
  void SetTaskParameters(std::vector<const float*> per_task);
  // contexts: [tasks, context_dim] (ignored without a context).
  void SetContexts(std::span<const float> contexts);
  void Reseed(uint64_t seed) { rng_.Seed(seed); }

  void SetRowTasks(std::span<const int32_t> row_task) override;
  void Act(std::span<const std::byte> observations, int batch, env::ActMode mode,
           env::ActionBatch actions) override;

 private:
  MlpLayout layout_;
  env::Space observation_space_, action_space_;
  MlpEngine engine_;
  PolicyHead head_;
  rl::ObservationEncoder encoder_;
  Rng rng_;
  const float* shared_ = nullptr;
  std::vector<const float*> per_task_;
  std::vector<float> contexts_;
  std::vector<int32_t> row_task_;
  // With shared θ: forwards each distinct (context, observation) once and copies the outputs to
  // the rows that repeat it (same mathematics; before adaptation all tasks share the zero context,
  // and CT-graph's observations come from a small set). False (nothing done) when fewer than a
  // tenth of the rows repeat.
  bool ForwardDistinct(int64_t rows);

  // Scratch.
  MlpActivations act_;
  std::unordered_multimap<uint64_t, int64_t> seen_;
  std::vector<int32_t> class_of_group_, row_class_;
  std::vector<size_t> class_group_;
  std::vector<std::vector<int64_t>> class_rows_;
  std::vector<int64_t> row_slot_, class_offset_, unique_end_;
  std::vector<float> unique_obs_, unique_contexts_;
  std::vector<float> obs_, out_, actions_, group_contexts_;
  std::vector<int64_t> group_end_;
};

}  // namespace neuromod::metarl

#endif  // NEUROMOD_SYSTEMS_METARL_CAVIA_ENGINE_POLICY_H_
