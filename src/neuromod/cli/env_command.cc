// `neuromod env <name>`: inspect, step, render and dump one environment (docs/cli.md).
#include <iostream>
#include <memory>
#include <sstream>

#include "neuromod/cli/cli_util.h"
#include "neuromod/cli/commands.h"
#include "neuromod/cli/render_observations.h"
#include "neuromod/core/config_io.h"
#include "neuromod/core/files.h"
#include "neuromod/core/strings.h"
#include "neuromod/env/registry.h"

namespace neuromod::cli {
namespace {

// One action per list entry: an index for a discrete space, a vector for a Box.
struct ParsedAction {
  int64_t index = 0;
  std::vector<float> values;
  Json ToJson(bool discrete) const { return discrete ? Json(index) : Json(values); }
};

[[noreturn]] void BadActions(const std::string& item, const std::string& what) {
  throw UsageError("--actions: '" + item + "' " + what);
}

float ParseFloat(const std::string& item, const std::string& whole) {
  size_t used = 0;
  float v = 0;
  try {
    v = std::stof(item, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (item.empty() || used != item.size()) {
    BadActions(whole,
               "is not a number list; write a continuous action as x;y (components "
               "separated by ';', actions by ',') or as JSON [[x, y], ...]");
  }
  return v;
}

// "0,1,2" (discrete), "0.1;0.2,0;-0.1" (Box: ';' between components) or JSON
// [0, 1] / [[0.1, 0.2], [0, -0.1]]. Every action is checked against the action space.
std::vector<ParsedAction> ParseActionList(const std::string& text, const env::Space& space,
                                          const std::string& env_name) {
  std::vector<ParsedAction> actions;
  if (text.empty()) return actions;
  const bool discrete = space.is_discrete();
  if (text.front() == '[') {
    Json list;
    try {
      list = Json::parse(text);
    } catch (const Json::exception&) {
      BadActions(text, "is not valid JSON");
    }
    if (!list.is_array()) BadActions(text, "must be a JSON list of actions");
    for (const auto& a : list) {
      ParsedAction p;
      if (discrete) {
        if (!a.is_number_integer()) BadActions(a.dump(), "is not an action index");
        p.index = a.get<int64_t>();
      } else {
        if (!a.is_array()) BadActions(a.dump(), "is not a list of numbers");
        for (const auto& v : a) {
          if (!v.is_number()) BadActions(a.dump(), "is not a list of numbers");
          p.values.push_back(v.get<float>());
        }
      }
      actions.push_back(std::move(p));
    }
  } else {
    for (const auto& item : Split(text, ',')) {
      ParsedAction p;
      if (discrete) {
        size_t used = 0;
        long long value = 0;
        try {
          value = std::stoll(item, &used);
        } catch (const std::exception&) {
          used = 0;
        }
        if (item.empty() || used != item.size()) {
          BadActions(item,
                     "is not an integer; expected a comma-separated list of action indices "
                     "such as 0,1,2");
        }
        p.index = value;
      } else {
        for (const auto& component : Split(item, ';'))
          p.values.push_back(ParseFloat(component, item));
      }
      actions.push_back(std::move(p));
    }
  }
  for (size_t k = 0; k < actions.size(); ++k) {
    const auto& a = actions[k];
    if (discrete && (a.index < 0 || a.index >= space.n)) {
      throw UsageError("--actions: action " + std::to_string(a.index) + " is out of range for '" +
                       env_name + "'; valid actions are 0.." + std::to_string(space.n - 1));
    }
    if (!discrete) {
      if (const std::string why = space.Explain(a.values); !why.empty()) {
        throw UsageError("--actions: action " + std::to_string(k) + " of '" + env_name +
                         "': " + why + " (the action space is " + space.ToJson().dump() + ")");
      }
    }
  }
  return actions;
}

Json ObservationJson(const env::Space& space, std::span<const std::byte> obs) {
  Json out = Json::array();
  if (space.dtype == env::DType::kUInt8) {
    for (auto b : obs) out.push_back(static_cast<int>(b));
  } else {
    const auto* f = reinterpret_cast<const float*>(obs.data());
    for (size_t i = 0; i < obs.size() / 4; ++i) out.push_back(f[i]);
  }
  return out;
}

// Nests a flat list into `shape` (row-major).
Json Nest(const Json& flat, const std::vector<int64_t>& shape, size_t dim, size_t& offset) {
  if (dim == shape.size()) return flat[offset++];
  Json out = Json::array();
  for (int64_t i = 0; i < shape[dim]; ++i) out.push_back(Nest(flat, shape, dim + 1, offset));
  return out;
}

}  // namespace

int EnvCommand(const Args& args) {
  if (args.empty() || args[0].starts_with("-")) {
    if (!args.empty() && (args[0] == "--help" || args[0] == "-h")) {
      std::cout << "Usage: neuromod env <name> [--info | --actions a,b,... --jsonl | --render "
                   "FILE.png | --dump-observations FILE.json] [--set key=value]... [--config "
                   "FILE.yaml] [--seed S] [env options]\nEnvironments:";
      for (const auto& n : env::EnvironmentRegistry::Global().Names()) std::cout << " " << n;
      std::cout << "\n`neuromod env <name> --help` lists an environment's options.\n";
      return 0;
    }
    throw UsageError("missing environment name; usage: neuromod env <name> [options]");
  }
  const std::string name = args[0];
  const env::EnvironmentType& type = env::EnvironmentRegistry::Global().Get(name, "environment");

  CLI::App app("Inspect, step, render or dump the '" + name + "' environment.", "env " + name);
  bool info = false, jsonl = false, with_obs = false;
  std::string actions_text, render_path, dump_path, config_path, seed_text;
  std::vector<std::string> sets;
  bool actions_given = false;
  app.add_flag("--info", info, "print one JSON object describing the instance");
  auto* actions_opt = app.add_option(
      "--actions", actions_text,
      "actions to apply after reset (JSONL out): 0,1,2; continuous x;y,x;y; or JSON");
  app.add_flag("--jsonl", jsonl, "print one JSON object per step (with --actions)");
  app.add_flag("--with-obs", with_obs, "include each step's observation in the JSONL records");
  app.add_option("--render", render_path, "write a PNG of the distinct observations");
  app.add_option("--dump-observations", dump_path,
                 "write every observation tensor the environment can emit as JSON");
  app.add_option("--config", config_path, "YAML config file for the environment");
  app.add_option("--set", sets, "override a config key: key.path=value (repeatable)");
  app.add_option("--seed", seed_text, "reset seed in [0, 2^64-1] (default 0)");
  std::vector<std::string> alias_values(type.cli_options.size());
  std::vector<CLI::Option*> alias_opts;
  for (size_t i = 0; i < type.cli_options.size(); ++i) {
    const auto& o = type.cli_options[i];
    const std::string flag = o.flag.starts_with("--") ? o.flag : "--" + o.flag;
    alias_opts.push_back(
        app.add_option(flag, alias_values[i], o.help + " (config key " + o.config_key + ")"));
  }
  std::vector<std::string> rest(args.begin() + 1, args.end());
  if (int code = ParseOrExitCode(app, rest); code >= 0) return code;
  actions_given = actions_opt->count() > 0;

  for (const char* flag : {"--config", "--seed", "--render", "--dump-observations"}) {
    const CLI::Option* option = app.get_option(flag);
    if (option->count() > 0 && option->as<std::string>().empty()) {
      throw UsageError(std::string(flag) + ": the value is empty");
    }
  }
  Json config = Json::object();
  if (!config_path.empty()) config = LoadYamlFile(config_path);
  if (config.is_null()) config = Json::object();
  if (!config.is_object()) {
    throw ConfigError("config file '" + config_path + "' holds " + internal::TypeName(config) +
                      "; expected a mapping of config keys");
  }
  for (size_t i = 0; i < alias_opts.size(); ++i) {
    if (alias_opts[i]->count() == 0) continue;
    internal::Assign(config, internal::SplitPath(type.cli_options[i].config_key),
                     ParseYaml(alias_values[i], type.cli_options[i].flag));
  }
  ApplyOverrides(config, sets);
  const uint64_t seed = seed_text.empty() ? 0 : ParseSeedOption(seed_text, "--seed");
  std::unique_ptr<env::Environment> instance = type.factory(config);
  const env::Space& obs_space = instance->observation_space();
  const env::Space& act_space = instance->action_space();
  std::vector<std::byte> obs(obs_space.bytes());

  if (!info && !actions_given && render_path.empty() && dump_path.empty()) {
    throw UsageError(
        "nothing to do; pass --info, --actions ... --jsonl, --render FILE.png or "
        "--dump-observations FILE.json");
  }
  instance->Reset(seed, obs);

  if (info) {
    Json out = Json::object();
    out["name"] = name;
    out["observation_shape"] = obs_space.shape;
    out["observation_dtype"] = env::DTypeName(obs_space.dtype);
    if (act_space.is_discrete()) {
      out["num_actions"] = act_space.n;
    } else {
      out["action_dim"] = act_space.numel();
      out["action_space"] = act_space.ToJson();
    }
    const auto max_steps = instance->max_episode_steps();
    out["max_episode_steps"] = max_steps ? Json(*max_steps) : Json(nullptr);
    const Json described = instance->Describe();  // keep alive: items() is a view
    for (const auto& [k, v] : described.items()) out[k] = v;
    out["config"] = type.resolve(config);
    std::cout << out.dump() << "\n";
  }

  if (actions_given) {
    const auto actions = ParseActionList(actions_text, act_space, name);
    const bool discrete = act_space.is_discrete();
    int64_t t = 0;
    bool episode_over = false;
    for (const auto& a : actions) {
      if (episode_over) {
        instance->Reset(obs);  // auto-reset, continuing the environment's random stream
        t = 0;
      }
      const env::StepResult r = instance->Step(
          discrete ? env::Action::Discrete(a.index) : env::Action::Continuous(a.values), obs);
      Json rec = {{"t", t},
                  {"action", a.ToJson(discrete)},
                  {"reward", r.reward},
                  {"terminated", r.terminated},
                  {"truncated", r.truncated},
                  {"state", std::string(instance->state_name())}};
      if (with_obs) rec["obs"] = ObservationJson(obs_space, obs);
      std::cout << rec.dump() << "\n";
      ++t;
      episode_over = r.done();
    }
  }

  if (!render_path.empty() || !dump_path.empty()) {
    const auto observations = instance->DistinctObservations();
    if (observations.empty()) {
      throw RuntimeFailure("environment '" + name + "' cannot enumerate its observations");
    }
    if (!render_path.empty()) RenderObservations(*instance, observations, render_path);
    if (!dump_path.empty()) {
      Json out = Json::array();
      for (const auto& o : observations) {
        Json flat = Json::array();
        for (auto p : o.pixels) flat.push_back(static_cast<int>(p));
        for (auto v : o.values) flat.push_back(v);
        size_t offset = 0;
        const bool nestable = static_cast<int64_t>(flat.size()) == obs_space.numel();
        out.push_back(nestable ? Nest(flat, obs_space.shape, 0, offset) : flat);
      }
      WriteFileAtomic(dump_path, out.dump() + "\n");
    }
  }
  return 0;
}

}  // namespace neuromod::cli
