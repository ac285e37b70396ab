// Registers the Chapter 5 modulating-mask methods: mask-ri, mask-lc, mask-blc, and the two named
// Mask RI variants of the Continual World comparison (thesis §5.5.3, Table 5.4): mask-ri-d
// (binary masks, reference branch `maskri_d_for_cw10`) and mask-ri-c (continuous masks, branch
// `maskri_c_for_cw10`). On a Box action space each builds the Gaussian agent
// (agents/gaussian_agent.h) over MaskGaussianActorCritic; on a Discrete one MaskAgent.

#include "neuromod/agents/gaussian_agent.h"
#include "neuromod/nn/libtorch.h"
#include "neuromod/systems/masks/mask_agent.h"
#include "neuromod/systems/masks/mask_gaussian_network.h"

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

std::unique_ptr<lifelong::Agent> MakeGaussianMaskAgent(const MaskMethodOptions& options,
                                                       const Json& config, nn::MaskCombination c,
                                                       const lifelong::AgentContext& context) {
  agents::GaussianAgentSetup setup;
  setup.ppo = options.ppo;
  setup.gaussian = agents::ParseContinuousSection(config, "");
  setup.unseen_uses_task0 = true;
  const rl::GaussianOptions g = setup.gaussian;
  const nn::MaskedLayerOptions mask = nn::MaskedLayerOptions()
                                          .num_tasks(std::max(context.num_tasks, 1))
                                          .mask_type(nn::ParseMaskType(options.mask_type))
                                          .combination(c)
                                          .strict_threshold(options.strict_threshold);
  // The network the factory builds, for the analysis (the agent owns it).
  auto built = std::make_shared<MaskGaussianActorCriticImpl*>(nullptr);
  setup.analysis = [built](const std::vector<uint8_t>& seen) {
    return MaskGaussianAnalysis(**built, seen);
  };
  return std::make_unique<agents::GaussianPpoAgent>(
      setup, context, [g, mask, built](int64_t in, int64_t out, at::Generator gen) {
        auto net = std::make_shared<MaskGaussianActorCriticImpl>(
            rl::MakeGaussianNetOptions(g, in, out), mask, std::move(gen));
        *built = net.get();
        return net;
      });
}

lifelong::MethodType MaskMethod(const std::string& name, nn::MaskCombination c,
                                const std::string& summary,
                                const std::string& default_mask_type = "binary") {
  lifelong::MethodType type{
      name, summary,
      [default_mask_type] {
        MaskMethodOptions defaults;
        defaults.mask_type = default_mask_type;
        return MaskMethodSchema().ToJson(defaults);  // `continuous:` is optional
      },
      [c, default_mask_type](const Json& config, const lifelong::AgentContext& context) {
        MaskMethodOptions defaults = MaskMethodOptionsDefaults();
        defaults.mask_type = default_mask_type;
        const MaskMethodOptions options =
            MaskMethodSchema().Parse(agents::WithoutContinuousSection(config), defaults);
        if (!context.action_space.is_discrete()) {
          return MakeGaussianMaskAgent(options, config, c, context);
        }
        return std::unique_ptr<lifelong::Agent>(new MaskAgent(options, c, context));
      }};
  // Mask RI learns each task from its own random scores: the thesis reports no forward
  // transfer for it (Tables 5.1–5.3).
  type.reports_forward_transfer = c != nn::MaskCombination::kRandom;
  type.validate = [](const Json& config, const std::string& prefix) {
    MaskMethodSchema().Parse(agents::WithoutContinuousSection(config), MaskMethodOptionsDefaults(),
                             prefix);
    agents::ParseContinuousSection(config, prefix);
  };
  type.rollout_length = [](const Json& config) {
    return static_cast<int64_t>(
        MaskMethodSchema()
            .Parse(agents::WithoutContinuousSection(config), MaskMethodOptionsDefaults())
            .ppo.rollout_length);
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
NEUROMOD_REGISTER_METHOD(MaskMethod("mask-ri-d", nn::MaskCombination::kRandom,
                                    "Mask RI_D: random init per task, binary masks (CW10)",
                                    "binary"))
NEUROMOD_REGISTER_METHOD(MaskMethod("mask-ri-c", nn::MaskCombination::kRandom,
                                    "Mask RI_C: random init per task, continuous masks (CW10)",
                                    "continuous"))

}  // namespace neuromod::systems::masks
