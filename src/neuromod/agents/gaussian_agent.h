// Continuous-action lifelong agents: Gaussian PPO (rl/gaussian/gaussian_ppo.h) under the
// curriculum protocol (thesis §5.5.3, the Continual World setting; reference dlpbc/mask-lrl
// 584f785 `PPO_agent.py` `BaselineAgent`/`LLAgent`, branch `ewc` 675ead4 `LLAgentEWC` with
// `GaussianActorCriticNet_CL_MultiHead`). The methods' factories build one of these when the
// curriculum's action space is a Box; the method config's `ppo:` section gives the PPO settings
// and `continuous:` the Gaussian ones.
//
//   ppo, ste   the plain Gaussian network; any task is evaluated with it and its label.
//   ewc-mh/sh  online EWC: λ·Σ F (θ − θ*)² added to every minibatch loss over all parameters;
//              at task end F_task = Σ over the task's rollouts (advantages re-normalised, one
//              shuffle each, minibatches of samples / num_mini_batches) of grad²/batch of the
//              PPO loss, F ← αF + (1 − α)F_task, θ* ← θ. Multi-head: mean, log-std and value
//              heads per task; an unseen task is evaluated with its own (untrained) head.
//   mask-*     the masked network (systems/masks/mask_gaussian_network.h); a task not yet seen
//              is evaluated with task 0's mask (reference `task_eval_start`).
// Evaluation (`Act` in greedy mode) acts with a policy sample or the mean (`eval_actions`).
#ifndef NEUROMOD_AGENTS_GAUSSIAN_AGENT_H_
#define NEUROMOD_AGENTS_GAUSSIAN_AGENT_H_

#include <ATen/core/Generator.h>

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "neuromod/lifelong/agent.h"
#include "neuromod/rl/gaussian/gaussian_ppo.h"

namespace neuromod::agents {

struct GaussianAgentSetup {
  rl::PpoOptions ppo;
  rl::GaussianOptions gaussian;
  bool ewc = false;
  double ewc_lambda = 1e4;  // CW10 (thesis §5.9.2): λ = 1e4, α = 0.75
  double ewc_alpha = 0.75;
  bool unseen_uses_task0 = false;  // masks
  // Method-specific analysis (masks: β, mask statistics) given which tasks were seen; optional.
  std::function<Json(const std::vector<uint8_t>& seen)> analysis;
};

// The curriculum method config's Gaussian section (`continuous:`), shared by every method.
struct ContinuousSection {
  rl::GaussianOptions continuous;
};
const Schema<ContinuousSection>& ContinuousSectionSchema();
// Parses the `continuous:` section of a method config (defaults when absent); errors name
// `prefix` + "continuous." + key.
rl::GaussianOptions ParseContinuousSection(const Json& method_config, const std::string& prefix);
// `config` without its `continuous:` section (what the discrete schemas parse).
Json WithoutContinuousSection(const Json& config);

class GaussianPpoAgent : public lifelong::Agent {
 public:
  // Builds the network for (encoded input dim, action dim) from the agent's generator.
  using NetworkFactory = std::function<std::shared_ptr<rl::GaussianActorCriticImpl>(
      int64_t input_dim, int64_t action_dim, at::Generator generator)>;
  GaussianPpoAgent(const GaussianAgentSetup& setup, const lifelong::AgentContext& context,
                   const NetworkFactory& make_network);

  std::vector<std::string> StatisticNames() const override;
  void BeginTask(const lifelong::TaskId& task) override;
  lifelong::IterationStats TrainIteration(env::VectorEnv& envs) override;
  void EndTask() override;
  void SelectTask(const lifelong::TaskId& task) override;
  const env::Space& observation_space() const override { return context_.observation_space; }
  const env::Space& action_space() const override { return context_.action_space; }
  void Act(std::span<const std::byte> observations, int batch, env::ActMode mode,
           env::ActionBatch actions) override;
  // Box actions have no probability vector: throws.
  std::vector<float> ActionProbabilities(std::span<const std::byte> observation) override;
  void Save(const std::string& dir) const override;
  void Load(const std::string& dir) override;
  Json Analysis() const override {
    return setup_.analysis ? setup_.analysis(seen_) : Json::object();
  }

  rl::GaussianPpo& ppo() { return *ppo_; }
  rl::GaussianActorCriticImpl& network() { return *network_; }
  // EWC: the Fisher diagonal and anchor per parameter (empty before the first task end).
  const std::vector<torch::Tensor>& fisher() const { return fisher_; }
  const std::vector<torch::Tensor>& anchor() const { return anchor_; }

 private:
  int EvalNetworkTask(const lifelong::TaskId& task) const;
  void ConsolidateEwc();

  GaussianAgentSetup setup_;
  lifelong::AgentContext context_;
  at::Generator generator_;
  std::shared_ptr<rl::GaussianActorCriticImpl> network_;
  std::unique_ptr<rl::GaussianPpo> ppo_;
  std::vector<uint8_t> seen_;
  lifelong::TaskId current_{}, eval_{};
  bool in_task_ = false;
  std::vector<rl::GaussianSamples> rollouts_;
  std::vector<torch::Tensor> fisher_, anchor_;
};

}  // namespace neuromod::agents

#endif  // NEUROMOD_AGENTS_GAUSSIAN_AGENT_H_
