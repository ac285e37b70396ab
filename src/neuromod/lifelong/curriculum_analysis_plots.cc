// Analysis figures of the mask methods, from the runs' analysis.json and
// action_probabilities.json (seed of the first run of each method):
//   β coefficients per layer (Fig. 5.7 / 5.16): rows = tasks, columns = the masks combined;
//   pairwise mask distances of the first layer (Fig. 5.15): L2 norm of the difference of two
//   binary masks = √(Hamming distance);
//   action probabilities along a new task's optimal trajectory at the start of its training
//   (Fig. 5.8), with the optimal action marked.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>

#include "neuromod/lifelong/curriculum_plots.h"
#include "neuromod/lifelong/curriculum_report.h"
#include "neuromod/report/plots.h"

namespace neuromod::lifelong {
namespace fs = std::filesystem;
namespace {

using report::BarChart;
using report::Heatmap;
using report::RenderBarChart;
using report::RenderHeatmap;

std::string BetaHeatmaps(const MethodRuns& m, const Json& analysis, const std::string& dir) {
  const auto& layers = analysis["layers"];
  std::string first;
  for (size_t l = 0; l < layers.size(); ++l) {
    const auto& coeff = layers[l]["coefficients"];
    if (coeff.empty()) continue;
    size_t width = 0;
    for (const auto& row : coeff) width = std::max(width, row.size());
    Heatmap h;
    h.title = m.method + ": linear-combination coefficients, layer " +
              layers[l]["name"].get<std::string>();
    h.x_label = "mask combined (task)";
    h.y_label = "task trained";
    h.colorbar_label = "softmax(β)";
    h.show_values = width <= 12;
    h.v_min = 0.0;
    h.v_max = 1.0;
    for (size_t t = 0; t < coeff.size(); ++t) {
      std::vector<double> row(width, std::numeric_limits<double>::quiet_NaN());
      for (size_t j = 0; j < coeff[t].size(); ++j) row[j] = coeff[t][j].get<double>();
      h.values.push_back(row);
      h.row_labels.push_back(std::to_string(t + 1));
    }
    for (size_t j = 0; j < width; ++j) h.column_labels.push_back(std::to_string(j + 1));
    const std::string path = dir + "/beta_" + m.method + "_layer" + std::to_string(l) + ".png";
    RenderHeatmap(h, path, width <= 12 ? 48 : 20);
    if (first.empty()) first = path;
  }
  return first;
}

std::string MaskDistances(const MethodRuns& m, const Json& analysis, const std::string& dir) {
  const auto& layers = analysis["layers"];
  if (layers.empty() || layers[0]["hamming"].empty()) return "";
  const auto& hamming = layers[0]["hamming"];
  Heatmap h;
  h.title = m.method + ": pairwise mask distance, first layer";
  h.x_label = "task";
  h.y_label = "task";
  h.colorbar_label = "L2 distance";
  h.show_values = hamming.size() <= 12;
  h.value_decimals = 1;
  for (size_t a = 0; a < hamming.size(); ++a) {
    std::vector<double> row;
    for (const auto& v : hamming[a]) row.push_back(std::sqrt(v.get<double>()));
    h.values.push_back(row);
    h.row_labels.push_back(std::to_string(a + 1));
    h.column_labels.push_back(std::to_string(a + 1));
  }
  const std::string path = dir + "/mask_distance_" + m.method + ".png";
  RenderHeatmap(h, path);
  return path;
}

std::string ActionProbabilities(const MethodRuns& m, const Json& record, const std::string& dir) {
  const auto& steps = record["steps"];
  if (steps.empty()) return "";
  BarChart chart;
  chart.title = m.method + ": action probabilities on new task " +
                record["task_name"].get<std::string>() + " along its optimal trajectory";
  chart.x_label = "step (state) — * marks the optimal action";
  chart.y_label = "probability";
  chart.y_min = 0;
  chart.y_max = 1;
  const size_t actions = steps[0]["probabilities"].size();
  chart.groups.resize(actions);
  for (size_t a = 0; a < actions; ++a) chart.groups[a].label = "action " + std::to_string(a);
  for (const auto& s : steps) {
    chart.categories.push_back(std::to_string(s["t"].get<int>()) + " " +
                               s["state"].get<std::string>() + " *" +
                               std::to_string(s["optimal_action"].get<int>()));
    for (size_t a = 0; a < actions; ++a) {
      chart.groups[a].values.push_back(s["probabilities"][a].get<double>());
    }
  }
  const std::string path = dir + "/action_probabilities_" + m.method + ".png";
  // ~90 px per step keeps the "t state *a" labels apart on long trajectories (MG10: 14 steps).
  const int width = std::max(1100, 90 * static_cast<int>(steps.size()) + 120);
  RenderBarChart(chart, path, width, 480);
  return path;
}

}  // namespace

std::vector<std::string> AnalysisPlots(const CurriculumReport& report,
                                       const std::string& plot_dir) {
  std::vector<std::string> written;
  for (const auto& m : report.methods) {
    if (m.analysis.empty()) continue;
    const Json& analysis = m.analysis[0];
    if (analysis.contains("layers")) {
      if (analysis.value("combination", std::string()) != "ri") {
        if (auto p = BetaHeatmaps(m, analysis, plot_dir); !p.empty()) written.push_back(p);
      }
      if (auto p = MaskDistances(m, analysis, plot_dir); !p.empty()) written.push_back(p);
    }
    if (!m.action_probabilities.empty() && m.action_probabilities[0].contains("steps")) {
      if (auto p = ActionProbabilities(m, m.action_probabilities[0], plot_dir); !p.empty()) {
        written.push_back(p);
      }
    }
  }
  return written;
}

}  // namespace neuromod::lifelong
