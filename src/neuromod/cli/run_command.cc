// `neuromod run <experiment|file.yaml>`: resolves and validates the experiment config at the
// boundary (exit 2 on any bad key or value, before anything runs), then hands it to the runner
// of its kind, and ends by printing the report table.
#include <filesystem>
#include <iostream>
#include <sstream>
#include <thread>

#include "neuromod/cli/cli_util.h"
#include "neuromod/cli/commands.h"
#include "neuromod/core/config_io.h"
#include "neuromod/core/strings.h"
#include "neuromod/lifelong/experiment.h"
#include "neuromod/nn/runtime.h"
#include "neuromod/report/report_command.h"

namespace neuromod::cli {
namespace fs = std::filesystem;

std::string ConfigRoot() {
  if (const char* env = std::getenv("NEUROMOD_CONFIG_DIR")) return env;
  if (fs::exists(NEUROMOD_SOURCE_CONFIG_DIR)) return NEUROMOD_SOURCE_CONFIG_DIR;
  return NEUROMOD_INSTALL_CONFIG_DIR;
}

namespace {

std::vector<std::string> SplitList(const std::string& text) {
  std::vector<std::string> out;
  for (auto& item : Split(text, ',')) {
    if (!item.empty()) out.push_back(std::move(item));
  }
  return out;
}

}  // namespace

int RunCommand(const Args& args) {
  CLI::App app("Runs an experiment: a built-in name (see `neuromod list`) or a YAML file.", "run");
  std::string target, out_dir, methods_text;
  std::vector<std::string> sets;
  int seeds = 0;
  int64_t seed = -1;
  int threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  bool quiet = false, resume = false, force = false, eval_only = false;
  int64_t steps_per_task = 0, iterations = 0, generations = 0, population = 0;
  app.add_option("experiment", target, "experiment name or YAML file")->required();
  app.add_option("--method,--policy", methods_text,
                 "comma-separated methods (default: the "
                 "experiment's list)");
  app.add_option("--seeds", seeds, "run seeds 0..N-1")->check(CLI::Range(1, 1000));
  app.add_option("--seed", seed, "run this one seed")->check(CLI::NonNegativeNumber);
  app.add_option("--out", out_dir, "run directory (default runs/<experiment>)");
  app.add_option("--set", sets, "override a config key: key.path=value (repeatable)");
  app.add_option("--threads", threads,
                 "runs executed side by side, each on one compute thread (default: cores)")
      ->check(CLI::Range(1, 256));
  app.add_flag("--quiet", quiet, "no progress output");
  app.add_flag("--resume", resume, "continue an existing run directory from its checkpoints");
  app.add_flag("--force", force, "replace an existing run directory");
  app.add_flag("--eval-only", eval_only,
               "reload the trained checkpoints in --out and evaluate every task once");
  app.add_option("--steps-per-task", steps_per_task, "curricula: environment steps per task")
      ->check(CLI::PositiveNumber);
  app.add_option("--iterations", iterations, "meta-RL: outer iterations")
      ->check(CLI::PositiveNumber);
  app.add_option("--generations", generations, "evolution: generations")
      ->check(CLI::PositiveNumber);
  app.add_option("--population", population, "evolution: population size")
      ->check(CLI::PositiveNumber);
  if (int code = ParseOrExitCode(app, args); code >= 0) return code;
  if (resume && force) throw UsageError("--resume and --force exclude each other");
  if (seeds > 0 && seed >= 0) throw UsageError("--seeds and --seed exclude each other");

  // Locate the config.
  const std::string root = ConfigRoot();
  std::string path = target;
  const bool is_file = target.ends_with(".yaml") || target.ends_with(".yml") || fs::exists(target);
  std::string name = target;
  if (!is_file) {
    const auto& type = lifelong::ExperimentRegistry::Global().Get(target, "experiment");
    path = root + "/" + type.config_file;
  } else {
    name = fs::path(target).stem().string();
  }
  Json tree = LoadYamlFile(path);
  if (!tree.is_object()) throw ConfigError("experiment config '" + path + "' must be a mapping");
  if (steps_per_task > 0) tree["steps_per_task"] = steps_per_task;
  if (iterations > 0) tree["iterations"] = iterations;
  if (generations > 0) tree["generations"] = generations;
  if (population > 0) tree["population"] = population;
  ApplyOverrides(tree, sets);
  if (!tree.contains("kind") || !tree["kind"].is_string()) {
    throw ConfigError("experiment config '" + path + "': missing key 'kind'");
  }
  const auto& kind =
      lifelong::ExperimentKindRegistry::Global().Get(tree["kind"].get<std::string>(), "kind");
  tree["_config_root"] = root;
  lifelong::RunRequest request;
  request.methods = SplitList(methods_text);
  if (!request.methods.empty()) tree["methods"] = request.methods;
  const Json resolved = kind.resolve(tree);  // throws ConfigError: exit 2 before anything runs
  Json to_run = resolved;
  to_run["_config_root"] = root;

  const std::string experiment_name =
      resolved.contains("experiment") ? resolved["experiment"].get<std::string>() : name;
  request.out_dir = out_dir.empty() ? "runs/" + experiment_name : out_dir;
  if (seed >= 0) {
    request.seeds = {static_cast<uint64_t>(seed)};
  } else {
    for (int s = 0; s < std::max(seeds, 1); ++s) request.seeds.push_back(static_cast<uint64_t>(s));
  }
  request.threads = threads;
  request.quiet = quiet;
  request.eval_only = eval_only;
  request.existing = resume || eval_only ? ExistingDirectory::kResume
                     : force             ? ExistingDirectory::kReplace
                                         : ExistingDirectory::kRefuse;
  if (eval_only && !fs::exists(request.out_dir)) {
    throw UsageError("--eval-only: run directory '" + request.out_dir + "' does not exist");
  }
  nn::SetTorchThreads(1);  // one compute thread per run; runs go side by side
  const int status = kind.run(to_run, request);
  if (!eval_only && fs::exists(request.out_dir + "/experiment.yaml")) {
    report::ReportOptions options;
    options.against = resolved.value("against", std::string());
    std::cout << report::BuildRunReport({request.out_dir}, options).markdown;
  }
  return status;
}

}  // namespace neuromod::cli
