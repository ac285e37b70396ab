#include "neuromod/report/report_plots.h"

#include "neuromod/report/report_command.h"

namespace neuromod::report {

std::vector<std::string> WriteReportPlots(const RunReport& report, const std::string& plot_dir) {
  (void)report;
  (void)plot_dir;
  return {};
}

}  // namespace neuromod::report
