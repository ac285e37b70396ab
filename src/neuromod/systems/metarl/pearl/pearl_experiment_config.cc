#include <algorithm>

#include "neuromod/core/error.h"
#include "neuromod/env/registry.h"
#include "neuromod/systems/metarl/pearl/pearl_experiment.h"

namespace neuromod::metarl {
namespace {
using internal::Concat;
constexpr int64_t kMax = 1000000000;

const std::vector<std::string> kPolicies = {"spn", "npn"};

void CheckPolicy(const std::string& policy, const std::string& key) {
  if (std::find(kPolicies.begin(), kPolicies.end(), policy) == kPolicies.end()) {
    throw ConfigError(Concat("config key '", key, "': policy '", policy,
                             "' is not allowed; expected spn (standard actor) or npn "
                             "(neuromodulated actor)"));
  }
}

}  // namespace

const Schema<PearlExperimentOptions>& PearlExperimentSchema() {
  using O = PearlExperimentOptions;
  static const auto* schema =
      &(new Schema<O>)
           ->Add("kind", &O::kind, "experiment kind", OneOf({"pearl"}))
           .Add("experiment", &O::experiment, "experiment name (runs/<name> by default)")
           .Add("preset", &O::preset, "Table 4.3 settings of this environment",
                OneOf({"point-robot", "cheetah-dir", "cheetah-vel"}))
           .Add("methods", &O::methods, "policies: spn (standard actor), npn (NM actor)")
           .Add("against", &O::against, "reference policy of the significance tests",
                OneOf(kPolicies))
           .Add("iterations", &O::iterations, "training iterations", InRange<int64_t>(1, kMax))
           .Add("eval_every", &O::eval_every, "iterations between test-task evaluations",
                InRange<int64_t>(1, kMax))
           .Add("checkpoint_every", &O::checkpoint_every, "iterations between checkpoints",
                InRange<int64_t>(1, kMax))
           .Add("meta_test_trajectories", &O::meta_test_trajectories,
                "trajectories per test task in the final meta-test", InRange<int64_t>(1, 100000))
           .Add("pearl", &O::pearl, "PEARL options over the preset (see docs/pearl.md)")
           .Add("reference", &O::reference, "the thesis's figures (informational)")
           .Validate([](const O& o, const std::string& prefix) {
             if (o.methods.empty()) {
               throw ConfigError(
                   Concat("config key '", prefix, "methods': empty; expected a list of spn, npn"));
             }
             for (size_t i = 0; i < o.methods.size(); ++i) {
               CheckPolicy(o.methods[i], prefix + "methods");
               if (std::count(o.methods.begin(), o.methods.end(), o.methods[i]) > 1) {
                 throw ConfigError(Concat("config key '", prefix, "methods': '", o.methods[i],
                                          "' is listed twice"));
               }
             }
             if (!o.pearl.is_object()) {
               throw ConfigError(Concat("config key '", prefix, "pearl': expected a mapping"));
             }
             if (o.pearl.contains("policy")) {
               throw ConfigError(Concat("config key '", prefix,
                                        "pearl.policy' is not allowed; the policy is the "
                                        "method (methods: [spn, npn], or --policy spn,npn)"));
             }
             if (o.pearl.contains("num_iterations")) {
               throw ConfigError(Concat("config key '", prefix,
                                        "pearl.num_iterations' is not allowed; set "
                                        "'iterations' (or --iterations N)"));
             }
           });
  return *schema;
}

PearlOptions PearlRunOptions(const PearlExperimentOptions& experiment, const std::string& policy) {
  CheckPolicy(policy, "methods");
  const PearlOptions preset = PearlPreset(experiment.preset);
  Json pearl = experiment.pearl;
  // The environment config merges over the preset's (which selects PEARL's task set).
  if (pearl.contains("env_config") && pearl["env_config"].is_object() &&
      preset.env_config.is_object()) {
    Json merged = preset.env_config;
    merged.merge_patch(pearl["env_config"]);
    pearl["env_config"] = merged;
  }
  PearlOptions o = PearlSchema().Parse(pearl, preset, "pearl.");
  o.policy = policy;
  o.num_iterations = experiment.iterations;
  return o;
}

Json ResolvePearlExperiment(const Json& config) {
  Json tree = config;
  if (tree.is_object()) tree.erase("_config_root");
  const PearlExperimentOptions experiment = PearlExperimentSchema().Parse(tree);
  const PearlOptions base = PearlRunOptions(experiment, experiment.methods.front());
  // The environment must build with the run's config (e.g. a negative frame skip is a config
  // error here, before anything is written) and carry PEARL's task set.
  {
    Json env_config = base.env_config.is_null() ? Json::object() : base.env_config;
    env_config["task_index"] = 0;
    try {
      const auto e = env::MakeEnvironment(base.env, env_config);
      if (!e->Describe().contains("num_tasks")) {
        throw ConfigError(Concat("config key 'pearl.env_config': environment '", base.env,
                                 "' has no PEARL task set (set task_set: pearl)"));
      }
    } catch (const ConfigError& e) {
      const std::string what = e.what();
      throw ConfigError(
          what.find("pearl.") == std::string::npos
              ? Concat(what, " (in 'pearl.env_config' of environment '", base.env, "')")
              : what);
    }
  }
  Json resolved = PearlExperimentSchema().ToJson(experiment);
  Json pearl = PearlSchema().ToJson(base);
  pearl.erase("policy");
  pearl.erase("num_iterations");
  resolved["pearl"] = pearl;
  Json methods = Json::object();
  for (const auto& m : experiment.methods) {
    methods[m] = PearlSchema().ToJson(PearlRunOptions(experiment, m));
  }
  resolved["resolved_methods"] = methods;
  return resolved;
}

}  // namespace neuromod::metarl
