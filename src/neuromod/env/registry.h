// The environment registry: every environment registers itself by name with typed metadata, its
// configuration schema (defaults declared next to the environment) and a factory. `neuromod list`
// and `neuromod env <name>` read it, and the conformance suite runs on every entry.
//
// Adding an environment = adding its folder under envs/ and, in its .cc:
//   NEUROMOD_REGISTER_ENVIRONMENT(MakeMyEnvType());
#ifndef NEUROMOD_ENV_REGISTRY_H_
#define NEUROMOD_ENV_REGISTRY_H_

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "neuromod/core/config.h"
#include "neuromod/core/registry.h"
#include "neuromod/env/environment.h"

namespace neuromod::env {

// A CLI shortcut `--flag VALUE` for a config key (e.g. --depth for graph_shape.depth).
struct CliOption {
  std::string flag;
  std::string config_key;
  std::string help;
};

struct EnvironmentType {
  std::string name;
  std::string summary;
  std::string action_kind;  // "discrete" or "continuous"
  std::vector<CliOption> cli_options;
  // The fully resolved default config.
  std::function<Json()> default_config;
  // Every valid config key path.
  std::function<std::vector<std::string>()> config_keys;
  // Validates `config` (unknown keys and bad values throw ConfigError) and builds an instance.
  std::function<std::unique_ptr<Environment>(const Json& config)> factory;
  // Resolves `config` against defaults: the config a factory call with it would use.
  std::function<Json(const Json& config)> resolve;
  // Named configurations a user can start from (the reference's shipped configs), relative to
  // configs/envs/<name>/; used by the conformance suite to cover every shipped variant.
  std::vector<std::string> shipped_configs;
};

using EnvironmentRegistry = Registry<EnvironmentType>;

// Builds an instance of registered environment `name` from `config` (throws UsageError for an
// unknown name, ConfigError for a bad config).
std::unique_ptr<Environment> MakeEnvironment(const std::string& name, const Json& config = {});

// Builds an EnvironmentType from a schema'd options struct and a constructor taking it.
template <class Options, class Env>
EnvironmentType MakeEnvironmentType(std::string name, std::string summary, std::string action_kind,
                                    const Schema<Options>& schema,
                                    std::vector<CliOption> cli_options = {}) {
  EnvironmentType t;
  t.name = std::move(name);
  t.summary = std::move(summary);
  t.action_kind = std::move(action_kind);
  t.cli_options = std::move(cli_options);
  t.default_config = [&schema]() { return schema.ToJson(Options{}); };
  t.config_keys = [&schema]() { return schema.Keys(); };
  t.factory = [&schema](const Json& config) -> std::unique_ptr<Environment> {
    return std::make_unique<Env>(schema.Parse(config));
  };
  t.resolve = [&schema](const Json& config) { return schema.ToJson(schema.Parse(config)); };
  return t;
}

struct EnvironmentRegistrar {
  explicit EnvironmentRegistrar(EnvironmentType type) {
    EnvironmentRegistry::Global().Register(std::move(type));
  }
};

}  // namespace neuromod::env

#define NEUROMOD_REGISTER_ENVIRONMENT(type_expr)                                       \
  namespace {                                                                          \
  const ::neuromod::env::EnvironmentRegistrar NEUROMOD_CONCAT(neuromod_env_registrar_, \
                                                              __COUNTER__)(type_expr); \
  }

#endif  // NEUROMOD_ENV_REGISTRY_H_
