// The penna-compare experiment's schema and resolution (penna_compare.h).
#include <filesystem>
#include <sstream>

#include "neuromod/core/config_io.h"
#include "neuromod/core/files.h"
#include "neuromod/env/registry.h"
#include "neuromod/systems/metarl/metarl_config.h"
#include "neuromod/systems/penna/penna_compare.h"
#include "neuromod/systems/penna/penna_experiment.h"

namespace neuromod::systems::penna {
namespace {

const std::vector<std::string>& AllMethods() {
  static const std::vector<std::string> m = {"penna", "maml", "cavia", "rl2", "rl2-extra"};
  return m;
}

const Schema<rl::RecurrentPpoOptions>& RecurrentPpoSchema() {
  using P = rl::RecurrentPpoOptions;
  static const auto* s =
      &(new Schema<P>)
           ->Add("gamma", &P::gamma, "discount over a whole trial", InRange(0.0, 1.0))
           .Add("gae_lambda", &P::gae_lambda, "GAE λ", InRange(0.0, 1.0))
           .Add("clip", &P::clip, "PPO ratio clip ε", InRange(0.0, 1.0))
           .Add("entropy_weight", &P::entropy_weight, "entropy bonus weight", AtLeast(0.0))
           .Add("value_loss_weight", &P::value_loss_weight, "value loss weight", AtLeast(0.0))
           .Add("learning_rate", &P::learning_rate, "Adam learning rate", Positive())
           .Add("adam_eps", &P::adam_eps, "Adam ε", Positive())
           .Add("epochs", &P::epochs, "PPO epochs per rollout", AtLeast(1))
           .Add("minibatches", &P::minibatches, "groups of streams per epoch", AtLeast(1))
           .Add("gradient_clip", &P::gradient_clip, "global gradient-norm clip", Positive());
  return *s;
}

const Schema<CompareRl2>& Rl2Schema() {
  using R = CompareRl2;
  static const auto* s =
      &(new Schema<R>)
           ->Add("episodes", &R::episodes, "training episodes per run", AtLeast(int64_t{1}))
           .Add("streams", &R::streams, "trials played side by side", AtLeast(int64_t{1}))
           .Add("rollout_steps", &R::rollout_steps, "steps per stream per PPO update",
                AtLeast(int64_t{1}))
           .Add("hidden_size", &R::hidden_size, "GRU units", AtLeast(int64_t{1}))
           .Add("log_every", &R::log_every, "episodes per curve point", AtLeast(int64_t{1}))
           .AddSection("ppo", &R::ppo, RecurrentPpoSchema(), "recurrent PPO");
  return *s;
}

Json LoadEnvConfig(const Json& env_config, const std::string& config_root) {
  Json tree = env_config;
  if (tree.is_string()) {
    std::filesystem::path p(tree.get<std::string>());
    if (p.is_relative()) p = std::filesystem::path(config_root) / "envs" / p;
    if (!std::filesystem::is_regular_file(p)) {
      throw ConfigError("config key 'env_config': value \"" + env_config.get<std::string>() +
                        "\" is not a file (looked for " + p.string() + ")");
    }
    tree = LoadYamlFile(p.string());
  } else if (!tree.is_object()) {
    throw ConfigError("config key 'env_config': value " + env_config.dump() +
                      " is not allowed; expected a file name under configs/envs/ or a mapping");
  }
  try {
    return env::EnvironmentRegistry::Global().Get("ctgraph", "environment").resolve(tree);
  } catch (const ConfigError& error) {
    throw ConfigError(std::string("env_config: ") + error.what());
  }
}

Json Section(const Json& tree, const std::string& key) {
  if (!tree.is_object()) {
    throw ConfigError("config key '" + key + "': value " + tree.dump() +
                      " is not allowed; expected a mapping");
  }
  return tree;
}

}  // namespace

const Schema<PennaCompare>& PennaCompareSchema() {
  using C = PennaCompare;
  static const auto* s =
      &(new Schema<C>)
           ->Add("experiment", &C::experiment, "experiment name")
           .Add("summary", &C::summary, "one-line description")
           .Add("methods", &C::methods, "methods to run (penna, maml, cavia, rl2, rl2-extra)",
                Check<std::vector<std::string>>(
                    [](const std::vector<std::string>& m) -> std::optional<std::string> {
                      const std::string allowed =
                          "a non-empty list of: penna, maml, cavia, rl2, rl2-extra";
                      if (m.empty()) return allowed;
                      for (const auto& x : m) {
                        if (std::find(AllMethods().begin(), AllMethods().end(), x) ==
                            AllMethods().end()) {
                          return allowed;
                        }
                      }
                      return std::nullopt;
                    }))
           .Add("env_config", &C::env_config,
                "CT-graph config: a file under configs/envs/ or a mapping")
           .Add("episodes", &C::episodes, "episodes per trial", AtLeast(1))
           .Add("tasks", &C::tasks, "tasks (goals) per trial", AtLeast(1))
           .Add("penna", &C::penna, "the PENN-A run (penna experiment keys)")
           .Add("maml", &C::maml, "MAML's meta-training (metarl keys)")
           .Add("cavia", &C::cavia, "CAVIA's meta-training (metarl keys)")
           .Add("eval_every", &C::eval_every, "meta-iterations between trial evaluations",
                AtLeast(int64_t{1}))
           .Add("eval_trials", &C::eval_trials, "trials per MAML/CAVIA evaluation",
                AtLeast(int64_t{1}))
           .Add("adapt_every", &C::adapt_every,
                "episodes per MAML/CAVIA adaptation block within a trial", AtLeast(int64_t{1}))
           .AddSection("rl2", &C::rl2, Rl2Schema(), "RL² (both variants)")
           .Add("reference", &C::reference, "the thesis's claims, printed by the report")
           .Validate([](const C& c, const std::string& prefix) {
             if (c.episodes % c.adapt_every != 0) {
               throw ConfigError(internal::Concat("config key '", prefix, "adapt_every': value ",
                                                  c.adapt_every,
                                                  " is not allowed; expected a divisor of "
                                                  "episodes (",
                                                  c.episodes, ")"));
             }
           });
  return *s;
}

PennaCompare ParsePennaCompare(const Json& config) {
  Json tree = config;
  if (tree.is_object()) {
    tree.erase("kind");
    tree.erase("_config_root");
  }
  return PennaCompareSchema().Parse(tree);
}

Json ResolvePennaCompare(const Json& config, const std::string& config_root) {
  PennaCompare c = ParsePennaCompare(config);
  c.env_config = LoadEnvConfig(c.env_config, config_root);
  // PENN-A: its own schema, on the shared environment and trial length.
  {
    Json tree = Section(c.penna, "penna");
    tree["experiment"] = c.experiment;
    tree["methods"] = Json::array({"penna"});
    tree["env"] = "ctgraph";
    tree["env_config"] = c.env_config;
    tree["episodes"] = c.episodes;
    tree["tasks"] = c.tasks;
    tree["switch_rule"] = "ctgraph";
    try {
      c.penna = ResolvePennaExperiment(tree, config_root);
    } catch (const ConfigError& error) {
      throw ConfigError(std::string("penna: ") + error.what());
    }
  }
  // MAML and CAVIA: the metarl schema.
  for (auto [key, algorithm] : {std::pair{"maml", "maml"}, std::pair{"cavia", "cavia"}}) {
    Json& section = key == std::string("maml") ? c.maml : c.cavia;
    Json tree = Section(section, key);
    tree["env"] = "ctgraph";
    tree["env_config"] = c.env_config;
    tree["algorithm"] = algorithm;
    try {
      section = metarl::MetaRlSchema().ToJson(metarl::MetaRlSchema().Parse(tree));
    } catch (const ConfigError& error) {
      throw ConfigError(std::string(key) + ": " + error.what());
    }
  }
  Json resolved = PennaCompareSchema().ToJson(c);
  resolved["kind"] = "penna-compare";
  return resolved;
}

std::string CurveCsv(const std::vector<CurvePoint>& points) {
  std::ostringstream out;
  out.precision(17);
  out << "episodes,trial_reward,seconds\n";
  for (const auto& p : points) {
    out << p.episodes << ',' << p.trial_reward << ',' << p.seconds << '\n';
  }
  return out.str();
}

std::vector<CurvePoint> ReadCurveCsv(const std::string& path) {
  if (!FileExists(path)) throw RuntimeFailure(path + " does not exist");
  std::istringstream in(ReadFile(path));
  std::string line;
  if (!std::getline(in, line) || line != "episodes,trial_reward,seconds") {
    throw RuntimeFailure(path + ": unexpected header (not a penna-compare curve.csv)");
  }
  std::vector<CurvePoint> points;
  for (int number = 2; std::getline(in, line); ++number) {
    if (line.empty()) continue;
    std::istringstream cells(line);
    CurvePoint p;
    char comma1 = 0, comma2 = 0;
    if (!(cells >> p.episodes >> comma1 >> p.trial_reward >> comma2 >> p.seconds) ||
        comma1 != ',' || comma2 != ',') {
      throw RuntimeFailure(path + " line " + std::to_string(number) + ": expected 3 numbers");
    }
    points.push_back(p);
  }
  return points;
}

}  // namespace neuromod::systems::penna
