// `neuromod run <experiment|file.yaml>`: the one run flow every experiment kind goes through.
//
// 1. Parse the options strictly (numbers in range, no empty or duplicate method names) and load
//    the config (duplicate YAML keys refused); shortcuts the experiment's kind does not define
//    are refused by name.
// 2. Resolve and validate the whole config through the kind (exit 2 on any bad key or value)
//    before anything is written.
// 3. Prepare the run directory: refused if non-empty without --resume/--force; --force deletes
//    only a neuromod run directory; --resume requires the resolved config to equal the one the
//    run was started with (experiment.yaml), unless --allow-config-change.
// 4. Run through the kind with Ctrl-C/SIGTERM handled (the runs checkpoint and stop), record
//    each run's status (DIR/<method>/seed<k>/status.json for runs that did not finish), report
//    through the kind, and exit 0 (all finished), 1 (some failed), 130/143 (stopped).
// Under mpirun (evolution kinds distribute a population over the ranks) only rank 0 prepares
// the run directory, writes experiment.yaml and statuses and prints the report; every rank runs.
#include <algorithm>
#include <filesystem>
#include <iostream>
#include <set>
#include <sstream>

#include "neuromod/cli/cli_util.h"
#include "neuromod/cli/commands.h"
#include "neuromod/core/config_io.h"
#include "neuromod/core/files.h"
#include "neuromod/core/parallel.h"
#include "neuromod/core/strings.h"
#include "neuromod/evolution/communicator.h"
#include "neuromod/experiment/experiment.h"
#include "neuromod/experiment/interrupt.h"
#include "neuromod/experiment/run_jobs.h"
#include "neuromod/nn/runtime.h"

namespace neuromod::cli {
namespace fs = std::filesystem;

std::string ConfigRoot() {
  if (const char* env = std::getenv("NEUROMOD_CONFIG_DIR")) return env;
  if (fs::exists(NEUROMOD_SOURCE_CONFIG_DIR)) return NEUROMOD_SOURCE_CONFIG_DIR;
  return NEUROMOD_INSTALL_CONFIG_DIR;
}

namespace {

// "a,b" → {a, b}; empty items, an empty list and duplicates are usage errors.
std::vector<std::string> ParseMethodList(const std::string& text) {
  std::vector<std::string> out;
  for (auto& item : Split(text, ',')) {
    if (item.empty()) {
      throw UsageError("--method: '" + text +
                       "' has an empty method name; expected a comma-separated list such as "
                       "mask-blc,ppo");
    }
    if (std::find(out.begin(), out.end(), item) != out.end()) {
      throw UsageError("--method: '" + item + "' is listed twice");
    }
    out.push_back(std::move(item));
  }
  return out;
}

const char* StatusName(experiment::RunStatus s) {
  switch (s) {
    case experiment::RunStatus::kCompleted:
      return "completed";
    case experiment::RunStatus::kFailed:
      return "failed";
    case experiment::RunStatus::kInterrupted:
      return "interrupted";
  }
  return "unknown";
}

// What the resolved config of a resumed run is compared on: everything but the bookkeeping the
// CLI adds (the method list may grow: new methods are new runs) and how often checkpoints are
// written (a resumed run gives the same bits from any checkpoint, so the interval may change).
const std::vector<std::string> kNotCompared = {"methods", "resolved_methods", "_config_root",
                                               "checkpoint_interval"};

// `<method>/seed<k>` of every run under `out_dir` that finished (its summary is written).
std::vector<std::string> FinishedRuns(const std::string& out_dir) {
  std::vector<std::string> out;
  std::error_code error;
  for (const auto& method : fs::directory_iterator(out_dir, error)) {
    if (!method.is_directory()) continue;
    for (const auto& seed : fs::directory_iterator(method.path(), error)) {
      if (!seed.is_directory() || !seed.path().filename().string().starts_with("seed")) continue;
      if (fs::exists(seed.path() / "summary.json") || fs::exists(seed.path() / "compare.json")) {
        out.push_back(method.path().filename().string() + "/" + seed.path().filename().string());
      }
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

// --resume (and --eval-only) in `out_dir`: the resolved config must equal the one the run was
// started with, except where the user allows a change — and never where the change alters the
// networks the checkpoints hold, nor (for --resume) once runs have finished with the old values.
void CheckResumedConfig(const std::string& out_dir, const Json& resolved, bool allow_change,
                        bool eval_only, const experiment::ExperimentKind& kind, Json& written) {
  const std::string path = out_dir + "/experiment.yaml";
  if (!fs::exists(path)) return;  // started but never got this far: nothing to compare
  const Json stored = LoadYamlFile(path);
  auto differences = experiment::ConfigDifferences(stored, resolved, kNotCompared);
  // Methods run before must keep their resolved configs.
  if (stored.contains("resolved_methods") && stored["resolved_methods"].is_object()) {
    for (const auto& [m, config] : stored["resolved_methods"].items()) {
      if (!resolved.contains("resolved_methods") || !resolved["resolved_methods"].contains(m)) {
        continue;
      }
      for (const auto& d : experiment::ConfigDifferences(config, resolved["resolved_methods"][m])) {
        differences.push_back("resolved_methods." + m + "." + d);
      }
    }
  }
  if (!differences.empty() && !allow_change && !eval_only) {
    throw UsageError("--resume: the configuration differs from the one " + out_dir +
                     " was started with (" + path + ") at: " + Join(differences, ", ") +
                     "; rerun with the original options, or pass --allow-config-change to "
                     "continue with the new values");
  }
  const std::string flag = eval_only ? "--eval-only" : "--resume --allow-config-change";
  const auto network = experiment::NetworkKeyChanges(differences, kind.network_keys);
  if (!network.empty()) {
    throw UsageError(flag + ": the configuration differs from the one " + out_dir +
                     " was trained with (" + path + ") at: " + Join(network, ", ") +
                     "; these keys define the networks its checkpoints hold, which only load "
                     "into the network they were trained with — use the original values, or "
                     "train a new run with another --out");
  }
  if (!differences.empty() && !eval_only) {
    const auto finished = FinishedRuns(out_dir);
    if (!finished.empty()) {
      throw UsageError(
          flag + ": " + Join(finished, ", ") + " in " + out_dir +
          " finished with the configuration of " + path +
          "; their results would not follow the new values at: " + Join(differences, ", ") +
          " — resume without the change, or train the new configuration with "
          "another --out (or --force)");
    }
  }
  // Keep the union of methods in experiment.yaml.
  std::vector<std::string> methods;
  if (stored.contains("methods")) methods = stored["methods"].get<std::vector<std::string>>();
  for (const auto& m : written["methods"].get<std::vector<std::string>>()) {
    if (std::find(methods.begin(), methods.end(), m) == methods.end()) methods.push_back(m);
  }
  written["methods"] = methods;
  if (stored.contains("resolved_methods")) {
    Json merged = stored["resolved_methods"];
    MergeInto(merged, written["resolved_methods"]);
    written["resolved_methods"] = merged;
  }
}

void RecordStatuses(const std::string& out_dir, const experiment::RunResults& results) {
  for (const auto& r : results.runs) {
    const std::string dir = experiment::RunDirectoryOf(out_dir, r.method, r.seed);
    const std::string status = dir + "/status.json";
    if (r.status == experiment::RunStatus::kCompleted) {
      if (fs::exists(status)) fs::remove(status);
      continue;
    }
    WriteFileAtomic(
        status, Json({{"status", StatusName(r.status)}, {"message", r.message}}).dump(2) + "\n");
  }
}

}  // namespace

int RunCommand(const Args& args) {
  CLI::App app("Runs an experiment: a built-in name (see `neuromod list`) or a YAML file.", "run");
  std::string target, out_dir, methods_text, seeds_text, seed_text, threads_text;
  std::vector<std::string> sets;
  bool quiet = false, resume = false, force = false, eval_only = false, allow_change = false;
  std::string steps_per_task, iterations, generations, population, algorithm, device;
  app.add_option("experiment", target, "experiment name or YAML file")->required();
  auto* method_opt = app.add_option("--method,--policy", methods_text,
                                    "comma-separated methods (default: the experiment's list)");
  app.add_option("--seeds", seeds_text, "run seeds 0..N-1 (N in [1, 1000])");
  app.add_option("--seed", seed_text, "run this one seed");
  app.add_option("--out", out_dir, "run directory (default runs/<experiment>)");
  app.add_option("--set", sets, "override a config key: key.path=value (repeatable)");
  app.add_option("--threads", threads_text,
                 "compute threads: runs side by side, one each; threads beyond the runs go into "
                 "them (meta-RL task lanes, PEARL's networks; same results) (default: cores)");
  app.add_flag("--quiet", quiet, "no progress output");
  app.add_flag("--resume", resume, "continue an existing run directory from its checkpoints");
  app.add_flag("--allow-config-change", allow_change,
               "with --resume: continue even though the configuration differs");
  app.add_flag("--force", force, "replace an existing run directory (neuromod runs only)");
  app.add_flag("--eval-only", eval_only,
               "reload the trained checkpoints in --out and evaluate every task once");
  struct ShortcutOption {
    const char* flag;
    std::string* text;
    const char* help;
    bool integer = true;  // else the text is the value (validated by the kind's resolve)
  };
  const std::vector<ShortcutOption> shortcut_options = {
      {"--steps-per-task", &steps_per_task, "curricula: environment steps per task"},
      {"--iterations", &iterations, "meta-RL: outer iterations"},
      {"--algo", &algorithm, "meta-RL: cavia or maml", false},
      {"--generations", &generations, "evolution: generations"},
      {"--population", &population, "evolution: population size"},
      {"--device", &device, "PEARL: where the networks run (cpu, or cuda with a CUDA LibTorch)",
       false}};
  for (const auto& s : shortcut_options) app.add_option(s.flag, *s.text, s.help);
  if (int code = ParseOrExitCode(app, args); code >= 0) return code;
  // An option given with an empty value is a mistake, not a request for its default.
  for (const char* flag : {"--seeds", "--seed", "--out", "--threads", "--steps-per-task",
                           "--iterations", "--algo", "--generations", "--population", "--device"}) {
    const CLI::Option* option = app.get_option(flag);
    if (option->count() > 0 && option->as<std::string>().empty()) {
      throw UsageError(std::string(flag) + ": the value is empty");
    }
  }
  if (resume && force) throw UsageError("--resume and --force exclude each other");
  if (!seeds_text.empty() && !seed_text.empty()) {
    throw UsageError("--seeds and --seed exclude each other");
  }
  if (allow_change && !resume) throw UsageError("--allow-config-change needs --resume");

  // Locate and load the config.
  const std::string root = ConfigRoot();
  std::string path = target;
  const bool is_file = target.ends_with(".yaml") || target.ends_with(".yml") || fs::exists(target);
  if (!is_file) {
    const auto& type = experiment::ExperimentRegistry::Global().Get(target, "experiment");
    path = root + "/" + type.config_file;
  }
  Json tree = LoadYamlFile(path);
  if (!tree.is_object()) throw ConfigError("experiment config '" + path + "' must be a mapping");
  if (!tree.contains("kind") || !tree["kind"].is_string()) {
    throw ConfigError("experiment config '" + path + "': missing key 'kind'");
  }
  const auto& kind =
      experiment::ExperimentKindRegistry::Global().Get(tree["kind"].get<std::string>(), "kind");
  for (const auto& s : shortcut_options) {
    if (s.text->empty()) continue;
    const auto it = std::find_if(kind.shortcuts.begin(), kind.shortcuts.end(),
                                 [&](const experiment::Shortcut& k) { return k.flag == s.flag; });
    if (it == kind.shortcuts.end()) {
      std::vector<std::string> valid;
      for (const auto& k : kind.shortcuts) valid.push_back(k.flag);
      throw UsageError(std::string(s.flag) + " does not apply to '" + target + "', a " + kind.name +
                       " experiment; its shortcuts: " +
                       (valid.empty() ? "none" : Join(valid, ", ")) + " (or --set key=value)");
    }
    if (s.integer) {
      tree[it->key] = ParseIntegerOption(*s.text, s.flag, 1, int64_t{1} << 40);
    } else if (it->key.find('.') != std::string::npos) {  // a nested key, e.g. pearl.device
      ApplyOverrides(tree, {it->key + "=" + *s.text});
    } else {
      tree[it->key] = *s.text;
    }
  }
  ApplyOverrides(tree, sets);
  experiment::RunRequest request;
  if (method_opt->count() > 0) {
    request.methods = ParseMethodList(methods_text);
    tree["methods"] = request.methods;
  }
  tree["_config_root"] = root;
  Json resolved = kind.resolve(tree);  // throws ConfigError: exit 2 before anything is written
  resolved.erase("_config_root");
  Json to_run = resolved;
  to_run["_config_root"] = root;
  if (request.methods.empty()) request.methods = kind.methods(resolved);
  if (request.methods.empty()) {
    throw ConfigError("config key 'methods': the list is empty; expected at least one method");
  }
  for (size_t i = 0; i < request.methods.size(); ++i) {
    if (std::find(request.methods.begin(), request.methods.begin() + static_cast<ptrdiff_t>(i),
                  request.methods[i]) != request.methods.begin() + static_cast<ptrdiff_t>(i)) {
      throw ConfigError("config key 'methods': '" + request.methods[i] +
                        "' is listed twice (two runs would share one directory)");
    }
  }
  if (eval_only && !kind.supports_eval_only) {
    std::vector<std::string> supported;
    for (const auto& [n, k] : experiment::ExperimentKindRegistry::Global().entries()) {
      if (k.supports_eval_only) supported.push_back(n);
    }
    throw UsageError("--eval-only does not apply to " + kind.name +
                     " experiments: their evaluation is part of training (the run's "
                     "summary.json); kinds with --eval-only: " +
                     Join(supported, ", "));
  }

  const std::string name = resolved.contains("experiment") && resolved["experiment"].is_string()
                               ? resolved["experiment"].get<std::string>()
                               : fs::path(target).stem().string();
  request.out_dir = out_dir.empty() ? "runs/" + name : out_dir;
  if (!seed_text.empty()) {
    request.seeds = {ParseSeedOption(seed_text, "--seed")};
  } else {
    const int64_t n = seeds_text.empty() ? 1 : ParseIntegerOption(seeds_text, "--seeds", 1, 1000);
    for (int64_t s = 0; s < n; ++s) request.seeds.push_back(static_cast<uint64_t>(s));
  }
  request.threads = threads_text.empty()
                        ? ThreadPool::HardwareThreads()
                        : static_cast<int>(ParseIntegerOption(threads_text, "--threads", 1, 256));
  request.quiet = quiet;
  request.eval_only = eval_only;
  request.existing = resume || eval_only ? experiment::ExistingDirectory::kResume
                     : force             ? experiment::ExistingDirectory::kReplace
                                         : experiment::ExistingDirectory::kRefuse;
  if ((eval_only || resume) && !fs::is_directory(request.out_dir)) {
    throw UsageError(std::string(eval_only ? "--eval-only" : "--resume") + ": run directory '" +
                     request.out_dir + "' does not exist");
  }
  Json written = resolved;
  written["methods"] = request.methods;
  if ((resume || eval_only) && !fs::is_empty(request.out_dir) &&
      !experiment::IsRunDirectory(request.out_dir)) {
    // Before its experiment.yaml is read as a run's config: it may be the user's own file.
    throw UsageError(std::string(eval_only ? "--eval-only" : "--resume") + ": '" + request.out_dir +
                     "' holds no neuromod run (no " + experiment::kRunMarker +
                     " marker); refusing to resume in it — choose another --out");
  }
  if (resume || eval_only) {
    CheckResumedConfig(request.out_dir, resolved, allow_change, eval_only, kind, written);
  }
  const bool primary = evolution::WorldCommunicator().rank() == 0;
  if (primary) {
    experiment::PrepareRunDirectory(request.out_dir, request.existing);
    if (!eval_only) WriteFileAtomic(request.out_dir + "/experiment.yaml", ToYaml(written));
  }

  nn::SetTorchThreads(1);  // one compute thread per run; runs go side by side
  experiment::InstallStopHandlers();
  const experiment::RunResults results = kind.run(to_run, request);
  if (!primary) {
    if (results.any_interrupted() || experiment::StopRequested()) {
      return experiment::StopExitStatus();
    }
    return results.all_completed() ? 0 : 1;
  }
  if (!eval_only) RecordStatuses(request.out_dir, results);
  for (const auto& r : results.runs) {
    if (r.status == experiment::RunStatus::kCompleted) continue;
    std::cerr << "run " << StatusName(r.status) << ": " << r.method << " seed " << r.seed << ": "
              << r.message << "\n";
  }
  if (!eval_only) {
    try {
      experiment::ReportRequest report_request;
      // The config's reference method, if this directory has runs of it (else the kind's
      // default; an explicit `report --against` of a method without runs is an error).
      const Json against = resolved.value("against", Json(""));
      const auto& in_dir = written["methods"];
      if (against.is_string() && std::find(in_dir.begin(), in_dir.end(), against) != in_dir.end()) {
        report_request.against = against.get<std::string>();
      }
      std::cout << kind.report({request.out_dir}, report_request).markdown;
    } catch (const UsageError& e) {
      std::cerr << "no report: " << e.what() << "\n";  // no run finished
    }
  }
  if (results.any_interrupted() || experiment::StopRequested()) {
    std::cerr << "stopped; continue with: neuromod run " << target << " --out " << request.out_dir
              << " --resume (plus the same options)\n";
    return experiment::StopExitStatus();
  }
  return results.all_completed() ? 0 : 1;
}

}  // namespace neuromod::cli
