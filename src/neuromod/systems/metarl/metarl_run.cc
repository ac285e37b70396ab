#include "neuromod/systems/metarl/metarl_run.h"

#include <ATen/CPUGeneratorImpl.h>

#include <chrono>
#include <cmath>

#include "neuromod/core/error.h"
#include "neuromod/core/timing.h"
#include "neuromod/env/registry.h"
#include "neuromod/systems/metarl/cavia/policy.h"

namespace neuromod::metarl {
namespace {

MlpSpec ResolveSpec(const MetaRlConfig& config, PolicyKind kind, const EnvironmentFactory& make) {
  const auto probe = make();
  return ResolvePolicy(kind, BaseSpec(config, probe->observation_space(), probe->action_space()));
}

}  // namespace

EnvironmentFactory MakeEnvironmentFactory(const MetaRlConfig& config) {
  const std::string name = config.env;
  const Json env_config = config.env_config;
  env::MakeEnvironment(name, env_config);  // validates now (ConfigError on a bad config)
  return [name, env_config] { return env::MakeEnvironment(name, env_config); };
}

MetaRlRun::MetaRlRun(const MetaRlConfig& config, PolicyKind kind, uint64_t seed, int threads)
    : config_(config),
      kind_(kind),
      seed_(seed),
      make_env_(MakeEnvironmentFactory(config)),
      layout_(ResolveSpec(config, kind, make_env_)) {
  MetaPolicy policy(layout_.spec(),
                    at::make_generator<at::CPUGeneratorImpl>(DeriveSeed(seed, kInitStream)));
  state_.theta.resize(static_cast<size_t>(layout_.size()));
  policy->CopyParametersTo(state_.theta.data());
  MetaTrainerOptions options = TrainerOptions(config);
  options.objective.threads = threads;
  if (evolution::WorldCommunicator().size() > 1)
    options.objective.comm = &evolution::WorldCommunicator();
  trainer_ = std::make_unique<MetaTrainer>(layout_, state_.theta, make_env_, options, seed);
  tester_ = std::make_unique<MetaTester>(layout_, make_env_, TestOptions(config, false));
}

void MetaRlRun::Restore(const MetaRlState& state) {
  NEUROMOD_CHECK(static_cast<int64_t>(state.theta.size()) == layout_.size() &&
                     (state.best_theta.empty() ||
                      static_cast<int64_t>(state.best_theta.size()) == layout_.size()),
                 "meta-RL state does not match the policy's ", layout_.size(), " parameters");
  state_ = state;
  std::copy(state_.theta.begin(), state_.theta.end(), trainer_->theta().begin());
}

void MetaRlRun::Train(int64_t until, const MetaRlCallbacks& callbacks) {
  until = std::min(until, config_.iterations);
  for (int64_t it = state_.next_iteration; it < until; ++it) {
    auto start = std::chrono::steady_clock::now();
    const IterationStats stats = trainer_->Iterate(it);
    const std::span<const float> theta = trainer_->theta();
    for (float v : theta) {
      if (!std::isfinite(v)) {
        throw RuntimeFailure(
            internal::Concat("meta-RL: non-finite policy parameters after iteration ", it,
                             "; the last checkpoint is the latest good state"));
      }
    }
    state_.theta.assign(theta.begin(), theta.end());
    state_.next_iteration = it + 1;
    if (callbacks.iteration) callbacks.iteration(stats, SecondsSince(start));
    if (it % config_.test_every == 0) {
      start = std::chrono::steady_clock::now();
      const MetaTestResult r = MetaTest(state_.theta, IterationSeed(seed_, kMetaTestStream, it));
      const double last = r.mean_return.back();
      if (last > state_.best_return) {
        state_.best_return = last;
        state_.best_iteration = it;
        state_.best_theta = state_.theta;
      }
      if (callbacks.meta_test) callbacks.meta_test(it, r, SecondsSince(start));
    }
    const bool boundary = (it + 1) % config_.checkpoint_interval == 0 || it + 1 == until;
    if (boundary && callbacks.checkpoint) callbacks.checkpoint(state_);
  }
}

MetaTestResult MetaRlRun::MetaTest(std::span<const float> theta, uint64_t seed) {
  return tester_->Run(theta, seed);
}

RepresentationSimilarity MetaRlRun::Analyse(std::span<const float> theta, uint64_t seed) {
  MetaTestOptions options = TestOptions(config_, true);
  Rng rng(DeriveSeed(seed, kTaskStream));
  MetaTester tester(layout_, make_env_, options);
  std::vector<MetaTask> tasks = tester.task_family().AnalysisTasks(config_.analysis.tasks, rng);
  if (static_cast<int64_t>(tasks.size()) > options.num_tasks) {
    options.num_tasks = static_cast<int64_t>(tasks.size());
    MetaTester larger(layout_, make_env_, options);
    return AnalyseRepresentations(layout_, theta, larger.Run(theta, tasks, seed),
                                  config_.analysis.trajectories);
  }
  return AnalyseRepresentations(layout_, theta, tester.Run(theta, tasks, seed),
                                config_.analysis.trajectories);
}

}  // namespace neuromod::metarl
