// PEARL meta-training and evaluation (thesis §4.3.3, Algorithm 2; §4.5.2, Table 4.3; §4.6.1
// Figs. 4.3a-c), after oyster's `MetaRLAlgorithm` (katerakelly/oyster 44e20fd,
// `rlkit/core/rl_algorithm.py`, `rlkit/samplers/in_place.py`, `rlkit/samplers/util.py`) and
// dlpbc/nm-metarl e90252a `nm_oyster/sim_policy.py`:
//   - one replay buffer and one encoder buffer per training task;
//   - iteration 0 first collects `num_initial_steps` per training task with z from the prior;
//   - each iteration, for `num_tasks_sample` random training tasks: clear the task's encoder
//     buffer; collect `num_steps_prior` steps with z ~ prior (into both buffers),
//     `num_steps_posterior` with z ~ posterior (both), and `num_extra_rl_steps_posterior` with
//     z ~ posterior (replay buffer only); "posterior" collection starts from the prior and
//     re-infers q(z|c) from the encoder buffer after every `update_post_train` trajectories;
//     z is resampled after every trajectory; whole trajectories are collected until at least
//     the asked number of steps;
//   - then `num_train_steps_per_itr` gradient steps, each on `meta_batch` training tasks drawn
//     with replacement (PearlLearner::TrainStep);
//   - evaluation (`EvaluateTasks`, oyster's collect_paths/_do_eval): per task, trajectories up
//     to `num_steps_per_eval` steps with accumulated context, z from the prior until
//     `num_exp_traj_eval` trajectories are done, then from the posterior re-inferred after each
//     trajectory; the return of the last trajectory, averaged over `num_evals` runs and tasks;
//   - meta-test (`MetaTest`, sim_policy.py): per test task, `num_trajs` trajectories with
//     accumulated context; after trajectory n the posterior is re-inferred when
//     n >= num_exp_traj_eval (so trajectories 0..num_exp_traj_eval use the prior z);
//     stochastic actions (sim_policy's default); returns per trajectory, the posterior from the
//     whole context, the task's parameters and, for the point robot, an oracle's return.
// Actions: the policy's tanh output a in [-1, 1] is what the buffers and the context store; the
// environment receives lb + (a + 1)(ub - lb)/2 clipped (rlkit's NormalizedBoxEnv). The task i
// environment is built from the registry with `task_index` i (a fresh copy per collection, with
// a seed derived from the run seed and a counter).
#ifndef NEUROMOD_SYSTEMS_METARL_PEARL_PEARL_ALGORITHM_H_
#define NEUROMOD_SYSTEMS_METARL_PEARL_PEARL_ALGORITHM_H_

#include <array>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "neuromod/core/config.h"
#include "neuromod/core/rng.h"
#include "neuromod/env/environment.h"
#include "neuromod/rl/sac/replay_buffer.h"
#include "neuromod/systems/metarl/pearl/pearl_learner.h"

namespace neuromod::metarl {

struct PearlIterationStats {
  int64_t iteration = 0;
  int64_t env_steps = 0;  // collected this iteration
  int64_t train_steps = 0;
  double seconds_sample = 0.0;
  double seconds_train = 0.0;
  // CPU time of the calling thread (all the work with one intra-op thread), which a loaded
  // machine does not inflate as it does wall time.
  double cpu_seconds_sample = 0.0;
  double cpu_seconds_train = 0.0;
  PearlLosses last_losses;
};

struct PearlMetaTestResult {
  std::vector<int64_t> tasks;
  std::vector<std::vector<double>> returns;  // [task][trajectory]
  std::vector<double> mean_per_trajectory;   // averaged over tasks
  // What the encoder inferred: q(z|c) from all of the task's meta-test context, [task][latent].
  std::vector<std::vector<double>> posterior_mean;
  std::vector<std::vector<double>> posterior_variance;
  // The task's parameters from the environment's Describe() ("goal" x, y of the point robot;
  // "task_value" of the Half-Cheetah), [task][parameter], named by `task_parameter_names`.
  std::vector<std::string> task_parameter_names;
  std::vector<std::vector<double>> task_parameters;
  // The return of a controller that knows the task, where one is known (the point robot: the
  // greedy per-axis step towards the goal, optimal for its -distance reward); else empty.
  std::vector<double> oracle_return;
};

class PearlAlgorithm {
 public:
  PearlAlgorithm(const PearlOptions& options, uint64_t seed);

  // One pass of oyster's training loop (with the initial pool first when iteration() is 0).
  PearlIterationStats RunIteration();
  int64_t iteration() const { return iteration_; }

  // collect_data: whole trajectories until >= num_samples steps; returns the steps collected.
  // `update_posterior_every` 0 keeps the prior (np.inf in the reference).
  int64_t CollectData(int64_t task, int64_t num_samples, int64_t update_posterior_every,
                      bool add_to_encoder_buffer);
  // One gradient step on meta_batch random training tasks.
  PearlLosses TrainStep();
  PearlBatch SampleBatch(std::span<const int64_t> tasks);
  // [tasks, embedding_batch_size, obs + act + 1] from the encoder buffers.
  torch::Tensor SampleContext(std::span<const int64_t> tasks);

  // oyster's per-iteration test metric (mean over `tasks` of the final trajectory's return).
  double EvaluateTasks(std::span<const int64_t> tasks);
  PearlMetaTestResult MetaTest(std::span<const int64_t> tasks, int64_t num_trajs);

  const std::vector<int64_t>& train_tasks() const { return train_tasks_; }
  const std::vector<int64_t>& eval_tasks() const { return eval_tasks_; }
  PearlLearner& learner() { return learner_; }
  const rl::sac::ReplayBuffer& replay_buffer(int64_t task) const;
  const rl::sac::ReplayBuffer& encoder_buffer(int64_t task) const;
  int64_t total_env_steps() const { return total_env_steps_; }

  // Checkpoint pieces (pearl_state.cc): the counters and the sampling generator as JSON
  // {iteration, total_env_steps, env_counter, rng: [4 words]}, and every replay and encoder
  // buffer as one binary file. With the learner's Save/Load they restore the run bit for bit.
  Json CounterState() const;
  void RestoreCounters(int64_t iteration, int64_t total_env_steps, uint64_t env_counter,
                       const std::array<uint64_t, 4>& rng);
  void SaveBuffers(const std::string& path) const;
  void LoadBuffers(const std::string& path);

 private:
  struct Path {
    std::vector<float> obs, actions, rewards, next_obs, terminals;
    int64_t length = 0;
  };
  struct Probe {
    int64_t obs_dim = 0, action_dim = 0, num_tasks = 0;
    env::Space action_space;
  };
  PearlAlgorithm(const PearlOptions& options, uint64_t seed, const Probe& probe);
  static Probe ProbeEnvironment(const PearlOptions& options);
  std::unique_ptr<env::Environment> MakeTaskEnv(int64_t task);
  // One trajectory with latent z; when `context` is given the transitions are appended to it
  // as (o, a, r) rows.
  void Rollout(env::Environment& env, const torch::Tensor& z, bool deterministic, Path& path,
               std::vector<float>* context);
  void AddPath(int64_t task, const Path& path, bool add_to_encoder_buffer);
  torch::Tensor ContextTensor(const std::vector<float>& context) const;
  // The meta-test's oracle for goal-reaching tasks (see PearlMetaTestResult::oracle_return).
  double GreedyGoalReturn(int64_t task, std::span<const double> goal);

  PearlOptions options_;
  uint64_t seed_;
  PearlLearner learner_;
  env::Space action_space_;
  int64_t obs_dim_ = 0;
  int64_t action_dim_ = 0;
  int64_t num_tasks_ = 0;
  std::vector<int64_t> train_tasks_;
  std::vector<int64_t> eval_tasks_;
  std::vector<rl::sac::ReplayBuffer> replay_;   // indexed by training task
  std::vector<rl::sac::ReplayBuffer> encoder_;  // indexed by training task
  Rng rng_;
  uint64_t env_counter_ = 0;
  int64_t iteration_ = 0;
  int64_t total_env_steps_ = 0;
  Path path_;
  std::vector<float> action_buffer_;
  std::vector<float> env_action_;
};

}  // namespace neuromod::metarl

#endif  // NEUROMOD_SYSTEMS_METARL_PEARL_PEARL_ALGORITHM_H_
