// One meta-training iteration of CAVIA or MAML (thesis §4.3.2 Algorithm 1, §4.5.1; cavia 91f093a
// `main.py` + `MetaLearner.sample` / `step`): draw a meta-batch of tasks; for every task sample B
// trajectories with the current policy and a zero context, fit the baseline, take the inner step
// (context or all parameters), sample B trajectories with the adapted policy; then one TRPO step
// of the meta-objective through the inner step (meta_objective.h). All tasks' trajectories are
// sampled as one batch on N·B environment copies.
//
// Determinism: the tasks, the actions and the environment resets of iteration k are drawn from
// generators seeded with DeriveSeed(seed, stream) for per-iteration streams, so a run resumed at
// iteration k repeats what an uninterrupted run would do (no generator state to checkpoint).
#ifndef NEUROMOD_SYSTEMS_METARL_CAVIA_META_TRAINER_H_
#define NEUROMOD_SYSTEMS_METARL_CAVIA_META_TRAINER_H_

#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <vector>

#include "neuromod/env/vector_env.h"
#include "neuromod/rl/linear_feature_baseline.h"
#include "neuromod/rl/trpo.h"
#include "neuromod/systems/metarl/cavia/engine_policy.h"
#include "neuromod/systems/metarl/cavia/meta_objective.h"
#include "neuromod/systems/metarl/tasks.h"

namespace neuromod::metarl {

using EnvironmentFactory = std::function<std::unique_ptr<env::Environment>()>;

struct MetaTrainerOptions {
  MetaObjectiveOptions objective;
  rl::TrpoOptions trpo;
  double gamma = 0.95;
  double tau = 1.0;
  int64_t meta_batch = 20;  // tasks per iteration
  int64_t batch = 20;       // trajectories per task (fast_batch_size)
  rl::LinearFeatureBaselineOptions baseline;
  // Aggregation of byte-equal (observation, action) rows (task_pass.h); same mathematics.
  RowDedup dedup = RowDedup::kAuto;
};

struct IterationStats {
  int64_t iteration = 0;
  double pre_return = 0.0;   // mean undiscounted return before the inner step (tasks × traj.)
  double post_return = 0.0;  // after it
  double inner_loss = 0.0;   // mean over tasks
  int64_t env_steps = 0;
  // Engine rows after aggregation vs the valid steps they stand for, summed over tasks.
  int64_t pre_rows = 0, pre_steps = 0, post_rows = 0, post_steps = 0;
  rl::TrpoStepResult trpo;
  double sampling_seconds = 0.0;
  double baseline_seconds = 0.0;
  double inner_seconds = 0.0;
};

// Per-iteration generator streams.
enum : uint64_t { kTaskStream = 1, kActionStream = 2, kResetStream = 3, kMetaTestStream = 4 };
uint64_t IterationSeed(uint64_t seed, uint64_t stream, int64_t iteration);

class MetaTrainer {
 public:
  MetaTrainer(const MlpLayout& layout, std::vector<float> theta, const EnvironmentFactory& make_env,
              const MetaTrainerOptions& options, uint64_t seed);

  IterationStats Iterate(int64_t iteration);
  // The two halves of Iterate (exposed for tests and benchmarks).
  void SampleAndAdapt(int64_t iteration, IterationStats& stats);
  void MetaUpdate(IterationStats& stats);

  std::span<float> theta() { return theta_; }
  std::span<const float> theta() const { return theta_; }
  std::vector<TaskPass>& tasks() { return tasks_; }
  const TaskFamily& task_family() const { return *family_; }
  const MlpLayout& layout() const { return layout_; }
  MlpEngine& engine() { return engine_; }
  const PolicyHead& head() const { return head_; }
  const MetaTrainerOptions& options() const { return options_; }

 private:
  MlpLayout layout_;
  std::vector<float> theta_;
  MetaTrainerOptions options_;
  uint64_t seed_;
  env::VectorEnv envs_;
  std::unique_ptr<TaskFamily> family_;
  TrajectorySampler sampler_;
  EnginePolicy policy_;
  MlpEngine engine_;
  PolicyHead head_;
  std::vector<TaskPass> tasks_;
  std::vector<TaskRollouts> rollouts_;
  std::vector<float> contexts_;
  InnerWorkspace inner_;
  std::unique_ptr<MetaObjective> objective_;  // kept across iterations for its buffers
};

// N environment copies from a factory.
env::VectorEnv MakeVectorEnv(const EnvironmentFactory& make_env, int64_t copies);

}  // namespace neuromod::metarl

#endif  // NEUROMOD_SYSTEMS_METARL_CAVIA_META_TRAINER_H_
