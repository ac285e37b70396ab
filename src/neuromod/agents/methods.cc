// Registers the Chapter 5 baseline methods: ppo, ste (single-task expert), ewc-mh, ewc-sh.
#include <torch/torch.h>

#include "neuromod/agents/ewc_agent.h"
#include "neuromod/agents/ppo_agent.h"

namespace neuromod::agents {

const Schema<PpoMethodOptions>& PpoMethodSchema() {
  static const auto* schema =
      &(new Schema<PpoMethodOptions>)
           ->AddSection("ppo", &PpoMethodOptions::ppo, rl::PpoSchema(), "PPO hyper-parameters");
  return *schema;
}

const Schema<EwcMethodOptions>& EwcMethodSchema() {
  static const auto* schema =
      &(new Schema<EwcMethodOptions>)
           ->AddSection("ppo", &EwcMethodOptions::ppo, rl::PpoSchema(), "PPO hyper-parameters")
           .Add("ewc_lambda", &EwcMethodOptions::ewc_lambda, "penalty coefficient lambda",
                AtLeast(0.0))
           .Add("ewc_alpha", &EwcMethodOptions::ewc_alpha,
                "online Fisher moving-average weight alpha", InRange(0.0, 1.0));
  return *schema;
}

namespace {

// Named defaults (parsing on top of a temporary trips GCC 12's -Wmaybe-uninitialized).
PpoMethodOptions PpoMethodOptionsDefaults() {
  PpoMethodOptions o;
  return o;
}
EwcMethodOptions EwcMethodOptionsDefaults() {
  EwcMethodOptions o;
  return o;
}

lifelong::MethodType PlainMethod(const std::string& name, const std::string& summary,
                                 bool single_task_expert = false) {
  lifelong::MethodType type{
      name, summary,
      [] {
        const PpoMethodOptions defaults;
        return PpoMethodSchema().ToJson(defaults);
      },
      [](const Json& config, const lifelong::AgentContext& context) {
        return std::unique_ptr<lifelong::Agent>(new PlainPpoAgent(
            PpoMethodSchema().Parse(config, PpoMethodOptionsDefaults()).ppo, context));
      }};
  type.single_task_expert = single_task_expert;
  type.reports_forward_transfer = !single_task_expert;  // the experts are FT's reference
  type.validate = [](const Json& config, const std::string& prefix) {
    PpoMethodSchema().Parse(config, PpoMethodOptionsDefaults(), prefix);
  };
  type.rollout_length = [](const Json& config) {
    return static_cast<int64_t>(
        PpoMethodSchema().Parse(config, PpoMethodOptionsDefaults()).ppo.rollout_length);
  };
  return type;
}

lifelong::MethodType EwcMethod(const std::string& name, bool multi_head,
                               const std::string& summary) {
  lifelong::MethodType type{
      name, summary,
      [] {
        const EwcMethodOptions defaults;
        return EwcMethodSchema().ToJson(defaults);
      },
      [multi_head](const Json& config, const lifelong::AgentContext& context) {
        return std::unique_ptr<lifelong::Agent>(new EwcAgent(
            EwcMethodSchema().Parse(config, EwcMethodOptionsDefaults()), multi_head, context));
      }};
  type.validate = [](const Json& config, const std::string& prefix) {
    EwcMethodSchema().Parse(config, EwcMethodOptionsDefaults(), prefix);
  };
  type.rollout_length = [](const Json& config) {
    return static_cast<int64_t>(
        EwcMethodSchema().Parse(config, EwcMethodOptionsDefaults()).ppo.rollout_length);
  };
  return type;
}

}  // namespace

NEUROMOD_REGISTER_METHOD(PlainMethod("ppo", "PPO baseline, no lifelong mechanism"))
NEUROMOD_REGISTER_METHOD(PlainMethod("ste", "single-task expert (PPO trained on one task)",
                                     /*single_task_expert=*/true))
NEUROMOD_REGISTER_METHOD(EwcMethod("ewc-mh", true, "online EWC, one policy/value head per task"))
NEUROMOD_REGISTER_METHOD(EwcMethod("ewc-sh", false, "online EWC, single head"))

}  // namespace neuromod::agents
