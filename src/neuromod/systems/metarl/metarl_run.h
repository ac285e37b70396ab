// One meta-RL training run — one policy, one seed — as the reference's `main.py` runs it: the
// policy initialised from the seed, `iterations` CAVIA/MAML iterations (meta_trainer.h), a
// meta-test (meta_tester.h) after every `test_every`-th iteration starting with iteration 0, and
// the best policy by the meta-test's return after the last update kept beside the latest one.
// The run's state is small (iteration, θ, best θ): iteration k's randomness derives from (seed,
// k), so continuing from a saved state repeats an uninterrupted run bit for bit. Output (CSV rows,
// checkpoints, progress) goes through callbacks, so the run directory format lives with the
// experiment layer.
#ifndef NEUROMOD_SYSTEMS_METARL_METARL_RUN_H_
#define NEUROMOD_SYSTEMS_METARL_METARL_RUN_H_

#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <span>
#include <vector>

#include "neuromod/systems/metarl/cavia/representations.h"
#include "neuromod/systems/metarl/metarl_config.h"

namespace neuromod::metarl {

struct MetaRlState {
  int64_t next_iteration = 0;
  std::vector<float> theta;
  std::vector<float> best_theta;  // empty until the first meta-test
  double best_return = -std::numeric_limits<double>::infinity();
  int64_t best_iteration = -1;
};

struct MetaRlCallbacks {
  std::function<void(const IterationStats&, double seconds)> iteration;
  std::function<void(int64_t iteration, const MetaTestResult&, double seconds)> meta_test;
  // Called after iterations that end a checkpoint interval, and after the last one.
  std::function<void(const MetaRlState&)> checkpoint;
};

// Generator streams of a run besides the per-iteration ones (meta_trainer.h).
enum : uint64_t { kInitStream = 11, kFinalTestStream = 12, kAnalysisStream = 13 };

class MetaRlRun {
 public:
  // `threads`: compute threads of the meta-update (results do not depend on it).
  MetaRlRun(const MetaRlConfig& config, PolicyKind kind, uint64_t seed, int threads = 1);

  const MlpSpec& spec() const { return layout_.spec(); }
  const MlpLayout& layout() const { return layout_; }
  int64_t num_parameters() const { return layout_.size(); }
  PolicyKind kind() const { return kind_; }
  const TaskFamily& task_family() const { return tester_->task_family(); }
  MetaRlState& state() { return state_; }
  // Replaces the state (resuming); θ must have num_parameters() values.
  void Restore(const MetaRlState& state);

  // Trains up to iteration `until` (exclusive; at most config.iterations). Throws RuntimeFailure
  // if the parameters become non-finite (the last checkpoint stays the latest good state).
  void Train(int64_t until, const MetaRlCallbacks& callbacks);
  // A meta-test of `theta` on test_tasks tasks drawn with `seed`.
  MetaTestResult MetaTest(std::span<const float> theta, uint64_t seed);
  // The CKA analysis of `theta`: CT-graph every leaf, navigation analysis.tasks goals.
  RepresentationSimilarity Analyse(std::span<const float> theta, uint64_t seed);

 private:
  MetaRlConfig config_;
  PolicyKind kind_;
  uint64_t seed_;
  EnvironmentFactory make_env_;
  MlpLayout layout_;
  MetaRlState state_;
  std::unique_ptr<MetaTrainer> trainer_;
  std::unique_ptr<MetaTester> tester_;
};

// A factory for the config's environment (validated: a bad env config throws ConfigError).
EnvironmentFactory MakeEnvironmentFactory(const MetaRlConfig& config);

}  // namespace neuromod::metarl

#endif  // NEUROMOD_SYSTEMS_METARL_METARL_RUN_H_
