#include "neuromod/systems/penna/meta_trial_baseline.h"

#include "neuromod/core/error.h"
#include "neuromod/envs/ctgraph/ctgraph.h"
#include "neuromod/systems/metarl/cavia/task_pass.h"

namespace neuromod::systems::penna {

TrialAdaptationEvaluator::TrialAdaptationEvaluator(const metarl::MlpLayout& layout,
                                                   const metarl::EnvironmentFactory& make_env,
                                                   const TrialAdaptationOptions& options)
    : layout_(layout),
      options_(options),
      envs_(metarl::MakeVectorEnv(make_env, options.max_trials * options.adapt_every)),
      family_(metarl::MakeTaskFamily(envs_.env(0))),
      sampler_(envs_, options.adapt_every),
      policy_(layout, envs_.single_observation_space(), envs_.single_action_space(), 0),
      engine_(layout),
      head_(layout) {
  NEUROMOD_CHECK(options.adapt_every > 0 && options.episodes % options.adapt_every == 0,
                 "trial adaptation: adapt_every (", options.adapt_every,
                 ") must divide the episodes per trial (", options.episodes, ")");
}

int TrialAdaptationEvaluator::num_goals() const {
  const auto* graph = dynamic_cast<const envs::ctgraph::CTGraph*>(&envs_.env(0));
  NEUROMOD_CHECK(graph != nullptr, "trial adaptation needs the CT-graph");
  return static_cast<int>(graph->num_leaves());
}

TrialEvaluation TrialAdaptationEvaluator::Run(std::span<const float> theta,
                                              const std::vector<evolution::Trial>& trials,
                                              uint64_t seed) {
  const auto n = static_cast<int64_t>(trials.size());
  NEUROMOD_CHECK(n > 0 && n <= options_.max_trials, "trial adaptation: ", n, " trials for ",
                 options_.max_trials, " slots");
  const int64_t k = options_.adapt_every;
  const bool cavia = options_.algorithm == metarl::MetaAlgorithm::kCavia;
  const int64_t ctx = layout_.spec().context_dim;
  TrialEvaluation out;
  out.trial_rewards.assign(static_cast<size_t>(n), 0.0);
  out.episode_reward.assign(static_cast<size_t>(options_.episodes), 0.0);
  std::vector<float> contexts(static_cast<size_t>(n * ctx), 0.0f);
  std::vector<std::vector<float>> params(cavia ? 0 : static_cast<size_t>(n),
                                         std::vector<float>(theta.begin(), theta.end()));
  const std::vector<float> zero_context(static_cast<size_t>(ctx), 0.0f);
  policy_.Reseed(DeriveSeed(seed, metarl::kActionStream));
  metarl::MlpActivations act;
  metarl::PackedRows rows;
  std::vector<float> advantages, adapted;
  const int64_t blocks = options_.episodes / k;
  for (int64_t block = 0; block < blocks; ++block) {
    // Goals of every copy: copy b of trial i plays episode block·k + b.
    for (int64_t i = 0; i < n; ++i) {
      const evolution::Trial& trial = trials[static_cast<size_t>(i)];
      for (int64_t b = 0; b < k; ++b) {
        const int64_t episode = block * k + b;
        size_t task = 0;
        while (task < trial.switches.size() && episode >= trial.switches[task]) ++task;
        family_->Apply({{static_cast<double>(trial.goals[task])}},
                       envs_.env(static_cast<int>(i * k + b)));
      }
    }
    if (cavia) {
      policy_.SetSharedParameters(theta.data());
      policy_.SetContexts(contexts);
    } else {
      std::vector<const float*> per_trial;
      for (auto& p : params) per_trial.push_back(p.data());
      policy_.SetTaskParameters(per_trial);
    }
    sampler_.Sample(
        policy_, n,
        DeriveSeed(DeriveSeed(seed, metarl::kResetStream), static_cast<uint64_t>(block)),
        env::ActMode::kSample, rollouts_);
    for (int64_t i = 0; i < n; ++i) {
      const metarl::TaskRollouts& r = rollouts_[static_cast<size_t>(i)];
      for (int64_t b = 0; b < k; ++b) {
        const double ret = r.returns[static_cast<size_t>(b)];
        out.trial_rewards[static_cast<size_t>(i)] += ret;
        out.episode_reward[static_cast<size_t>(block * k + b)] += ret / static_cast<double>(n);
      }
      out.env_steps += r.valid_steps();
    }
    if (block + 1 == blocks) break;
    // Back to the initialisation, then one inner step on this block's episodes.
    for (int64_t i = 0; i < n; ++i) {
      const metarl::TaskRollouts& r = rollouts_[static_cast<size_t>(i)];
      rl::LinearFeatureBaseline baseline(r.obs_dim, rl::LinearFeatureBaselineOptions{});
      metarl::FitBaseline(r, options_.gamma, baseline);
      metarl::Advantages(r, baseline, options_.gamma, options_.tau, advantages);
      metarl::PackRows(r, advantages, -1.0 / static_cast<double>(k), 0.0, rows);
      float* context = cavia ? contexts.data() + i * ctx : nullptr;
      if (cavia) std::copy(zero_context.begin(), zero_context.end(), context);
      metarl::InnerStep(engine_, head_, theta.data(), context, rows, options_.algorithm,
                        options_.fast_lr, act, adapted, inner_, /*keep_deltas=*/false);
      if (cavia) {
        std::copy(adapted.begin(), adapted.end(), context);
      } else {
        params[static_cast<size_t>(i)] = adapted;
      }
    }
  }
  double sum = 0.0;
  for (double r : out.trial_rewards) sum += r;
  out.mean_trial_reward = sum / static_cast<double>(n);
  return out;
}

}  // namespace neuromod::systems::penna
