// `neuromod report DIR...`: prints the experiment kind's table (thesis style) with its
// statistics, and writes DIR/report.md and DIR/plots/*.png. The kind is read from the first
// directory's experiment.yaml.
#include <filesystem>
#include <iostream>

#include "neuromod/cli/cli_util.h"
#include "neuromod/cli/commands.h"
#include "neuromod/core/config_io.h"
#include "neuromod/experiment/experiment.h"

namespace neuromod::cli {

int ReportCommand(const Args& args) {
  CLI::App app("Tables, statistics and plots from finished runs.", "report");
  std::vector<std::string> dirs;
  experiment::ReportRequest request;
  bool no_plots = false;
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
  const std::string experiment_file = dirs[0] + "/experiment.yaml";
  if (!std::filesystem::is_directory(dirs[0])) {
    throw UsageError("report: '" + dirs[0] + "' is not a directory");
  }
  if (!std::filesystem::exists(experiment_file)) {
    throw UsageError("report: '" + dirs[0] +
                     "' holds no experiment.yaml; give a run directory made by `neuromod run`");
  }
  const Json experiment = LoadYamlFile(experiment_file);
  const std::string kind_name = experiment.value("kind", std::string("curriculum"));
  const auto& kind = experiment::ExperimentKindRegistry::Global().Get(kind_name, "kind");
  std::cout << kind.report(dirs, request).markdown;
  return 0;
}

}  // namespace neuromod::cli
