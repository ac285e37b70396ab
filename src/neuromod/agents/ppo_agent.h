// PPO as a lifelong-learning agent (thesis §5.4, §5.9.2; reference mask-lrl `PPO_agent.py`:
// `LLAgent`): the agent the Chapter 5 methods build on. It owns the actor-critic network, the
// PPO learner on a 4-worker vectorised environment and the task bookkeeping; methods differ in
// the network (plain, multi-head, masked) and in what happens at task boundaries (hooks below).
//
//   ppo, ste     PlainPpoAgent: plain PPO over CategoricalActorCriticNet (no lifelong mechanism;
//                the protocol trains `ste` on one task). Any task, seen or not, is evaluated with
//                the one shared network and that task's label.
//   ewc-mh/-sh   EwcAgent (agents/ewc_agent.h).
//   mask-*       MaskAgent (systems/masks/mask_agent.h).
//
// Training re-selects the training task at every iteration (evaluation may have switched it).
#ifndef NEUROMOD_AGENTS_PPO_AGENT_H_
#define NEUROMOD_AGENTS_PPO_AGENT_H_

#include <ATen/core/Generator.h>

#include <memory>
#include <string>
#include <vector>

#include "neuromod/core/spin_team.h"
#include "neuromod/lifelong/agent.h"
#include "neuromod/rl/networks.h"
#include "neuromod/rl/ppo/ppo.h"

namespace neuromod::agents {

struct PpoMethodOptions {
  rl::PpoOptions ppo;
};
const Schema<PpoMethodOptions>& PpoMethodSchema();  // ppo.<key>

// Shared PPO agent: task bookkeeping, training iterations, evaluation, checkpoints.
class PpoAgent : public lifelong::Agent {
 public:
  void BeginTask(const lifelong::TaskId& task) override;
  lifelong::IterationStats TrainIteration(env::VectorEnv& envs) override;
  void EndTask() override;
  void SelectTask(const lifelong::TaskId& task) override;
  std::vector<std::string> StatisticNames() const override;
  const env::Space& observation_space() const override { return context_.observation_space; }
  const env::Space& action_space() const override { return context_.action_space; }
  // Greedy: argmax of the logits; sample: a draw from the categorical policy (the agent's own
  // generator), for the selected task.
  void Act(std::span<const std::byte> observations, int batch, env::ActMode mode,
           env::ActionBatch actions) override;
  std::vector<float> ActionProbabilities(std::span<const std::byte> observation) override;
  void Save(const std::string& dir) const override;
  void Load(const std::string& dir) override;

  rl::Ppo& ppo() { return *ppo_; }
  rl::ActorCriticImpl& network() { return *network_; }
  const lifelong::AgentContext& context() const { return context_; }
  bool seen(int index) const { return seen_[static_cast<size_t>(index)] != 0; }

 protected:
  PpoAgent(const rl::PpoOptions& options, const lifelong::AgentContext& context);
  // Builds the network (drawing its init from `generator()`) and the PPO learner.
  void Init(std::shared_ptr<rl::ActorCriticImpl> network);
  at::Generator& generator() { return generator_; }

  // The network task index evaluation of `task` uses.
  virtual int EvalNetworkTask(const lifelong::TaskId& task) const { return task.index; }
  // Called after each update with the iteration's samples.
  virtual void AfterUpdate(const rl::PpoSamples& samples) { (void)samples; }
  virtual void BeforeEndTask() {}
  virtual rl::Ppo::Penalty MakePenalty() { return {}; }
  virtual void SaveExtra(torch::serialize::OutputArchive& archive) const { (void)archive; }
  virtual void LoadExtra(torch::serialize::InputArchive& archive) { (void)archive; }

  lifelong::TaskId current_{};
  bool in_task_ = false;

 private:
  void SelectTraining();

  rl::PpoOptions options_;
  lifelong::AgentContext context_;
  std::unique_ptr<SpinTeam> team_;  // context.threads > 1: the PPO passes split over it
  at::Generator generator_;
  std::shared_ptr<rl::ActorCriticImpl> network_;
  std::unique_ptr<rl::Ppo> ppo_;
  std::vector<uint8_t> seen_;
  lifelong::TaskId eval_{};
};

// Plain PPO / single-task expert.
class PlainPpoAgent : public PpoAgent {
 public:
  PlainPpoAgent(const rl::PpoOptions& options, const lifelong::AgentContext& context);
};

}  // namespace neuromod::agents

#endif  // NEUROMOD_AGENTS_PPO_AGENT_H_
