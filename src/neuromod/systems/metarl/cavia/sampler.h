// Batched trajectory sampling for meta-RL (thesis §4.3.2: "a batch of trajectories τ_i is
// obtained using the policy" for each task): every trajectory of every task of a meta-batch runs
// on its own copy of a VectorEnv — copy task·B + b is trajectory b of task `task` — and one
// batched policy call per step serves all the still-running trajectories, so inference is batched
// across the trajectories of a task and across tasks.
//
// As the reference's `BatchSampler` + `BatchEpisodes` (cavia 91f093a `rl/sampler.py`,
// `rl/episode.py`): each trajectory is one episode from reset; steps store the observation the
// action was taken in, the action as sampled (unclipped — the environment clips), and the reward;
// a batch is padded to its longest trajectory T_max, time-major [T_max, B], with a 0/1 mask, and
// zeros in padding. Observations are stored decoded as the policy sees them (uint8 × 1/255, the
// reference's CT-graph wrapper; float32 as is). Buffers are reused across calls.
#ifndef NEUROMOD_SYSTEMS_METARL_CAVIA_SAMPLER_H_
#define NEUROMOD_SYSTEMS_METARL_CAVIA_SAMPLER_H_

#include <cstdint>
#include <span>
#include <vector>

#include "neuromod/env/policy.h"
#include "neuromod/env/vector_env.h"
#include "neuromod/rl/ppo/ppo.h"

namespace neuromod::metarl {

// One task's batch of B trajectories, padded time-major.
struct TaskRollouts {
  int64_t steps = 0;  // T_max
  int64_t batch = 0;  // B
  int64_t obs_dim = 0;
  int64_t action_values = 0;        // floats per action (1: a discrete index)
  std::vector<float> observations;  // [T, B, obs_dim]
  std::vector<float> actions;       // [T, B, action_values]
  std::vector<float> rewards;       // [T, B]
  std::vector<float> mask;          // [T, B]
  std::vector<int64_t> lengths;     // [B]
  std::vector<uint8_t> terminated;  // [B]: ended by the MDP, not a time limit
  std::vector<double> returns;      // [B]: undiscounted Σ r (float32 rewards summed in double)

  int64_t valid_steps() const;
};

// A policy whose rows belong to tasks (per-task context or parameters).
class TaskBatchPolicy : public env::Policy {
 public:
  // The task of every row of the next Act call (non-decreasing).
  virtual void SetRowTasks(std::span<const int32_t> row_task) = 0;
};

class TrajectorySampler {
 public:
  // `envs` needs at least tasks × batch copies. `max_steps`: a trajectory still running after it
  // is a RuntimeFailure (0: the environment's time limit, or 100,000 without one).
  TrajectorySampler(env::VectorEnv& envs, int64_t batch, int64_t max_steps = 0);

  int64_t batch() const { return batch_; }
  // Runs `batch` episodes per task for tasks 0..num_tasks−1 (copies reset with `seed`), acting
  // in `mode`; out[task] receives the task's rollouts (resized to num_tasks).
  void Sample(TaskBatchPolicy& policy, int64_t num_tasks, uint64_t seed, env::ActMode mode,
              std::vector<TaskRollouts>& out);

 private:
  env::VectorEnv& envs_;
  int64_t batch_;
  int64_t max_steps_;
  rl::ObservationEncoder encoder_;
  int64_t action_values_;
  // Reused per call.
  std::vector<uint8_t> active_;
  std::vector<int32_t> active_copies_, row_task_;
  std::vector<std::byte> compact_obs_;
  std::vector<float> decoded_;
  std::vector<int64_t> compact_discrete_, env_discrete_;
  std::vector<float> compact_continuous_, env_continuous_;
};

}  // namespace neuromod::metarl

#endif  // NEUROMOD_SYSTEMS_METARL_CAVIA_SAMPLER_H_
