// Experiments: named, YAML-described runs that `neuromod run <name|file.yaml>` executes.
//
// An experiment config names its `kind` (e.g. "curriculum" for the Chapter 5 lifelong curricula;
// the Chapter 4 meta-RL and Chapter 3 evolution systems add their own kinds), and each kind
// registers a runner. Built-in experiments (ct8, ct12, ct8-multidepth, mg10, ...) are YAML files
// under configs/experiments/, registered here with a summary so `neuromod list` shows them.
#ifndef NEUROMOD_LIFELONG_EXPERIMENT_H_
#define NEUROMOD_LIFELONG_EXPERIMENT_H_

#include <functional>
#include <string>
#include <vector>

#include "neuromod/core/config.h"
#include "neuromod/core/files.h"
#include "neuromod/core/registry.h"

namespace neuromod::lifelong {

// What the user asked for on the command line, common to every experiment kind.
struct RunRequest {
  std::string out_dir;
  std::vector<std::string> methods;  // empty: the experiment's default list
  std::vector<uint64_t> seeds;
  int threads = 1;  // runs executed in parallel, one intra-op thread each
  bool quiet = false;
  ExistingDirectory existing = ExistingDirectory::kRefuse;
  bool eval_only = false;  // reload trained checkpoints and evaluate only
};

struct ExperimentKind {
  std::string name;
  std::string summary;
  // Validates `config` (the whole experiment tree) and returns it fully resolved.
  std::function<Json(const Json& config)> resolve;
  // Runs the experiment; returns the process exit status.
  std::function<int(const Json& resolved_config, const RunRequest& request)> run;
};

struct ExperimentType {
  std::string name;
  std::string summary;
  std::string config_file;  // relative to the config root, e.g. "experiments/ct8.yaml"
};

using ExperimentKindRegistry = Registry<ExperimentKind>;
using ExperimentRegistry = Registry<ExperimentType>;

struct ExperimentKindRegistrar {
  explicit ExperimentKindRegistrar(ExperimentKind kind) {
    ExperimentKindRegistry::Global().Register(std::move(kind));
  }
};
struct ExperimentRegistrar {
  explicit ExperimentRegistrar(ExperimentType type) {
    ExperimentRegistry::Global().Register(std::move(type));
  }
};

}  // namespace neuromod::lifelong

#define NEUROMOD_REGISTER_EXPERIMENT_KIND(kind_expr)                   \
  namespace {                                                          \
  const ::neuromod::lifelong::ExperimentKindRegistrar NEUROMOD_CONCAT( \
      neuromod_experiment_kind_registrar_, __LINE__)(kind_expr);       \
  }
#define NEUROMOD_REGISTER_EXPERIMENT(type_expr)                                                   \
  namespace {                                                                                     \
  const ::neuromod::lifelong::ExperimentRegistrar NEUROMOD_CONCAT(neuromod_experiment_registrar_, \
                                                                  __LINE__)(type_expr);           \
  }

#endif  // NEUROMOD_LIFELONG_EXPERIMENT_H_
