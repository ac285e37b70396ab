// Modulating masks as a lifelong agent (thesis §5.4; reference mask-lrl `main` 584f785 and
// `maskblc` d08656e): PPO over MaskActorCriticNet, a frozen signed-constant backbone with one
// score tensor per task (mask-ri), plus the linear combination of previous tasks' scores with
// trainable β (mask-lc, mask-blc). Only the current task's scores (and β) train; a task not yet
// seen is evaluated with task 0's mask (reference `task_eval_start`).
#ifndef NEUROMOD_SYSTEMS_MASKS_MASK_AGENT_H_
#define NEUROMOD_SYSTEMS_MASKS_MASK_AGENT_H_

#include <memory>

#include "neuromod/agents/ppo_agent.h"
#include "neuromod/nn/mask_ops.h"
#include "neuromod/systems/masks/mask_network.h"

namespace neuromod::systems::masks {

struct MaskMethodOptions {
  rl::PpoOptions ppo;
  std::string mask_type = "binary";  // binary | continuous
  bool strict_threshold = false;     // thesis Eq. 5.1: S > 0 (reference: S >= 0)
};
const Schema<MaskMethodOptions>& MaskMethodSchema();  // ppo.<key>, mask_type, strict_threshold

class MaskAgent : public agents::PpoAgent {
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

}  // namespace neuromod::systems::masks

#endif  // NEUROMOD_SYSTEMS_MASKS_MASK_AGENT_H_
