#include "neuromod/report/report_command.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>

#include "neuromod/core/config_io.h"
#include "neuromod/core/files.h"
#include "neuromod/metrics/statistics.h"
#include "neuromod/report/markdown_table.h"
#include "neuromod/report/report_plots.h"

namespace neuromod::report {
namespace fs = std::filesystem;
namespace {

std::vector<double> Finite(const std::vector<double>& v) {
  std::vector<double> out;
  for (double x : v) {
    if (std::isfinite(x)) out.push_back(x);
  }
  return out;
}

std::optional<metrics::MeanInterval> Interval(const std::vector<double>& values) {
  const auto v = Finite(values);
  if (v.empty()) return std::nullopt;
  return metrics::MeanCI95(v);
}

std::vector<double> TotalEval(const MethodRuns& m) {
  std::vector<double> out;
  for (const auto& s : m.summaries) {
    out.push_back(s.contains("total_eval") && s["total_eval"].is_number()
                      ? s["total_eval"].get<double>()
                      : NAN);
  }
  return out;
}

// Forward transfer samples pooled over seeds × tasks, as the thesis computes its CI (§5.5).
std::vector<double> PooledForwardTransfer(const MethodRuns& m, const std::string& key) {
  std::vector<double> out;
  for (const auto& s : m.summaries) {
    if (!s.contains(key) || !s[key].is_object()) continue;
    for (const auto& v : s[key]["per_task"]) {
      if (v.is_number()) out.push_back(v.get<double>());
    }
  }
  return out;
}

// Mask RI learns each task independently, so the thesis reports no forward transfer for it.
bool ReportsForwardTransfer(const std::string& method) {
  return method != "mask-ri" && method != "ste";
}

void LoadDirectory(const std::string& dir, std::map<std::string, MethodRuns>& methods,
                   std::vector<std::string>& order, std::vector<std::string>& task_names,
                   std::string& against) {
  const std::string experiment = dir + "/experiment.yaml";
  if (fs::exists(experiment)) {
    const Json e = LoadYamlFile(experiment);
    if (e.contains("methods")) {
      for (const auto& m : e["methods"]) {
        const auto name = m.get<std::string>();
        if (std::find(order.begin(), order.end(), name) == order.end()) order.push_back(name);
      }
    }
    if (against.empty() && e.contains("against")) against = e["against"].get<std::string>();
  }
  for (const auto& method_dir : fs::directory_iterator(dir)) {
    if (!method_dir.is_directory()) continue;
    const std::string name = method_dir.path().filename().string();
    std::vector<fs::path> seeds;
    for (const auto& seed_dir : fs::directory_iterator(method_dir.path())) {
      if (fs::exists(seed_dir.path() / "summary.json")) seeds.push_back(seed_dir.path());
    }
    std::sort(seeds.begin(), seeds.end());
    for (const auto& p : seeds) {
      MethodRuns& runs = methods[name];
      runs.method = name;
      const Json summary = Json::parse(ReadFile((p / "summary.json").string()));
      runs.seeds.push_back(summary.value("seed", uint64_t{0}));
      runs.summaries.push_back(summary);
      std::vector<std::string> names;
      runs.eval.push_back(lifelong::ReadEvalCsv((p / "eval.csv").string(), &names));
      if (task_names.empty()) task_names = names;
      runs.train.push_back(fs::exists(p / "train.csv")
                               ? lifelong::ReadTrainCsv((p / "train.csv").string())
                               : std::vector<lifelong::TrainRow>{});
      auto optional_json = [&p](const char* file) {
        return fs::exists(p / file) ? Json::parse(ReadFile((p / file).string())) : Json::object();
      };
      runs.analysis.push_back(optional_json("analysis.json"));
      runs.action_probabilities.push_back(optional_json("action_probabilities.json"));
    }
    if (!methods.contains(name)) continue;
    if (std::find(order.begin(), order.end(), name) == order.end()) order.push_back(name);
  }
}

}  // namespace

RunReport BuildRunReport(const std::vector<std::string>& dirs, const ReportOptions& options) {
  if (dirs.empty()) throw UsageError("report: give at least one run directory");
  std::map<std::string, MethodRuns> by_name;
  std::vector<std::string> order;
  RunReport report;
  std::string against = options.against;
  if (options.forward_transfer != "training" && options.forward_transfer != "evaluation") {
    throw UsageError("--forward-transfer: '" + options.forward_transfer +
                     "' is not allowed; expected training or evaluation");
  }
  const std::string ft_key =
      options.forward_transfer == "training" ? "forward_transfer" : "forward_transfer_evaluation";
  for (const auto& d : dirs) {
    if (!fs::is_directory(d)) throw UsageError("report: '" + d + "' is not a directory");
    LoadDirectory(d, by_name, order, report.task_names, against);
  }
  for (const auto& name : order) {
    if (by_name.contains(name)) report.methods.push_back(by_name[name]);
  }
  if (report.methods.empty()) {
    throw UsageError("report: no finished run (DIR/<method>/seed<k>/summary.json) under " +
                     dirs[0]);
  }
  std::ostringstream md;
  std::vector<ResultRow> rows;
  for (const auto& m : report.methods) {
    if (m.method == "ste") continue;
    ResultRow row;
    row.method = m.method;
    row.cells.push_back(Interval(TotalEval(m)));
    row.cells.push_back(ReportsForwardTransfer(m.method)
                            ? Interval(PooledForwardTransfer(m, ft_key))
                            : std::nullopt);
    rows.push_back(std::move(row));
  }
  md << ResultsTable(ThesisResultColumns(), rows);
  const MethodRuns* reference = nullptr;
  for (const auto& m : report.methods) {
    if (m.method == against) reference = &m;
  }
  const bool has_comparisons =
      std::any_of(report.methods.begin(), report.methods.end(),
                  [&](const MethodRuns& m) { return &m != reference && m.method != "ste"; });
  if (reference != nullptr && has_comparisons) {
    md << "\nSignificance against " << against << " (µ1 = " << against
       << ", µ2 = the row's method): two-sided Welch t-test p-value and bootstrap 95% CI of "
       << "µ1 − µ2 (" << options.bootstrap_resamples
       << " resamples); bold = significant at 5%.\n\n";
    Rng rng(options.bootstrap_seed);
    metrics::BootstrapOptions bootstrap;
    bootstrap.resamples = options.bootstrap_resamples;
    std::vector<SignificanceRow> significance;
    for (const auto& m : report.methods) {
      if (&m == reference || m.method == "ste") continue;
      SignificanceRow row;
      row.method = m.method;
      row.cells.push_back(
          CompareSamples(Finite(TotalEval(*reference)), Finite(TotalEval(m)), rng, bootstrap));
      if (ReportsForwardTransfer(m.method) && ReportsForwardTransfer(reference->method)) {
        row.cells.push_back(CompareSamples(Finite(PooledForwardTransfer(*reference, ft_key)),
                                           Finite(PooledForwardTransfer(m, ft_key)), rng,
                                           bootstrap));
      } else {
        row.cells.push_back(SignificanceCell{});
      }
      significance.push_back(std::move(row));
    }
    md << SignificanceTable(ThesisResultColumns(), significance);
  }
  if (options.plots) {
    report.plots = WriteReportPlots(report, dirs[0] + "/plots");
    if (!report.plots.empty()) {
      md << "\nFigures:";
      for (const auto& p : report.plots) md << " " << fs::path(p).filename().string();
      md << "\n";
    }
  }
  report.markdown = md.str();
  WriteFileAtomic(dirs[0] + "/report.md", report.markdown);
  return report;
}

}  // namespace neuromod::report
