// `neuromod report DIR...`: prints the experiment kind's table (thesis style) with its
// statistics, and writes DIR/report.md and DIR/plots/*.png. The kind is read from the first
// directory's experiment.yaml. --per-task (curricula only; any other kind is a usage error, exit
// 2) adds the per-task forward-transfer table.
#include <algorithm>
#include <filesystem>
#include <iostream>

#include "neuromod/cli/cli_util.h"
#include "neuromod/cli/commands.h"
#include "neuromod/core/config_io.h"
#include "neuromod/experiment/experiment.h"

namespace neuromod::cli {
namespace fs = std::filesystem;

int ReportCommand(const Args& args) {
  CLI::App app("Tables, statistics and plots from finished runs.", "report");
  std::vector<std::string> dirs;
  experiment::ReportRequest request;
  bool no_plots = false, per_task = false;
  std::string resamples, bootstrap_seed, forward_transfer, significance;
  app.add_option("dirs", dirs, "run directories")->required();
  app.add_option("--against", request.against,
                 "reference method of the significance tests (default: the experiment's)");
  app.add_option("--resamples", resamples, "bootstrap resamples (default 10000)");
  app.add_option("--bootstrap-seed", bootstrap_seed, "bootstrap RNG seed");
  app.add_option("--forward-transfer", forward_transfer,
                 "curricula: forward transfer from the training curves (thesis) or the "
                 "evaluation windows")
      ->check(CLI::IsMember({"training", "evaluation"}));
  app.add_option("--ft-significance", significance,
                 "curricula: test forward transfer on per-seed means (default) or on the values "
                 "pooled over seeds x tasks (the thesis)")
      ->check(CLI::IsMember({"per-seed", "pooled"}));
  app.add_flag("--per-task", per_task,
               "curricula: also print forward transfer per task (thesis Tables 5.19-5.23)");
  app.add_flag("--no-plots", no_plots, "skip the PNG figures");
  if (int code = ParseOrExitCode(app, args); code >= 0) return code;
  request.plots = !no_plots;
  if (!resamples.empty()) {
    request.options["bootstrap_resamples"] =
        ParseIntegerOption(resamples, "--resamples", 100, 10000000);
  }
  if (!bootstrap_seed.empty()) {
    request.options["bootstrap_seed"] = ParseSeedOption(bootstrap_seed, "--bootstrap-seed");
  }
  if (!forward_transfer.empty()) request.options["forward_transfer"] = forward_transfer;
  if (!significance.empty()) request.options["significance"] = significance;
  // Every directory is a run directory of one kind, given once (a repeated folder would count
  // each of its seeds twice; a folder without runs would be skipped without a word).
  std::string kind_name;
  std::vector<std::string> seen;
  for (const auto& dir : dirs) {
    std::error_code error;
    if (!fs::is_directory(dir, error)) throw UsageError("report: '" + dir + "' is not a directory");
    const std::string canonical = fs::weakly_canonical(dir, error).string();
    if (std::find(seen.begin(), seen.end(), canonical) != seen.end()) {
      throw UsageError("report: '" + dir + "' is given twice (its seeds would count twice)");
    }
    seen.push_back(canonical);
    const std::string experiment_file = dir + "/experiment.yaml";
    if (!fs::exists(experiment_file)) {
      throw UsageError("report: '" + dir +
                       "' holds no experiment.yaml; give run directories made by `neuromod run`");
    }
    const Json experiment = LoadYamlFile(experiment_file);
    if (!experiment.is_object()) {
      throw ConfigError("report: '" + experiment_file + "' is not a mapping");
    }
    const Json kind_value = experiment.value("kind", Json("curriculum"));
    if (!kind_value.is_string()) {
      throw ConfigError("report: '" + experiment_file + "': key 'kind' is not a string");
    }
    const std::string k = kind_value.get<std::string>();
    if (kind_name.empty()) kind_name = k;
    if (k != kind_name) {
      throw UsageError("report: '" + dir + "' holds a " + k + " experiment, '" + dirs[0] + "' a " +
                       kind_name + " one; report each kind separately");
    }
  }
  // Only curricula have tasks learned one after another against single-task experts; another
  // kind would silently print its table without the one asked for.
  if (per_task && kind_name != "curriculum") {
    throw UsageError("report: --per-task: '" + dirs[0] + "' holds a " + kind_name +
                     " experiment; per-task forward transfer exists only for curriculum "
                     "(Chapter 5) runs");
  }
  if (per_task) request.options["per_task"] = true;
  const auto& kind = experiment::ExperimentKindRegistry::Global().Get(kind_name, "kind");
  std::cout << kind.report(dirs, request).markdown;
  return 0;
}

}  // namespace neuromod::cli
