// Registers the Chapter 5 baseline methods: ppo, ste (single-task expert), ewc-mh, ewc-sh. On a
// Box action space each builds the Gaussian agent of agents/gaussian_agent.h (its `continuous:`
// config section); on a Discrete one the categorical agents.

#include "neuromod/agents/ewc_agent.h"
#include "neuromod/agents/gaussian_agent.h"
#include "neuromod/agents/ppo_agent.h"
#include "neuromod/nn/libtorch.h"
#include "neuromod/rl/gaussian/gaussian_actor_critic.h"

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

// The method's defaults. The `continuous:` section is optional (its defaults apply when it is
// absent), so that the resolved configs of discrete curricula — and the resume checks of their
// run directories — are unchanged by it.
template <class Options>
Json Defaults(const Schema<Options>& schema) {
  const Options defaults;
  return schema.ToJson(defaults);
}

std::shared_ptr<rl::GaussianActorCriticImpl> PlainGaussianNet(const rl::GaussianOptions& g,
                                                              int heads, int64_t in, int64_t out,
                                                              at::Generator gen) {
  return std::make_shared<rl::GaussianMlpActorCriticImpl>(
      rl::MakeGaussianNetOptions(g, in, out, heads), std::move(gen));
}

lifelong::MethodType PlainMethod(const std::string& name, const std::string& summary,
                                 bool single_task_expert = false) {
  lifelong::MethodType type{
      name, summary, [] { return Defaults(PpoMethodSchema()); },
      [](const Json& config, const lifelong::AgentContext& context) {
        const rl::PpoOptions ppo =
            PpoMethodSchema()
                .Parse(WithoutContinuousSection(config), PpoMethodOptionsDefaults())
                .ppo;
        if (!context.action_space.is_discrete()) {
          GaussianAgentSetup setup;
          setup.ppo = ppo;
          setup.gaussian = ParseContinuousSection(config, "");
          const rl::GaussianOptions g = setup.gaussian;
          return std::unique_ptr<lifelong::Agent>(
              new GaussianPpoAgent(setup, context, [g](int64_t in, int64_t out, at::Generator gen) {
                return PlainGaussianNet(g, 1, in, out, std::move(gen));
              }));
        }
        return std::unique_ptr<lifelong::Agent>(new PlainPpoAgent(ppo, context));
      }};
  type.single_task_expert = single_task_expert;
  type.reports_forward_transfer = !single_task_expert;  // the experts are FT's reference
  type.validate = [](const Json& config, const std::string& prefix) {
    PpoMethodSchema().Parse(WithoutContinuousSection(config), PpoMethodOptionsDefaults(), prefix);
    ParseContinuousSection(config, prefix);
  };
  type.rollout_length = [](const Json& config) {
    return static_cast<int64_t>(
        PpoMethodSchema()
            .Parse(WithoutContinuousSection(config), PpoMethodOptionsDefaults())
            .ppo.rollout_length);
  };
  return type;
}

lifelong::MethodType EwcMethod(const std::string& name, bool multi_head,
                               const std::string& summary) {
  lifelong::MethodType type{
      name, summary, [] { return Defaults(EwcMethodSchema()); },
      [multi_head](const Json& config, const lifelong::AgentContext& context) {
        const EwcMethodOptions options =
            EwcMethodSchema().Parse(WithoutContinuousSection(config), EwcMethodOptionsDefaults());
        if (!context.action_space.is_discrete()) {
          GaussianAgentSetup setup;
          setup.ppo = options.ppo;
          setup.gaussian = ParseContinuousSection(config, "");
          setup.ewc = true;
          setup.ewc_lambda = options.ewc_lambda;
          setup.ewc_alpha = options.ewc_alpha;
          const rl::GaussianOptions g = setup.gaussian;
          const int heads = multi_head ? std::max(context.num_tasks, 1) : 1;
          return std::unique_ptr<lifelong::Agent>(new GaussianPpoAgent(
              setup, context, [g, heads](int64_t in, int64_t out, at::Generator gen) {
                return PlainGaussianNet(g, heads, in, out, std::move(gen));
              }));
        }
        return std::unique_ptr<lifelong::Agent>(new EwcAgent(options, multi_head, context));
      }};
  type.validate = [](const Json& config, const std::string& prefix) {
    EwcMethodSchema().Parse(WithoutContinuousSection(config), EwcMethodOptionsDefaults(), prefix);
    ParseContinuousSection(config, prefix);
  };
  type.rollout_length = [](const Json& config) {
    return static_cast<int64_t>(
        EwcMethodSchema()
            .Parse(WithoutContinuousSection(config), EwcMethodOptionsDefaults())
            .ppo.rollout_length);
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
