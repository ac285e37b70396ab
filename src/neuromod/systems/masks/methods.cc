// Registers the Chapter 5 methods: ppo, ste, ewc-mh, ewc-sh, mask-ri, mask-lc, mask-blc.
#include <torch/torch.h>

#include "neuromod/systems/masks/agents.h"

namespace neuromod::systems::masks {

const Schema<PpoMethodOptions>& PpoMethodSchema() {
  static const auto* schema =
      &(new Schema<PpoMethodOptions>)
           ->AddSection("ppo", &PpoMethodOptions::ppo, rl::PpoSchema(), "PPO hyper-parameters");
  return *schema;
}

const Schema<MaskMethodOptions>& MaskMethodSchema() {
  static const auto* schema =
      &(new Schema<MaskMethodOptions>)
           ->AddSection("ppo", &MaskMethodOptions::ppo, rl::PpoSchema(), "PPO hyper-parameters")
           .Add("mask_type", &MaskMethodOptions::mask_type,
                "binary: 1[S>=0]; continuous: S*1[S>=0]", OneOf({"binary", "continuous"}))
           .Add("strict_threshold", &MaskMethodOptions::strict_threshold,
                "threshold S > 0 (thesis Eq. 5.1) instead of the reference's S >= 0");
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
MaskMethodOptions MaskMethodOptionsDefaults() {
  MaskMethodOptions o;
  return o;
}
EwcMethodOptions EwcMethodOptionsDefaults() {
  EwcMethodOptions o;
  return o;
}

lifelong::MethodType PlainMethod(const std::string& name, const std::string& summary) {
  return {name, summary,
          [] {
            const PpoMethodOptions defaults;
            return PpoMethodSchema().ToJson(defaults);
          },
          [](const Json& config, const lifelong::AgentContext& context) {
            return std::unique_ptr<lifelong::Agent>(new PlainPpoAgent(
                PpoMethodSchema().Parse(config, PpoMethodOptionsDefaults()).ppo, context));
          }};
}

lifelong::MethodType MaskMethod(const std::string& name, nn::MaskCombination c,
                                const std::string& summary) {
  return {name, summary,
          [] {
            const MaskMethodOptions defaults;
            return MaskMethodSchema().ToJson(defaults);
          },
          [c](const Json& config, const lifelong::AgentContext& context) {
            return std::unique_ptr<lifelong::Agent>(new MaskAgent(
                MaskMethodSchema().Parse(config, MaskMethodOptionsDefaults()), c, context));
          }};
}

lifelong::MethodType EwcMethod(const std::string& name, bool multi_head,
                               const std::string& summary) {
  return {name, summary,
          [] {
            const EwcMethodOptions defaults;
            return EwcMethodSchema().ToJson(defaults);
          },
          [multi_head](const Json& config, const lifelong::AgentContext& context) {
            return std::unique_ptr<lifelong::Agent>(new EwcAgent(
                EwcMethodSchema().Parse(config, EwcMethodOptionsDefaults()), multi_head, context));
          }};
}

}  // namespace

NEUROMOD_REGISTER_METHOD(PlainMethod("ppo", "PPO baseline, no lifelong mechanism"))
NEUROMOD_REGISTER_METHOD(PlainMethod("ste", "single-task expert (PPO trained on one task)"))
NEUROMOD_REGISTER_METHOD(EwcMethod("ewc-mh", true, "online EWC, one policy/value head per task"))
NEUROMOD_REGISTER_METHOD(EwcMethod("ewc-sh", false, "online EWC, single head"))
NEUROMOD_REGISTER_METHOD(MaskMethod("mask-ri", nn::MaskCombination::kRandom,
                                    "modulating masks, random init per task"))
NEUROMOD_REGISTER_METHOD(MaskMethod("mask-lc", nn::MaskCombination::kLinear,
                                    "modulating masks, linear combination of previous masks"))
NEUROMOD_REGISTER_METHOD(MaskMethod("mask-blc", nn::MaskCombination::kBalancedLinear,
                                    "modulating masks, balanced linear combination"))

}  // namespace neuromod::systems::masks
