#include "neuromod/systems/metarl/cavia/meta_trainer.h"

#include <chrono>

#include "neuromod/core/error.h"
#include "neuromod/core/rng.h"
#include "neuromod/core/timing.h"

namespace neuromod::metarl {
uint64_t IterationSeed(uint64_t seed, uint64_t stream, int64_t iteration) {
  return DeriveSeed(DeriveSeed(seed, stream), static_cast<uint64_t>(iteration));
}

env::VectorEnv MakeVectorEnv(const EnvironmentFactory& make_env, int64_t copies) {
  std::vector<std::unique_ptr<env::Environment>> envs;
  for (int64_t i = 0; i < copies; ++i) envs.push_back(make_env());
  return env::VectorEnv(std::move(envs));
}

MetaTrainer::MetaTrainer(const MlpLayout& layout, std::vector<float> theta,
                         const EnvironmentFactory& make_env, const MetaTrainerOptions& options,
                         uint64_t seed)
    : layout_(layout),
      theta_(std::move(theta)),
      options_(options),
      seed_(seed),
      envs_(MakeVectorEnv(make_env, options.meta_batch * options.batch)),
      family_(MakeTaskFamily(envs_.env(0))),
      sampler_(envs_, options.batch),
      policy_(layout, envs_.single_observation_space(), envs_.single_action_space(), seed),
      engine_(layout),
      head_(layout) {
  NEUROMOD_CHECK(static_cast<int64_t>(theta_.size()) == layout.size(), "trainer: theta has ",
                 theta_.size(), " values, the layout ", layout.size());
  if (options.objective.algorithm == MetaAlgorithm::kCavia && layout.spec().context_dim <= 0) {
    throw UsageError("CAVIA needs context parameters (context_size > 0)");
  }
  if (options.objective.algorithm == MetaAlgorithm::kMaml && layout.spec().context_dim != 0) {
    throw UsageError("MAML's policy has no context parameters (context_size must be 0)");
  }
}

void MetaTrainer::SampleAndAdapt(int64_t iteration, IterationStats& stats) {
  const auto n = static_cast<size_t>(options_.meta_batch);
  const int64_t ctx = layout_.spec().context_dim;
  const bool cavia = options_.objective.algorithm == MetaAlgorithm::kCavia;
  stats.iteration = iteration;
  Rng task_rng(IterationSeed(seed_, kTaskStream, iteration));
  const std::vector<MetaTask> tasks = family_->Sample(options_.meta_batch, task_rng);
  for (int64_t i = 0; i < envs_.num_envs(); ++i) {
    family_->Apply(tasks[static_cast<size_t>(i / options_.batch)], envs_.env(static_cast<int>(i)));
  }
  tasks_.resize(n);
  policy_.Reseed(IterationSeed(seed_, kActionStream, iteration));
  const uint64_t reset_seed = IterationSeed(seed_, kResetStream, iteration);
  // Pre-update trajectories: θ with zero contexts.
  auto start = std::chrono::steady_clock::now();
  contexts_.assign(n * static_cast<size_t>(ctx), 0.0f);
  policy_.SetSharedParameters(theta_.data());
  policy_.SetContexts(contexts_);
  sampler_.Sample(policy_, options_.meta_batch, reset_seed, env::ActMode::kSample, rollouts_);
  for (size_t i = 0; i < n; ++i) std::swap(tasks_[i].pre, rollouts_[i]);
  stats.sampling_seconds += SecondsSince(start);
  // Baselines, advantages, inner steps.
  const double b = static_cast<double>(options_.batch);
  stats.inner_loss = 0.0;
  for (size_t i = 0; i < n; ++i) {
    TaskPass& t = tasks_[i];
    start = std::chrono::steady_clock::now();
    t.baseline.emplace(t.pre.obs_dim, options_.baseline);
    FitBaseline(t.pre, options_.gamma, *t.baseline);
    Advantages(t.pre, *t.baseline, options_.gamma, options_.tau, t.pre_advantages);
    PackRows(t.pre, t.pre_advantages, -1.0 / b, 0.0, t.pre_rows, options_.dedup);
    stats.pre_rows += t.pre_rows.rows;
    stats.pre_steps += t.pre_rows.steps;
    stats.baseline_seconds += SecondsSince(start);
    start = std::chrono::steady_clock::now();
    t.context.assign(static_cast<size_t>(ctx), 0.0f);
    t.inner_loss = InnerStep(engine_, head_, theta_.data(), t.context.data(), t.pre_rows,
                             options_.objective.algorithm, options_.objective.fast_lr, t.pre_act,
                             t.adapted, inner_);
    stats.inner_loss += t.inner_loss / static_cast<double>(n);
    stats.inner_seconds += SecondsSince(start);
  }
  // Post-update trajectories with the adapted contexts (CAVIA) or parameters (MAML).
  start = std::chrono::steady_clock::now();
  if (cavia) {
    for (size_t i = 0; i < n; ++i) {
      std::copy(tasks_[i].adapted.begin(), tasks_[i].adapted.end(),
                contexts_.begin() + static_cast<int64_t>(i) * ctx);
    }
    policy_.SetContexts(contexts_);
  } else {
    std::vector<const float*> per_task;
    for (auto& t : tasks_) per_task.push_back(t.adapted.data());
    policy_.SetTaskParameters(per_task);
  }
  sampler_.Sample(policy_, options_.meta_batch, reset_seed + 1, env::ActMode::kSample, rollouts_);
  for (size_t i = 0; i < n; ++i) std::swap(tasks_[i].post, rollouts_[i]);
  stats.sampling_seconds += SecondsSince(start);
  start = std::chrono::steady_clock::now();
  const double a = head_.gaussian() ? static_cast<double>(layout_.out_dim()) : 1.0;
  for (size_t i = 0; i < n; ++i) {
    TaskPass& t = tasks_[i];
    Advantages(t.post, *t.baseline, options_.gamma, options_.tau, t.post_advantages);
    PackRows(t.post, t.post_advantages, -1.0 / (b * static_cast<double>(n)),
             1.0 / (b * static_cast<double>(n) * a), t.post_rows, options_.dedup);
    stats.post_rows += t.post_rows.rows;
    stats.post_steps += t.post_rows.steps;
  }
  stats.baseline_seconds += SecondsSince(start);
  double pre = 0.0, post = 0.0;
  int64_t steps = 0;
  for (const auto& t : tasks_) {
    for (double v : t.pre.returns) pre += v;
    for (double v : t.post.returns) post += v;
    steps += t.pre.valid_steps() + t.post.valid_steps();
  }
  const double trajectories = static_cast<double>(n) * b;
  stats.pre_return = pre / trajectories;
  stats.post_return = post / trajectories;
  stats.env_steps = steps;
}

void MetaTrainer::MetaUpdate(IterationStats& stats) {
  if (objective_ == nullptr) {
    MetaObjectiveOptions o = options_.objective;
    o.hessian_products =
        options_.trpo.cg_iterations + (options_.trpo.shs == rl::ShsProduct::kExtraProduct ? 1 : 0);
    o.kl_rows = options_.dedup;
    objective_ = std::make_unique<MetaObjective>(engine_, head_, theta_, tasks_, o);
  } else {
    objective_->Reset(theta_);
  }
  stats.trpo = rl::TrpoStep(*objective_, theta_, options_.trpo);
}

IterationStats MetaTrainer::Iterate(int64_t iteration) {
  IterationStats stats;
  SampleAndAdapt(iteration, stats);
  MetaUpdate(stats);
  return stats;
}

}  // namespace neuromod::metarl
