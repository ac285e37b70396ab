#include <filesystem>

#include "neuromod/report/plots.h"
#include "neuromod/report/report_command.h"
#include "neuromod/report/report_plots.h"

namespace neuromod::report {

std::vector<std::string> AnalysisPlots(const RunReport& report, const std::string& plot_dir) {
  (void)report;
  (void)plot_dir;
  return {};
}

}  // namespace neuromod::report
