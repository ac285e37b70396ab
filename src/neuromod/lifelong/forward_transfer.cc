#include "neuromod/lifelong/forward_transfer.h"

#include <cmath>
#include <filesystem>
#include <limits>

#include "neuromod/core/config.h"
#include "neuromod/core/files.h"
#include "neuromod/lifelong/run_log.h"

namespace neuromod::lifelong {
namespace fs = std::filesystem;

namespace {
// Mean of task i's evaluations during its own training window (NaN if there are none).
double WindowMean(const std::vector<EvalRow>& rows, size_t task) {
  double sum = 0;
  int count = 0;
  for (const auto& r : rows) {
    if (static_cast<size_t>(r.task) != task || task >= r.returns.size()) continue;
    if (std::isnan(r.returns[task])) continue;
    sum += r.returns[task];
    ++count;
  }
  return count > 0 ? sum / count : std::numeric_limits<double>::quiet_NaN();
}
}  // namespace

ForwardTransfer ComputeForwardTransfer(const std::vector<EvalRow>& rows,
                                       const std::vector<EvalRow>& expert, size_t num_tasks) {
  ForwardTransfer ft;
  double sum = 0;
  int count = 0;
  for (size_t i = 0; i < num_tasks; ++i) {
    const double auc = WindowMean(rows, i);
    const double auc_b = WindowMean(expert, i);
    double value = std::numeric_limits<double>::quiet_NaN();
    if (!std::isnan(auc) && !std::isnan(auc_b) && auc_b != 1.0) {
      value = (auc - auc_b) / (1.0 - auc_b);
      sum += value;
      ++count;
    }
    ft.per_task.push_back(value);
  }
  ft.mean = count > 0 ? sum / count : std::numeric_limits<double>::quiet_NaN();
  return ft;
}

void AttachForwardTransfer(const std::string& out_dir, size_t num_tasks) {
  if (!fs::exists(out_dir)) return;
  for (const auto& method_dir : fs::directory_iterator(out_dir)) {
    if (!method_dir.is_directory() || method_dir.path().filename() == "ste") continue;
    for (const auto& seed_dir : fs::directory_iterator(method_dir.path())) {
      const fs::path summary_path = seed_dir.path() / "summary.json";
      const fs::path ste_eval =
          fs::path(out_dir) / "ste" / seed_dir.path().filename() / "eval.csv";
      if (!fs::exists(summary_path) || !fs::exists(ste_eval)) continue;
      const auto rows = ReadEvalCsv((seed_dir.path() / "eval.csv").string(), nullptr);
      const auto expert = ReadEvalCsv(ste_eval.string(), nullptr);
      const ForwardTransfer ft = ComputeForwardTransfer(rows, expert, num_tasks);
      Json per_task = Json::array();
      for (double v : ft.per_task) per_task.push_back(std::isnan(v) ? Json(nullptr) : Json(v));
      Json summary = Json::parse(ReadFile(summary_path.string()));
      summary["forward_transfer"] = {
          {"mean", std::isnan(ft.mean) ? Json(nullptr) : Json(ft.mean)}, {"per_task", per_task}};
      WriteFileAtomic(summary_path.string(), summary.dump(2) + "\n");
    }
  }
}

}  // namespace neuromod::lifelong
