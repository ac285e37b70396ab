#include "neuromod/lifelong/forward_transfer.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <optional>

#include "neuromod/core/config.h"
#include "neuromod/core/files.h"
#include "neuromod/lifelong/curriculum_summary.h"
#include "neuromod/lifelong/run_log.h"
#include "neuromod/metrics/lifelong_metrics.h"

namespace neuromod::lifelong {
namespace fs = std::filesystem;

namespace {
// The metrics result with NaN for "no value".
ForwardTransfer FromMetrics(const metrics::ForwardTransferResult& result) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  ForwardTransfer ft;
  for (const auto& v : result.per_task) ft.per_task.push_back(v ? *v : nan);
  ft.mean = result.mean ? *result.mean : nan;
  return ft;
}
}  // namespace

ForwardTransfer ComputeForwardTransfer(const std::vector<EvalRow>& rows,
                                       const std::vector<EvalRow>& expert, size_t num_tasks) {
  // The metric itself lives in metrics/; here the protocol's rows become its inputs. Task i's
  // expert curve is the expert's column i over the rows of task i's window.
  metrics::EvalMatrix matrix;
  int points = 0;
  for (const auto& r : rows) {
    matrix.push_back(r.returns);
    points += r.task == 0;
  }
  std::vector<std::optional<std::vector<double>>> curves(num_tasks);
  for (const auto& r : expert) {
    const auto t = static_cast<size_t>(r.task);
    if (t >= num_tasks || t >= r.returns.size() || std::isnan(r.returns[t])) continue;
    if (!curves[t]) curves[t].emplace();
    curves[t]->push_back(r.returns[t]);
  }
  if (points == 0 || matrix.size() < static_cast<size_t>(points) * num_tasks) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    return {nan, std::vector<double>(num_tasks, nan)};
  }
  return FromMetrics(metrics::ComputeForwardTransfer(matrix, points, curves));
}

ForwardTransfer ComputeTrainingForwardTransfer(const std::vector<TrainRow>& rows,
                                               const std::vector<TrainRow>& expert,
                                               size_t num_tasks) {
  std::vector<std::vector<double>> curves(num_tasks);
  std::vector<std::optional<std::vector<double>>> expert_curves(num_tasks);
  for (const auto& r : rows) {
    if (r.task >= 0 && static_cast<size_t>(r.task) < num_tasks) {
      curves[static_cast<size_t>(r.task)].push_back(r.mean_return);
    }
  }
  for (const auto& r : expert) {
    if (r.task < 0 || static_cast<size_t>(r.task) >= num_tasks) continue;
    auto& curve = expert_curves[static_cast<size_t>(r.task)];
    if (!curve) curve.emplace();
    curve->push_back(r.mean_return);
  }
  return FromMetrics(metrics::ComputeTrainingForwardTransfer(curves, expert_curves));
}

namespace {

ForwardTransferSummary ToSummary(const ForwardTransfer& ft) {
  ForwardTransferSummary out;
  out.mean = OptionalValue(ft.mean);
  for (double v : ft.per_task) out.per_task.push_back(OptionalValue(v));
  return out;
}

// The single-task-expert method directories under `out_dir` (their summaries say so).
std::vector<fs::path> ExpertMethodDirs(const std::string& out_dir) {
  std::vector<fs::path> out;
  for (const auto& method_dir : fs::directory_iterator(out_dir)) {
    if (!method_dir.is_directory()) continue;
    for (const auto& seed_dir : fs::directory_iterator(method_dir.path())) {
      const fs::path summary = seed_dir.path() / "summary.json";
      if (!fs::exists(summary)) continue;
      if (CurriculumSummary::Read(summary.string()).run.single_task_expert) {
        out.push_back(method_dir.path());
      }
      break;
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

void AttachForwardTransfer(const std::string& out_dir, size_t num_tasks) {
  if (!fs::exists(out_dir)) return;
  const auto experts = ExpertMethodDirs(out_dir);
  if (experts.empty()) return;
  const fs::path& expert_dir = experts.front();  // one expert method per experiment (ste)
  for (const auto& method_dir : fs::directory_iterator(out_dir)) {
    if (!method_dir.is_directory() ||
        std::find(experts.begin(), experts.end(), method_dir.path()) != experts.end()) {
      continue;
    }
    for (const auto& seed_dir : fs::directory_iterator(method_dir.path())) {
      const fs::path summary_path = seed_dir.path() / "summary.json";
      const fs::path ste = expert_dir / seed_dir.path().filename();
      if (!fs::exists(summary_path) || !fs::exists(ste / "summary.json") ||
          !fs::exists(ste / "eval.csv") || !fs::exists(ste / "train.csv")) {
        continue;
      }
      const auto rows = ReadEvalCsv((seed_dir.path() / "eval.csv").string(), nullptr);
      const auto expert = ReadEvalCsv((ste / "eval.csv").string(), nullptr);
      const auto train = ReadTrainCsv((seed_dir.path() / "train.csv").string());
      const auto expert_train = ReadTrainCsv((ste / "train.csv").string());
      CurriculumSummary summary = CurriculumSummary::Read(summary_path.string());
      summary.forward_transfer =
          ToSummary(ComputeTrainingForwardTransfer(train, expert_train, num_tasks));
      summary.forward_transfer_evaluation =
          ToSummary(ComputeForwardTransfer(rows, expert, num_tasks));
      summary.Write(summary_path.string());
    }
  }
}

}  // namespace neuromod::lifelong
