#include "neuromod/lifelong/curriculum_plots.h"

#include <cmath>
#include <filesystem>

#include "neuromod/lifelong/curriculum_report.h"
#include "neuromod/metrics/lifelong_metrics.h"
#include "neuromod/metrics/statistics.h"
#include "neuromod/report/plots.h"

namespace neuromod::lifelong {
namespace fs = std::filesystem;
namespace {

using report::LinePlot;
using report::RenderLinePlot;
using report::RenderSmallMultiples;
using report::Series;
using report::SmallMultiples;

metrics::EvalMatrix Matrix(const std::vector<EvalRow>& rows) {
  metrics::EvalMatrix m;
  for (const auto& r : rows) {
    std::vector<double> row = r.returns;
    for (auto& v : row) {
      if (std::isnan(v)) v = 0.0;  // not evaluated (single-task expert): contributes nothing
    }
    m.push_back(row);
  }
  return m;
}

int PointsPerTask(const std::vector<EvalRow>& rows) {
  int n = 0;
  for (const auto& r : rows) n += r.task == 0;
  return n;
}

Series Band(const std::string& label, const std::vector<double>& x,
            const std::vector<std::vector<double>>& curves) {
  Series s;
  s.label = label;
  const auto band = metrics::PointwiseMeanCI(curves);
  s.x = x;
  s.y = band.mean;
  if (curves.size() > 1) {
    s.lo = band.lo;
    s.hi = band.hi;
  }
  return s;
}

// Fig. 5.2 left: the lifelong evaluation curve (sum over tasks), mean and 95% CI over seeds.
std::string LifelongCurve(const CurriculumReport& report, const std::string& dir) {
  LinePlot plot;
  plot.title = "Lifelong evaluation on all tasks (mean and 95% CI over seeds)";
  plot.x_label = "environment steps";
  plot.y_label = "sum of per-task mean return";
  for (const auto& m : report.methods) {
    if (m.single_task_expert || m.eval.empty()) continue;
    std::vector<std::vector<double>> curves;
    size_t length = m.eval[0].size();
    for (const auto& rows : m.eval) length = std::min(length, rows.size());
    if (length == 0) continue;
    for (const auto& rows : m.eval) {
      auto c = metrics::EvaluationCurve(Matrix(rows));
      c.resize(length);
      curves.push_back(c);
    }
    std::vector<double> x;
    for (size_t i = 0; i < length; ++i) x.push_back(static_cast<double>(m.eval[0][i].env_steps));
    plot.series.push_back(Band(m.method, x, curves));
  }
  if (plot.series.empty()) return "";
  FloorAtZeroUnlessNegative(plot);
  const auto& rows = report.methods[0].eval[0];
  for (size_t i = 1; i < rows.size(); ++i) {
    if (rows[i].task != rows[i - 1].task) {
      plot.vertical_lines.push_back(0.5 *
                                    static_cast<double>(rows[i].env_steps + rows[i - 1].env_steps));
    }
  }
  const std::string path = dir + "/lifelong_evaluation.png";
  RenderLinePlot(plot, path);
  return path;
}

// Fig. 5.2 right: each task's curve over its own training window, mean and 95% CI over
// tasks × seeds; and Fig. 5.19: one panel per task.
std::vector<std::string> TrainingCurves(const CurriculumReport& report, const std::string& dir) {
  LinePlot pooled;
  pooled.title = "Training performance on each task (mean and 95% CI over tasks x seeds)";
  pooled.x_label = "evaluation point within the task's training window";
  pooled.y_label = "mean greedy return";
  SmallMultiples per_task;
  per_task.title = "Per-task training curves (mean and 95% CI over seeds)";
  const size_t num_tasks = report.task_names.size();
  per_task.panels.resize(num_tasks);
  for (size_t t = 0; t < num_tasks; ++t) {
    per_task.panels[t].title = report.task_names[t];
  }
  for (const auto& m : report.methods) {
    if (m.eval.empty()) continue;
    const int points = PointsPerTask(m.eval[0]);
    if (points == 0) continue;
    std::vector<double> x;
    for (int i = 0; i < points; ++i) x.push_back(i + 1);
    std::vector<std::vector<double>> all;
    for (size_t t = 0; t < num_tasks; ++t) {
      std::vector<std::vector<double>> curves;
      for (const auto& rows : m.eval) {
        if (static_cast<int>(rows.size()) < points * static_cast<int>(t + 1)) continue;
        curves.push_back(metrics::TaskTrainingCurve(Matrix(rows), static_cast<int>(t), points));
      }
      if (curves.empty()) continue;
      all.insert(all.end(), curves.begin(), curves.end());
      per_task.panels[t].series.push_back(Band(m.method, x, curves));
    }
    if (!all.empty()) pooled.series.push_back(Band(m.method, x, all));
  }
  std::vector<std::string> out;
  if (pooled.series.empty()) return out;
  FloorAtZeroUnlessNegative(pooled);
  for (auto& panel : per_task.panels) FloorAtZeroUnlessNegative(panel);
  out.push_back(dir + "/training_curves.png");
  RenderLinePlot(pooled, out.back());
  out.push_back(dir + "/per_task_training_curves.png");
  RenderSmallMultiples(per_task, out.back());
  return out;
}

}  // namespace

std::vector<std::string> WriteReportPlots(const CurriculumReport& report,
                                          const std::string& plot_dir) {
  fs::create_directories(plot_dir);
  std::vector<std::string> written;
  if (auto p = LifelongCurve(report, plot_dir); !p.empty()) written.push_back(p);
  for (const auto& p : TrainingCurves(report, plot_dir)) written.push_back(p);
  for (const auto& p : AnalysisPlots(report, plot_dir)) written.push_back(p);
  return written;
}

}  // namespace neuromod::lifelong
