// Experiments: named, YAML-described runs that `neuromod run <name|file.yaml>` executes, and the
// experiment kinds that know how to resolve, run and report them.
//
// An experiment config names its `kind` — "curriculum" for the Chapter 5 lifelong curricula; the
// Chapter 4 meta-RL and Chapter 3 evolution systems register their own kinds — and each kind
// registers three functions: `resolve` validates the whole tree (every section, agents
// included) and returns it fully resolved, before anything is written; `run` executes the
// methods × seeds of a request into a run directory; `report` turns finished run directories
// into the thesis-style table (Markdown), DIR/report.md and DIR/plots/*.png. A kind also lists
// the `neuromod run` shortcuts it understands (e.g. --steps-per-task for curricula,
// --iterations for meta-RL, --generations/--population for evolution); the CLI refuses the
// others by name. Built-in experiments (ct8, mg10, ...) are YAML files under configs/experiments/,
// registered with a summary so `neuromod list` shows them.
#ifndef NEUROMOD_EXPERIMENT_EXPERIMENT_H_
#define NEUROMOD_EXPERIMENT_EXPERIMENT_H_

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "neuromod/core/config.h"
#include "neuromod/core/registry.h"
#include "neuromod/experiment/run_directory.h"

namespace neuromod::experiment {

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

// How one run (method × seed) of a request ended.
enum class RunStatus { kCompleted, kFailed, kInterrupted };
struct RunOutcomeLine {
  std::string method;
  uint64_t seed = 0;
  RunStatus status = RunStatus::kCompleted;
  std::string message;  // what failed and what was kept (empty when completed)
};
struct RunResults {
  std::vector<RunOutcomeLine> runs;
  bool all_completed() const;
  bool any_interrupted() const;
};

struct ReportRequest {
  std::string against;  // reference method of the significance tests ("" = the experiment's)
  bool plots = true;
  // Kind-specific options from `neuromod report` (e.g. the curriculum's forward_transfer).
  Json options = Json::object();
};
struct ReportResult {
  std::string markdown;            // printed to stdout and written to DIR/report.md
  std::vector<std::string> plots;  // PNG files written
};

// A `neuromod run` shortcut option and the config key it sets.
struct Shortcut {
  std::string flag;  // e.g. "--steps-per-task"
  std::string key;   // e.g. "steps_per_task"
};

struct ExperimentKind {
  std::string name;
  std::string summary;
  std::vector<Shortcut> shortcuts;
  // Validates the whole experiment tree and returns it fully resolved (every default written
  // out, agent/method sections included). Throws ConfigError/UsageError: nothing has been
  // written yet.
  std::function<Json(const Json& config)> resolve;
  // The methods a resolved config runs (its default list, or the request's).
  std::function<std::vector<std::string>(const Json& resolved)> methods;
  // Runs every method × seed of the request into request.out_dir.
  std::function<RunResults(const Json& resolved, const RunRequest& request)> run;
  // Reports the finished runs under `dirs` (throws UsageError if there is none).
  std::function<ReportResult(const std::vector<std::string>& dirs, const ReportRequest& request)>
      report;
  // What `neuromod list` shows for the kind besides its experiments: {label, name, summary}
  // (e.g. {"policy", "npn", "..."}); optional. The curriculum's methods come from the method
  // registry.
  struct CatalogEntry {
    std::string label, name, summary;
  };
  std::function<std::vector<CatalogEntry>()> catalog;
  // Whether `run` implements request.eval_only; the CLI refuses --eval-only (exit 2) for kinds
  // that do not.
  bool supports_eval_only = false;
  // Key paths of the resolved config that define the trained networks (their sizes, their inputs
  // and outputs, their function), e.g. "resolved_methods.*.ppo.hidden_sizes" ("*" matches one
  // key). --eval-only and --resume --allow-config-change refuse a change at any of them (or at a
  // section holding one), naming it: a checkpoint only fits the network it was trained with.
  std::vector<std::string> network_keys = {};
};

// The folder an experiment file's relative paths resolve against: the "_config_root" key that the
// run flow adds to the tree it hands to ExperimentKind::resolve ("." when the tree has none).
std::string ConfigRootOf(const Json& tree);

// The differences (ConfigDifferences key paths) that fall under one of `patterns` (see
// ExperimentKind::network_keys): the pattern itself, a key inside it, or a section holding it.
std::vector<std::string> NetworkKeyChanges(const std::vector<std::string>& differences,
                                           const std::vector<std::string>& patterns);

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

}  // namespace neuromod::experiment

#define NEUROMOD_REGISTER_EXPERIMENT_KIND(kind_expr)                     \
  namespace {                                                            \
  const ::neuromod::experiment::ExperimentKindRegistrar NEUROMOD_CONCAT( \
      neuromod_experiment_kind_registrar_, __COUNTER__)(kind_expr);      \
  }
#define NEUROMOD_REGISTER_EXPERIMENT(type_expr)                      \
  namespace {                                                        \
  const ::neuromod::experiment::ExperimentRegistrar NEUROMOD_CONCAT( \
      neuromod_experiment_registrar_, __COUNTER__)(type_expr);       \
  }

#endif  // NEUROMOD_EXPERIMENT_EXPERIMENT_H_
