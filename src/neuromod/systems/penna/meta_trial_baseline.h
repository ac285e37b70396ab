// MAML and CAVIA (thesis §3.5.1, Fig. 3.4; Finn et al. 2017, Zintgraf et al. 2019) on PENN-A's
// trial protocol: meta-trained by systems/metarl (its engine, inner step and TRPO outer loop,
// the CT-graph task family: one task per goal leaf) on the same fully aliased CT-graph images,
// and evaluated — as the thesis says — by adapting within a trial.
//
// Within-trial adaptation (our design; the thesis gives no procedure and the authors' code for
// these baselines is not published): the trial's `episodes` episodes are played in blocks of
// `adapt_every`. Block 0 acts with the meta-learned initialisation (θ; CAVIA: context 0). After
// each block the policy is reset to the initialisation and takes one inner step — the very
// update it was meta-trained to make, with the training inner learning rate — on that block's
// episodes (linear feature baseline fitted on them, GAE, the inner loss of task_pass.h), and the
// next block acts with the adapted context (CAVIA) or parameters (MAML). So the policy always
// reflects the most recent `adapt_every` episodes: after the goal switch, the block that
// straddles it adapts on mixed data, the one after on the new goal's only. Within a block the
// policy is fixed and memoryless, so the block's episodes are independent and run side by side
// (copy b of a trial plays episode block·K + b, its goal set by the trial's schedule).
//
// The score is PENN-A's fitness: the mean over trials of the summed episode rewards.
#ifndef NEUROMOD_SYSTEMS_PENNA_META_TRIAL_BASELINE_H_
#define NEUROMOD_SYSTEMS_PENNA_META_TRIAL_BASELINE_H_

#include <cstdint>
#include <span>
#include <vector>

#include "neuromod/evolution/schedule.h"
#include "neuromod/systems/metarl/cavia/meta_tester.h"

namespace neuromod::systems::penna {

struct TrialAdaptationOptions {
  metarl::MetaAlgorithm algorithm = metarl::MetaAlgorithm::kCavia;
  double fast_lr = 0.5;
  double gamma = 0.95;
  double tau = 1.0;
  int64_t adapt_every = 10;  // episodes per block (divides the trial's episodes)
  int64_t max_trials = 8;    // trials evaluated side by side (environment copies: × adapt_every)
  int episodes = 100;
};

struct TrialEvaluation {
  double mean_trial_reward = 0.0;      // PENN-A's fitness
  std::vector<double> trial_rewards;   // per trial
  std::vector<double> episode_reward;  // [episodes]: mean over trials
  int64_t env_steps = 0;
};

class TrialAdaptationEvaluator {
 public:
  TrialAdaptationEvaluator(const metarl::MlpLayout& layout,
                           const metarl::EnvironmentFactory& make_env,
                           const TrialAdaptationOptions& options);

  // Plays `trials` (at most max_trials) with initialisation θ; actions drawn from `seed`.
  TrialEvaluation Run(std::span<const float> theta, const std::vector<evolution::Trial>& trials,
                      uint64_t seed);
  int num_goals() const;

 private:
  metarl::MlpLayout layout_;
  TrialAdaptationOptions options_;
  env::VectorEnv envs_;
  std::unique_ptr<metarl::TaskFamily> family_;
  metarl::TrajectorySampler sampler_;
  metarl::EnginePolicy policy_;
  metarl::MlpEngine engine_;
  metarl::PolicyHead head_;
  std::vector<metarl::TaskRollouts> rollouts_;
  metarl::InnerWorkspace inner_;
};

}  // namespace neuromod::systems::penna

#endif  // NEUROMOD_SYSTEMS_PENNA_META_TRIAL_BASELINE_H_
