#include "neuromod/systems/metarl/cavia/meta_tester.h"

#include <cmath>

#include "neuromod/core/error.h"
#include "neuromod/metrics/statistics.h"
#include "neuromod/systems/metarl/cavia/task_pass.h"

namespace neuromod::metarl {

MetaTester::MetaTester(const MlpLayout& layout, const EnvironmentFactory& make_env,
                       const MetaTestOptions& options)
    : layout_(layout),
      options_(options),
      capacity_(options.num_tasks),
      envs_(MakeVectorEnv(make_env, options.num_tasks * options.batch)),
      family_(MakeTaskFamily(envs_.env(0))),
      sampler_(envs_, options.batch),
      policy_(layout, envs_.single_observation_space(), envs_.single_action_space(), 0),
      engine_(layout),
      head_(layout) {
  NEUROMOD_CHECK(options.updates >= 0 && options.num_tasks > 0, "meta-test: bad options");
}

MetaTestResult MetaTester::Run(std::span<const float> theta, uint64_t seed) {
  Rng rng(DeriveSeed(seed, kTaskStream));
  return Run(theta, family_->Sample(options_.num_tasks, rng), seed);
}

MetaTestResult MetaTester::Run(std::span<const float> theta, const std::vector<MetaTask>& tasks,
                               uint64_t seed) {
  const auto n = static_cast<int64_t>(tasks.size());
  NEUROMOD_CHECK(n > 0 && n <= capacity_, "meta-test: ", n, " tasks for ", capacity_, " slots");
  const bool cavia = options_.algorithm == MetaAlgorithm::kCavia;
  const int64_t ctx = layout_.spec().context_dim;
  const auto b = static_cast<double>(options_.batch);
  for (int64_t i = 0; i < n * options_.batch; ++i) {
    family_->Apply(tasks[static_cast<size_t>(i / options_.batch)], envs_.env(static_cast<int>(i)));
  }
  MetaTestResult result;
  result.tasks = tasks;
  std::vector<float> contexts(static_cast<size_t>(n * ctx), 0.0f);
  std::vector<std::vector<float>> params;
  if (!cavia) params.assign(static_cast<size_t>(n), std::vector<float>(theta.begin(), theta.end()));
  policy_.Reseed(DeriveSeed(seed, kActionStream));
  MlpActivations act;
  PackedRows rows;
  std::vector<float> advantages, adapted;
  for (int k = 0; k <= options_.updates; ++k) {
    if (cavia) {
      policy_.SetSharedParameters(theta.data());
      policy_.SetContexts(contexts);
    } else {
      std::vector<const float*> per_task;
      for (auto& p : params) per_task.push_back(p.data());
      policy_.SetTaskParameters(per_task);
    }
    sampler_.Sample(policy_, n,
                    DeriveSeed(DeriveSeed(seed, kResetStream), static_cast<uint64_t>(k)),
                    env::ActMode::kSample, rollouts_);
    // Returns and successes over all tasks × trajectories.
    std::vector<double> all;
    std::vector<double> per_task;
    double successes = 0.0;
    for (int64_t i = 0; i < n; ++i) {
      const TaskRollouts& r = rollouts_[static_cast<size_t>(i)];
      double task_sum = 0.0;
      for (int64_t j = 0; j < r.batch; ++j) {
        const double ret = r.returns[static_cast<size_t>(j)];
        all.push_back(ret);
        task_sum += ret;
        successes += family_->Success(ret, r.terminated[static_cast<size_t>(j)] != 0) ? 1.0 : 0.0;
      }
      per_task.push_back(task_sum / b);
      result.env_steps += r.valid_steps();
    }
    result.mean_return.push_back(metrics::Mean(all));
    result.success_rate.push_back(successes / static_cast<double>(all.size()));
    const double sem = metrics::SampleStd(all) / std::sqrt(static_cast<double>(all.size()));
    result.reference_ci.push_back(
        options_.updates > 0
            ? metrics::StudentTQuantile(0.975, static_cast<double>(options_.updates)) * sem
            : std::nan(""));
    result.task_returns.push_back(per_task);
    if (options_.keep_rollouts) {
      result.rollouts.push_back(rollouts_);
      result.contexts.push_back(contexts);
      if (!cavia) result.parameters.push_back(params);
    }
    if (k == options_.updates) break;
    const double lr = (k == 0 && options_.halve_first_lr) ? options_.fast_lr / 2 : options_.fast_lr;
    for (int64_t i = 0; i < n; ++i) {
      const TaskRollouts& r = rollouts_[static_cast<size_t>(i)];
      rl::LinearFeatureBaseline baseline(r.obs_dim, options_.baseline);
      FitBaseline(r, options_.gamma, baseline);
      Advantages(r, baseline, options_.gamma, options_.tau, advantages);
      PackRows(r, advantages, -1.0 / b, 0.0, rows, options_.dedup);
      float* context = cavia ? contexts.data() + i * ctx : nullptr;
      const float* point = cavia ? theta.data() : params[static_cast<size_t>(i)].data();
      InnerStep(engine_, head_, point, context, rows, options_.algorithm, lr, act, adapted, inner_,
                /*keep_deltas=*/false);
      if (cavia) {
        std::copy(adapted.begin(), adapted.end(), context);
      } else {
        params[static_cast<size_t>(i)] = adapted;
      }
    }
  }
  return result;
}

}  // namespace neuromod::metarl
