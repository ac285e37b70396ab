// `neuromod report DIR...`: prints the thesis-style Markdown table and significance tests, and
// writes DIR/report.md and DIR/plots/*.png.
#include <iostream>

#include "neuromod/cli/cli_util.h"
#include "neuromod/cli/commands.h"
#include "neuromod/report/report_command.h"

namespace neuromod::cli {

int ReportCommand(const Args& args) {
  CLI::App app("Tables, statistics and plots from finished runs.", "report");
  std::vector<std::string> dirs;
  report::ReportOptions options;
  bool no_plots = false;
  app.add_option("dirs", dirs, "run directories")->required();
  app.add_option("--against", options.against,
                 "reference method of the significance tests (default: the experiment's)");
  app.add_option("--resamples", options.bootstrap_resamples, "bootstrap resamples")
      ->check(CLI::Range(100, 10000000));
  app.add_option("--bootstrap-seed", options.bootstrap_seed, "bootstrap RNG seed");
  app.add_option("--forward-transfer", options.forward_transfer,
                 "forward transfer from the training curves (thesis) or the evaluation windows")
      ->check(CLI::IsMember({"training", "evaluation"}));
  app.add_flag("--no-plots", no_plots, "skip the PNG figures");
  if (int code = ParseOrExitCode(app, args); code >= 0) return code;
  options.plots = !no_plots;
  const auto report = report::BuildRunReport(dirs, options);
  std::cout << report.markdown;
  return 0;
}

}  // namespace neuromod::cli
