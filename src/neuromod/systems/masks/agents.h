// The lifelong methods of thesis Chapter 5 as agents (§5.4, §5.5, §5.9.2; reference
// `PPO_agent.py`: `LLAgent`, `LLAgentEWC`): all are PPO on a 4-worker vectorised environment and
// differ in the network and in what happens at task boundaries.
//
//   ppo, ste     plain PPO over CategoricalActorCriticNet (no lifelong mechanism; the protocol
//                trains `ste` on a single task). Any task, seen or not, is evaluated with the one
//                shared network and that task's label.
//   ewc-mh/-sh   online EWC (λ = 100, α = 0.5): penalty λ·Σ F (θ − θ*)² added before clipping;
//                at task end F_task = Σ over the task's stored rollouts (advantages re-normalised,
//                one shuffle, minibatches of 8) of grad²/8 of the full PPO loss, then
//                F ← αF + (1 − α)F_task, θ* ← θ. Multi-head: head i for task i; an unseen task is
//                evaluated with its own (untrained) head; single-head as PPO.
//   mask-ri/-lc/-blc  MaskActorCriticNet; only the current task's scores (and β) train; an
//                unseen task is evaluated with task 0's mask (reference `task_eval_start`).
//
// Training re-selects the training task at every iteration (evaluation may have switched it).
#ifndef NEUROMOD_SYSTEMS_MASKS_AGENTS_H_
#define NEUROMOD_SYSTEMS_MASKS_AGENTS_H_

#include <ATen/core/Generator.h>

#include <memory>
#include <string>
#include <vector>

#include "neuromod/lifelong/agent.h"
#include "neuromod/nn/mask_ops.h"
#include "neuromod/rl/networks.h"
#include "neuromod/rl/ppo/ppo.h"
#include "neuromod/systems/masks/mask_network.h"

namespace neuromod::systems::masks {

struct PpoMethodOptions {
  rl::PpoOptions ppo;
};
struct MaskMethodOptions {
  rl::PpoOptions ppo;
  std::string mask_type = "binary";  // binary | continuous
  bool strict_threshold = false;     // thesis Eq. 5.1: S > 0 (reference: S >= 0)
};
struct EwcMethodOptions {
  rl::PpoOptions ppo;
  double ewc_lambda = 100.0;
  double ewc_alpha = 0.5;
};
const Schema<PpoMethodOptions>& PpoMethodSchema();    // ppo.<key>
const Schema<MaskMethodOptions>& MaskMethodSchema();  // ppo.<key>, mask_type, strict_threshold
const Schema<EwcMethodOptions>& EwcMethodSchema();    // ppo.<key>, ewc_lambda, ewc_alpha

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

// Shared PPO agent: task bookkeeping, training iterations, evaluation, checkpoints.
class PpoAgent : public lifelong::Agent {
 public:
  void BeginTask(const lifelong::TaskId& task) override;
  lifelong::IterationStats TrainIteration(env::VectorEnv& envs) override;
  void EndTask() override;
  void SelectTask(const lifelong::TaskId& task) override;
  void ActGreedy(std::span<const std::byte> observations, int batch,
                 std::span<int64_t> actions) override;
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

class MaskAgent : public PpoAgent {
 public:
  MaskAgent(const MaskMethodOptions& options, nn::MaskCombination combination,
            const lifelong::AgentContext& context);
  void BeginTask(const lifelong::TaskId& task) override;
  // Per layer: softmax(β) per task, fraction of ones per task, bytes per task, pairwise Hamming
  // distances between the masks of the tasks seen so far.
  Json Analysis() const override;
  MaskActorCriticNetImpl& mask_network() { return *mask_net_; }

 protected:
  int EvalNetworkTask(const lifelong::TaskId& task) const override;

 private:
  std::shared_ptr<MaskActorCriticNetImpl> mask_net_;
};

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

}  // namespace neuromod::systems::masks

#endif  // NEUROMOD_SYSTEMS_MASKS_AGENTS_H_
