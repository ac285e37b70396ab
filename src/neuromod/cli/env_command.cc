// `neuromod env <name>`: inspect, step, render and dump one environment (CONTRACT.md).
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

std::vector<int64_t> ParseActionList(const std::string& text) {
  std::vector<int64_t> actions;
  if (text.empty()) return actions;
  for (const auto& item : Split(text, ',')) {
    size_t used = 0;
    long long value = 0;
    try {
      value = std::stoll(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (item.empty() || used != item.size()) {
      throw UsageError("--actions: '" + item + "' is not an integer; expected a comma-separated " +
                       "list of action indices such as 0,1,2");
    }
    actions.push_back(value);
  }
  return actions;
}

// Box action spaces: `--actions "v,v,...;v,v,..."`, one vector of `dim` numbers per step.
std::vector<std::vector<float>> ParseVectorActionList(const std::string& text, int64_t dim) {
  std::vector<std::vector<float>> actions;
  for (const auto& vector_text : Split(text, ';')) {
    if (vector_text.empty()) continue;
    std::vector<float> values;
    for (const auto& item : Split(vector_text, ',')) {
      size_t used = 0;
      float value = 0;
      try {
        value = std::stof(item, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (item.empty() || used != item.size()) {
        throw UsageError("--actions: '" + item + "' is not a number; continuous actions are " +
                         std::to_string(dim) + " comma-separated numbers each, separated by ';'");
      }
      values.push_back(value);
    }
    if (static_cast<int64_t>(values.size()) != dim) {
      throw UsageError("--actions: '" + vector_text + "' has " + std::to_string(values.size()) +
                       " values; this environment's actions have " + std::to_string(dim));
    }
    actions.push_back(std::move(values));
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
  bool info = false, jsonl = false, with_obs = false, quiet = false;
  std::string actions_text, render_path, dump_path, config_path;
  std::vector<std::string> sets;
  uint64_t seed = 0;
  bool actions_given = false;
  app.add_flag("--info", info, "print one JSON object describing the instance");
  auto* actions_opt = app.add_option("--actions", actions_text,
                                     "comma-separated actions to apply after reset (JSONL out)");
  app.add_flag("--jsonl", jsonl, "print one JSON object per step (with --actions)");
  app.add_flag("--with-obs", with_obs, "include each step's observation in the JSONL records");
  app.add_option("--render", render_path, "write a PNG of the distinct observations");
  app.add_option("--dump-observations", dump_path,
                 "write every observation tensor the environment can emit as JSON");
  app.add_option("--config", config_path, "YAML config file for the environment");
  app.add_option("--set", sets, "override a config key: key.path=value (repeatable)");
  app.add_option("--seed", seed, "reset seed (default 0)");
  app.add_flag("--quiet", quiet, "no progress output");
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

  Json config = Json::object();
  if (!config_path.empty()) config = LoadYamlFile(config_path);
  if (config.is_null()) config = Json::object();
  for (size_t i = 0; i < alias_opts.size(); ++i) {
    if (alias_opts[i]->count() == 0) continue;
    internal::Assign(config, internal::SplitPath(type.cli_options[i].config_key),
                     ParseYaml(alias_values[i], type.cli_options[i].flag));
  }
  ApplyOverrides(config, sets);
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
    }
    const auto max_steps = instance->max_episode_steps();
    out["max_episode_steps"] = max_steps ? Json(*max_steps) : Json(nullptr);
    const Json described = instance->Describe();  // keep alive: items() is a view
    for (const auto& [k, v] : described.items()) out[k] = v;
    out["config"] = type.resolve(config);
    std::cout << out.dump() << "\n";
  }

  if (actions_given) {
    // Discrete spaces: indices; box spaces: vectors (one Json per step for the records).
    std::vector<env::Action> actions;
    std::vector<Json> action_json;
    std::vector<std::vector<float>> vectors;
    if (act_space.is_discrete()) {
      for (int64_t a : ParseActionList(actions_text)) {
        if (a < 0 || a >= act_space.n) {
          throw UsageError("--actions: action " + std::to_string(a) + " is out of range for '" +
                           name + "'; valid actions are 0.." + std::to_string(act_space.n - 1));
        }
        actions.push_back(env::Action::Discrete(a));
        action_json.emplace_back(a);
      }
    } else {
      vectors = ParseVectorActionList(actions_text, act_space.numel());
      for (const auto& v : vectors) {
        actions.push_back(env::Action::Continuous(v));
        action_json.emplace_back(v);
      }
    }
    int64_t t = 0;
    bool episode_over = false;
    for (size_t i = 0; i < actions.size(); ++i) {
      if (episode_over) {
        instance->Reset(obs);  // auto-reset, continuing the environment's random stream
        t = 0;
      }
      const env::StepResult r = instance->Step(actions[i], obs);
      Json rec = {{"t", t},
                  {"action", action_json[i]},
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
