// Online EWC as a lifelong agent (Schwarz et al. 2018; thesis §5.5 baselines; reference
// mask-lrl branch `ewc` 675ead4, `PPO_agent.py::LLAgentEWC`): PPO with the penalty
// λ·Σ F (θ − θ*)² (λ = 100, α = 0.5, no ½ factor) added to every minibatch loss before gradient
// clipping. At each task end F_task = Σ over the task's stored rollouts (advantages
// re-normalised, one shuffle, minibatches of samples / num_mini_batches) of grad²/batch of the
// full PPO loss at the current parameters, then F ← αF + (1 − α)F_task and θ* ← θ. Multi-head
// (ewc-mh): one actor and one value head per task, head i for task i; an unseen task is
// evaluated with its own (untrained) head. Single-head (ewc-sh) evaluates like PPO.
#ifndef NEUROMOD_AGENTS_EWC_AGENT_H_
#define NEUROMOD_AGENTS_EWC_AGENT_H_

#include <vector>

#include "neuromod/agents/ppo_agent.h"

namespace neuromod::agents {

struct EwcMethodOptions {
  rl::PpoOptions ppo;
  double ewc_lambda = 100.0;
  double ewc_alpha = 0.5;
};
const Schema<EwcMethodOptions>& EwcMethodSchema();  // ppo.<key>, ewc_lambda, ewc_alpha

// Online-EWC pieces (exposed for tests). `EwcFisher`: Σ over rollouts (advantages re-normalised,
// one shuffle each, minibatches of samples / num_mini_batches) of flat_grad² / batch of the full
// PPO loss at the current parameters. `EwcPenalty`: returns λ Σ F (θ − θ*)² and adds its gradient
// 2λ F (θ − θ*) to `grad`. `OnlineFisher`: α F + (1 − α) F_task (F undefined: zeros).
torch::Tensor EwcFisher(rl::ActorCriticImpl& network, rl::FlatRmsprop& optimizer,
                        const std::vector<rl::PpoSamples>& rollouts, const rl::PpoOptions& options,
                        at::Generator& generator);
double EwcPenalty(const torch::Tensor& params, const torch::Tensor& anchor,
                  const torch::Tensor& fisher, double lambda, torch::Tensor& grad);
torch::Tensor OnlineFisher(const torch::Tensor& fisher, const torch::Tensor& fisher_task,
                           double alpha);

class EwcAgent : public PpoAgent {
 public:
  EwcAgent(const EwcMethodOptions& options, bool multi_head, const lifelong::AgentContext& context);

  // Flat (optimiser-order) Fisher diagonal and anchor; undefined before the first task end.
  const torch::Tensor& fisher() const { return fisher_; }
  const torch::Tensor& anchor() const { return anchor_; }
  // F_task over the stored rollouts at the current parameters (exposed for tests).
  torch::Tensor EstimateFisher();
  size_t stored_rollouts() const { return rollouts_.size(); }

 protected:
  void AfterUpdate(const rl::PpoSamples& samples) override;
  void BeforeEndTask() override;
  rl::Ppo::Penalty MakePenalty() override;
  void SaveExtra(torch::serialize::OutputArchive& archive) const override;
  void LoadExtra(torch::serialize::InputArchive& archive) override;

 private:
  EwcMethodOptions options_;
  std::vector<rl::PpoSamples> rollouts_;
  torch::Tensor fisher_;
  torch::Tensor anchor_;
};

}  // namespace neuromod::agents

#endif  // NEUROMOD_AGENTS_EWC_AGENT_H_
