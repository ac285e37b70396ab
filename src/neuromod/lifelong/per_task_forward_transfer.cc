#include "neuromod/lifelong/per_task_forward_transfer.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "neuromod/report/markdown_table.h"

namespace neuromod::lifelong {
namespace {

const ForwardTransferSummary* Selected(const CurriculumSummary& s, bool training) {
  if (training) return &s.forward_transfer;
  return s.forward_transfer_evaluation ? &*s.forward_transfer_evaluation : nullptr;
}

bool Defined(const std::optional<double>& v) { return v && std::isfinite(*v); }

}  // namespace

std::string PerTaskForwardTransferSection(const std::vector<MethodRuns>& methods,
                                          const std::vector<std::string>& task_names,
                                          bool training) {
  size_t num_tasks = task_names.size();
  for (const auto& m : methods) {
    for (const auto& s : m.summaries) {
      if (const auto* ft = Selected(s, training))
        num_tasks = std::max(num_tasks, ft->per_task.size());
    }
  }
  std::vector<report::TableColumn> columns;
  for (size_t t = 0; t < num_tasks; ++t) columns.push_back({std::to_string(t + 1), 2});
  columns.push_back({"Avg", 2});

  std::vector<report::ResultRow> rows;
  size_t max_seeds = 0;
  for (const auto& m : methods) {
    if (m.single_task_expert || !m.reports_forward_transfer) continue;
    std::vector<std::vector<double>> per_task(num_tasks);
    std::vector<double> averages;
    for (const auto& s : m.summaries) {
      const auto* ft = Selected(s, training);
      if (ft == nullptr) continue;
      for (size_t t = 0; t < ft->per_task.size(); ++t) {
        if (Defined(ft->per_task[t])) per_task[t].push_back(*ft->per_task[t]);
      }
      if (Defined(ft->mean)) averages.push_back(*ft->mean);
    }
    if (averages.empty()) continue;  // no expert run of any of its seeds
    max_seeds = std::max(max_seeds, averages.size());
    report::ResultRow row;
    row.method = m.method;
    for (const auto& values : per_task) row.cells.push_back(report::IntervalCell(values));
    row.cells.push_back(report::IntervalCell(averages));
    rows.push_back(std::move(row));
  }

  std::ostringstream md;
  md << "\nForward transfer per task ("
     << (training ? "training curves, §5.5" : "evaluation windows")
     << "; thesis Tables 5.19–5.23): task i's forward transfer against the single-task expert of "
        "the same seed, mean ± 95% t-interval over seeds ("
     << max_seeds << " at most); Avg = each seed's mean over its tasks, then over seeds.\n\n";
  if (rows.empty()) {
    md << "No method has a forward transfer (it needs the single-task expert runs, `ste`, of the "
          "same seeds in the run directory).\n";
    return md.str();
  }
  md << report::ResultsTable(columns, rows);
  if (!task_names.empty()) {
    md << "\nTasks:";
    for (size_t t = 0; t < task_names.size(); ++t) {
      md << (t == 0 ? " " : ", ") << t + 1 << " = " << task_names[t];
    }
    md << ".\n";
  }
  return md.str();
}

}  // namespace neuromod::lifelong
