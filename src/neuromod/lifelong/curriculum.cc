#include "neuromod/lifelong/curriculum.h"

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <set>

#include "neuromod/core/config_io.h"
#include "neuromod/core/strings.h"
#include "neuromod/env/registry.h"
#include "neuromod/lifelong/agent.h"

namespace neuromod::lifelong {

namespace {

// `reference:` is optional; when present every figure is a [mean, half-width] pair.
void ValidateReference(const Json& r, const std::string& key) {
  if (r.is_null()) return;
  auto fail = [&](const std::string& what) {
    throw ConfigError("config key '" + key + "': " + what +
                      "; expected {source: text, methods: {method: {total_eval: [mean, ci], "
                      "forward_transfer: [mean, ci]}}}");
  };
  if (!r.is_object() || !r.contains("methods") || !r["methods"].is_object()) {
    fail("malformed");
  }
  if (r.contains("source") && !r["source"].is_string()) fail("'source' is not text");
  for (const auto& [method, figures] : r["methods"].items()) {
    if (!figures.is_object()) fail("'" + method + "' is not a mapping");
    for (const auto& [metric, pair] : figures.items()) {
      if (metric != "total_eval" && metric != "forward_transfer") {
        fail("unknown figure '" + method + "." + metric + "'");
      }
      if (!pair.is_array() || pair.size() != 2 || !pair[0].is_number() || !pair[1].is_number()) {
        fail("'" + method + "." + metric + "' is not [mean, ci]");
      }
    }
  }
}

}  // namespace

const Schema<CurriculumOptions>& CurriculumSchema() {
  using O = CurriculumOptions;
  static const auto* s =
      &(new Schema<O>)
           ->Add("experiment", &O::experiment, "experiment name")
           .Add("kind", &O::kind, "experiment kind", OneOf({"curriculum"}))
           .Add("summary", &O::summary, "one-line description")
           .Add("methods", &O::methods, "methods run by default (--method overrides)")
           .Add("label_dim", &O::label_dim, "one-hot task label size appended to observations",
                AtLeast(0))
           .Add("steps_per_task", &O::steps_per_task, "environment steps per task",
                AtLeast<int64_t>(1))
           .Add("num_workers", &O::num_workers, "environment copies stepped per iteration",
                AtLeast(1))
           .Add("eval_interval", &O::eval_interval, "training iterations between evaluations",
                AtLeast(1))
           .Add("eval_episodes", &O::eval_episodes, "greedy episodes per task per evaluation",
                AtLeast(1))
           .Add("eval_max_episode_steps", &O::eval_max_episode_steps,
                "cap on an evaluation episode's length", AtLeast(1))
           .Add("checkpoint_interval", &O::checkpoint_interval,
                "iterations between mid-task checkpoints (0: task boundaries only)", AtLeast(0))
           .Add("against", &O::against, "reference method for significance tests in the report")
           .Add("analysis_task", &O::analysis_task,
                "task whose start-of-training action probabilities are recorded (-1: none)",
                AtLeast(-1))
           .Add("tasks", &O::tasks, "the task list")
           .Add("agent", &O::agent, "config merged into every method's defaults")
           .Add("method_overrides", &O::method_overrides, "per-method config overrides")
           .Add("reference", &O::reference,
                "the thesis's figures: {source, methods: {m: {total_eval: [mean, ci], "
                "forward_transfer: [mean, ci]}}}")
           .Validate([](const O& o, const std::string& prefix) {
             if (!o.tasks.is_array() || o.tasks.empty()) {
               throw ConfigError("config key '" + prefix + "tasks': expected a non-empty list");
             }
             if (!o.agent.is_object()) {
               throw ConfigError("config key '" + prefix + "agent': expected a mapping");
             }
             if (!o.method_overrides.is_object()) {
               throw ConfigError("config key '" + prefix + "method_overrides': expected a mapping");
             }
             ValidateReference(o.reference, prefix + "reference");
             for (const auto& m : o.methods) MethodRegistry::Global().Get(m, "method");
             if (!o.against.empty() && !MethodRegistry::Global().Contains(o.against)) {
               throw ConfigError("config key '" + prefix + "against': value '" + o.against +
                                 "' is not a method; expected one of: " +
                                 Join(MethodRegistry::Global().Names(), ", "));
             }
             for (auto it = o.method_overrides.begin(); it != o.method_overrides.end(); ++it) {
               MethodRegistry::Global().Get(it.key(), "method");
             }
           });
  return *s;
}

std::vector<TaskSpec> ParseTasks(const Json& tasks, const std::string& config_root, int label_dim) {
  std::vector<TaskSpec> out;
  static const std::set<std::string> kKeys = {"name", "env", "config", "set", "label"};
  for (size_t i = 0; i < tasks.size(); ++i) {
    const Json& t = tasks[i];
    const std::string where = "config key 'tasks[" + std::to_string(i) + "]";
    if (!t.is_object()) throw ConfigError(where + "': expected a mapping");
    for (auto it = t.begin(); it != t.end(); ++it) {
      if (!kKeys.contains(it.key())) {
        throw ConfigError(where + "." + it.key() +
                          "': unknown key; valid keys: config, env, label, name, set");
      }
    }
    if (!t.contains("env") || !t["env"].is_string()) {
      throw ConfigError(where + ".env': expected a registered environment name");
    }
    TaskSpec spec;
    spec.env = t["env"].get<std::string>();
    const auto& type = env::EnvironmentRegistry::Global().Get(spec.env, "environment");
    Json config = Json::object();
    if (t.contains("config")) {
      if (t["config"].is_string()) {
        std::filesystem::path p(t["config"].get<std::string>());
        if (p.is_relative()) p = std::filesystem::path(config_root) / "envs" / p;
        config = LoadYamlFile(p.string());
      } else if (t["config"].is_object()) {
        config = t["config"];
      } else {
        throw ConfigError(where + ".config': expected a file name or a mapping");
      }
    }
    if (t.contains("set")) {
      if (!t["set"].is_object()) throw ConfigError(where + ".set': expected a mapping");
      MergeInto(config, t["set"]);
    }
    try {
      spec.env_config = type.resolve(config);
    } catch (const ConfigError& e) {
      throw ConfigError(where + "': " + e.what());
    }
    if (!t.contains("label") || !t["label"].is_number_integer()) {
      throw ConfigError(where + ".label': expected an integer label index");
    }
    // Range-checked in 64 bits before narrowing: -4294967296 must not wrap to label 0.
    const int64_t label = t["label"].is_number_unsigned()
                              ? static_cast<int64_t>(std::min<uint64_t>(t["label"].get<uint64_t>(),
                                                                        uint64_t{INT64_MAX}))
                              : t["label"].get<int64_t>();
    const int64_t max_label =
        label_dim > 0 ? int64_t{label_dim} - 1 : int64_t{std::numeric_limits<int>::max()};
    if (label < 0 || label > max_label) {
      throw ConfigError(where + ".label': value " + t["label"].dump() +
                        " is not allowed; expected a value in [0, " + std::to_string(max_label) +
                        "]");
    }
    spec.label = static_cast<int>(label);
    if (t.contains("name") && (!t["name"].is_string() || t["name"].get<std::string>().empty())) {
      throw ConfigError(where + ".name': expected a non-empty string");
    }
    spec.name = t.contains("name") ? t["name"].get<std::string>() : "task" + std::to_string(i);
    // Names head eval.csv columns, which are read back line by line: no newlines or other
    // control characters.
    for (const char c : spec.name) {
      if (static_cast<unsigned char>(c) < 0x20 || c == 0x7F) {
        throw ConfigError(where + ".name': " + Json(spec.name).dump() +
                          " holds a control character; expected a name on one line");
      }
    }
    for (const auto& earlier : out) {
      if (earlier.name == spec.name) {
        throw ConfigError(where + ".name': '" + spec.name +
                          "' is already the name of an earlier task; task names must be unique");
      }
    }
    out.push_back(std::move(spec));
  }
  return out;
}

Json MethodConfig(const CurriculumOptions& options, const std::string& method) {
  const auto& type = MethodRegistry::Global().Get(method, "method");
  Json config = type.default_config ? type.default_config() : Json::object();
  if (config.is_null()) config = Json::object();
  MergeInto(config, options.agent);
  if (options.method_overrides.contains(method)) {
    MergeInto(config, options.method_overrides[method]);
  }
  return config;
}

}  // namespace neuromod::lifelong
