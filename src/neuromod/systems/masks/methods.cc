// Registers the Chapter 5 modulating-mask methods: mask-ri, mask-lc, mask-blc.
#include <torch/torch.h>

#include "neuromod/systems/masks/mask_agent.h"

namespace neuromod::systems::masks {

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

namespace {

// Named defaults (parsing on top of a temporary trips GCC 12's -Wmaybe-uninitialized).
MaskMethodOptions MaskMethodOptionsDefaults() {
  MaskMethodOptions o;
  return o;
}

lifelong::MethodType MaskMethod(const std::string& name, nn::MaskCombination c,
                                const std::string& summary) {
  lifelong::MethodType type{
      name, summary,
      [] {
        const MaskMethodOptions defaults;
        return MaskMethodSchema().ToJson(defaults);
      },
      [c](const Json& config, const lifelong::AgentContext& context) {
        return std::unique_ptr<lifelong::Agent>(new MaskAgent(
            MaskMethodSchema().Parse(config, MaskMethodOptionsDefaults()), c, context));
      }};
  // Mask RI learns each task from its own random scores: the thesis reports no forward
  // transfer for it (Tables 5.1–5.3).
  type.reports_forward_transfer = c != nn::MaskCombination::kRandom;
  type.validate = [](const Json& config, const std::string& prefix) {
    MaskMethodSchema().Parse(config, MaskMethodOptionsDefaults(), prefix);
  };
  type.rollout_length = [](const Json& config) {
    return static_cast<int64_t>(
        MaskMethodSchema().Parse(config, MaskMethodOptionsDefaults()).ppo.rollout_length);
  };
  return type;
}

}  // namespace

NEUROMOD_REGISTER_METHOD(MaskMethod("mask-ri", nn::MaskCombination::kRandom,
                                    "modulating masks, random init per task"))
NEUROMOD_REGISTER_METHOD(MaskMethod("mask-lc", nn::MaskCombination::kLinear,
                                    "modulating masks, linear combination of previous masks"))
NEUROMOD_REGISTER_METHOD(MaskMethod("mask-blc", nn::MaskCombination::kBalancedLinear,
                                    "modulating masks, balanced linear combination"))

}  // namespace neuromod::systems::masks
