// Meta-testing (thesis §4.5.1, §4.6.1: "fine-tuned for each task using 4 inner loop gradient
// updates"; cavia 91f093a `MetaLearner.test`): for every test task the context starts at zero
// (MAML: the meta-learned θ); B trajectories are sampled (update 0); then 4 times the baseline is
// refitted on the latest batch, one first-order inner step is taken with the training inner
// learning rate (MAML with `halve_first_lr`: half of it for the first step only, the reference's
// `--halve-test-lr`), and B new trajectories are sampled — the context (or θ_i) accumulating.
// The metric per update step is the mean undiscounted return over all tasks × trajectories, and a
// success rate from the task family (CT-graph: return > 0). All tasks run as one batch.
// `reference_ci` is the reference's printed interval: the lower half-width of
// scipy.stats.t.interval(0.95, df = updates, scale = sem) — df is the number of updates, not
// n − 1 (a quirk kept for comparison; reports use proper CIs over seeds).
#ifndef NEUROMOD_SYSTEMS_METARL_CAVIA_META_TESTER_H_
#define NEUROMOD_SYSTEMS_METARL_CAVIA_META_TESTER_H_

#include <cstdint>
#include <span>
#include <vector>

#include "neuromod/systems/metarl/cavia/meta_trainer.h"

namespace neuromod::metarl {

struct MetaTestOptions {
  MetaAlgorithm algorithm = MetaAlgorithm::kCavia;
  double fast_lr = 0.5;
  bool halve_first_lr = false;
  int64_t num_tasks = 20;
  int64_t batch = 40;
  int updates = 4;
  double gamma = 0.95;
  double tau = 1.0;
  rl::LinearFeatureBaselineOptions baseline;
  RowDedup dedup = RowDedup::kAuto;  // aggregation of the inner steps' rows (task_pass.h)
  bool keep_rollouts = false;        // keep every batch and the contexts/parameters (analysis)
};

struct MetaTestResult {
  std::vector<MetaTask> tasks;
  std::vector<double> mean_return;                // [updates + 1]
  std::vector<double> success_rate;               // [updates + 1]
  std::vector<double> reference_ci;               // [updates + 1]
  std::vector<std::vector<double>> task_returns;  // [updates + 1][task]: mean over trajectories
  // With keep_rollouts: the batch of every task at every update step and the point it was
  // sampled at (CAVIA: contexts [tasks × context_dim]; MAML: per-task parameters).
  std::vector<std::vector<TaskRollouts>> rollouts;
  std::vector<std::vector<float>> contexts;
  std::vector<std::vector<std::vector<float>>> parameters;
  int64_t env_steps = 0;
};

class MetaTester {
 public:
  MetaTester(const MlpLayout& layout, const EnvironmentFactory& make_env,
             const MetaTestOptions& options);

  // Draws options.num_tasks tasks from the family with `seed`, then runs them.
  MetaTestResult Run(std::span<const float> theta, uint64_t seed);
  MetaTestResult Run(std::span<const float> theta, const std::vector<MetaTask>& tasks,
                     uint64_t seed);
  const TaskFamily& task_family() const { return *family_; }

 private:
  MlpLayout layout_;
  MetaTestOptions options_;
  int64_t capacity_;  // tasks the environment copies can hold
  env::VectorEnv envs_;
  std::unique_ptr<TaskFamily> family_;
  TrajectorySampler sampler_;
  EnginePolicy policy_;
  MlpEngine engine_;
  PolicyHead head_;
  std::vector<TaskRollouts> rollouts_;
  InnerWorkspace inner_;
};

}  // namespace neuromod::metarl

#endif  // NEUROMOD_SYSTEMS_METARL_CAVIA_META_TESTER_H_
