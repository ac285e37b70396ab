// `neuromod report` for the "pearl" kind: the standard (spn) against the neuromodulated (npn)
// actor on the final test-task return and the meta-test's last trajectory, mean ± 95% t-interval
// over seeds, Welch t-test and bootstrap interval against the reference policy; plots of the
// test-task return over training and of the meta-test return per trajectory, with CI bands.
// Where the runs wrote posterior.csv with goals (the point robot), also goal inference: the
// meta-test return with the prior z, with the posterior, and the oracle's; how well a linear map
// reads the goal off the posterior mean (leave-one-out R²); and μ against the goal's angle.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <map>
#include <optional>
#include <sstream>

#include "neuromod/core/config_io.h"
#include "neuromod/core/error.h"
#include "neuromod/core/files.h"
#include "neuromod/core/strings.h"
#include "neuromod/metrics/regression.h"
#include "neuromod/metrics/statistics.h"
#include "neuromod/report/markdown_table.h"
#include "neuromod/report/plots.h"
#include "neuromod/systems/metarl/pearl/pearl_experiment.h"

namespace neuromod::metarl {
namespace {
namespace fs = std::filesystem;
using internal::Concat;

struct PolicyRuns {
  std::string policy;
  std::vector<double> final_return;     // per seed
  std::vector<double> last_trajectory;  // per seed: meta-test return of the last trajectory
  std::vector<std::vector<double>> test_curves;  // per seed: eval.csv test_return
  std::vector<double> curve_steps;               // env steps of the first seed's eval rows
  std::vector<std::vector<double>> meta_curves;  // per seed: mean return per trajectory
  // posterior.csv (runs with goal-reaching tasks), per seed: the oracle's mean return and the
  // leave-one-out R² of the goal read linearly off μ (mean over the goal's coordinates).
  std::vector<double> oracle_return;
  std::vector<double> goal_r2;
  // The first such seed's tasks: goal angle in degrees and μ per latent dimension, by angle.
  std::vector<double> angle;
  std::vector<std::vector<double>> mu;  // [dimension][task]
  double plotted_r2 = 0.0;              // that seed's LOO R² (NaN: undefined)
};

// posterior.csv: task, goal_x, goal_y, oracle_return, mu_0.., var_0.. (pearl_run.cc). Adds the
// seed's figures to `p`; a run without the file or without goals adds nothing.
void ReadPosteriorCsv(const fs::path& path, PolicyRuns& p) {
  if (!fs::exists(path)) return;
  std::istringstream in(ReadFile(path.string()));
  std::string line;
  std::getline(in, line);
  const auto header = Split(line, ',');
  auto column = [&](const std::string& name) -> std::optional<size_t> {
    const auto it = std::find(header.begin(), header.end(), name);
    if (it == header.end()) return std::nullopt;
    return static_cast<size_t>(it - header.begin());
  };
  const auto gx = column("goal_x"), gy = column("goal_y"), oracle = column("oracle_return");
  if (!gx || !gy || !oracle) return;
  std::vector<size_t> mu_columns;
  for (size_t d = 0; column(Concat("mu_", d)); ++d) mu_columns.push_back(*column(Concat("mu_", d)));
  std::vector<std::vector<double>> features;
  std::vector<double> goal_x, goal_y, oracle_returns;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    const auto fields = Split(line, ',');
    if (fields.size() != header.size()) {
      throw RuntimeFailure(Concat("report: '", path.string(), "': malformed row '", line, "'"));
    }
    goal_x.push_back(std::stod(fields[*gx]));
    goal_y.push_back(std::stod(fields[*gy]));
    oracle_returns.push_back(std::stod(fields[*oracle]));
    std::vector<double> mu;
    for (size_t c : mu_columns) mu.push_back(std::stod(fields[c]));
    features.push_back(std::move(mu));
  }
  if (features.empty()) return;
  p.oracle_return.push_back(metrics::Mean(oracle_returns));
  const double r2 =
      0.5 * (metrics::LeaveOneOutR2(features, goal_x) + metrics::LeaveOneOutR2(features, goal_y));
  if (std::isfinite(r2)) p.goal_r2.push_back(r2);  // undefined with too few test tasks
  if (!p.angle.empty()) return;
  p.plotted_r2 = r2;
  std::vector<size_t> by_angle(features.size());
  std::vector<double> angle(features.size());
  for (size_t k = 0; k < features.size(); ++k) {
    by_angle[k] = k;
    angle[k] = std::atan2(goal_y[k], goal_x[k]) * 180.0 / M_PI;
  }
  std::sort(by_angle.begin(), by_angle.end(),
            [&](size_t a, size_t b) { return angle[a] < angle[b]; });
  p.mu.assign(mu_columns.size(), {});
  for (size_t k : by_angle) {
    p.angle.push_back(angle[k]);
    for (size_t d = 0; d < mu_columns.size(); ++d) p.mu[d].push_back(features[k][d]);
  }
}

Json ReadJson(const fs::path& path) {
  try {
    return Json::parse(ReadFile(path.string()));
  } catch (const Json::exception& e) {
    throw RuntimeFailure(Concat("report: '", path.string(), "' is not valid JSON: ", e.what()));
  }
}

// eval.csv: iteration,env_steps,test_return.
void ReadEvalCsv(const fs::path& path, std::vector<double>& steps, std::vector<double>& returns) {
  std::istringstream in(ReadFile(path.string()));
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    const auto fields = Split(line, ',');
    if (fields.size() != 3) {
      throw RuntimeFailure(Concat("report: '", path.string(), "': malformed row '", line, "'"));
    }
    steps.push_back(std::stod(fields[1]));
    returns.push_back(std::stod(fields[2]));
  }
}

void LoadRuns(const std::string& dir, std::map<std::string, PolicyRuns>& runs,
              std::vector<std::string>& order) {
  if (!fs::is_directory(dir)) throw UsageError("report: '" + dir + "' is not a directory");
  std::vector<fs::path> method_dirs;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.is_directory() && entry.path().filename() != "plots") {
      method_dirs.push_back(entry.path());
    }
  }
  std::sort(method_dirs.begin(), method_dirs.end());
  for (const auto& method_dir : method_dirs) {
    std::vector<fs::path> seeds;
    for (const auto& s : fs::directory_iterator(method_dir)) {
      if (s.is_directory() && fs::exists(s.path() / "summary.json")) seeds.push_back(s.path());
    }
    std::sort(seeds.begin(), seeds.end());
    for (const auto& seed_dir : seeds) {
      const Json summary = ReadJson(seed_dir / "summary.json");
      const std::string policy = summary.value("method", method_dir.filename().string());
      if (!runs.contains(policy)) {
        order.push_back(policy);
        runs[policy].policy = policy;
      }
      PolicyRuns& p = runs[policy];
      if (!summary.contains("final_test_return") || !summary.contains("meta_test") ||
          !summary["meta_test"].is_array() || summary["meta_test"].empty()) {
        throw RuntimeFailure(Concat("report: '", (seed_dir / "summary.json").string(),
                                    "' lacks final_test_return or meta_test"));
      }
      p.final_return.push_back(summary["final_test_return"].get<double>());
      std::vector<double> meta;
      for (const auto& e : summary["meta_test"]) meta.push_back(e.at("mean_return").get<double>());
      p.last_trajectory.push_back(meta.back());
      p.meta_curves.push_back(std::move(meta));
      std::vector<double> steps, returns;
      ReadEvalCsv(seed_dir / "eval.csv", steps, returns);
      if (p.curve_steps.empty()) p.curve_steps = steps;
      p.test_curves.push_back(std::move(returns));
      ReadPosteriorCsv(seed_dir / "posterior.csv", p);
    }
  }
}

// Pointwise band over curves cut to the shortest one.
report::Series Band(const std::string& label, std::vector<std::vector<double>> curves,
                    const std::vector<double>& x) {
  size_t n = x.size();
  for (const auto& c : curves) n = std::min(n, c.size());
  for (auto& c : curves) c.resize(n);
  const metrics::CurveBand band = metrics::PointwiseMeanCI(curves);
  report::Series s;
  s.label = label;
  s.x.assign(x.begin(), x.begin() + static_cast<std::ptrdiff_t>(n));
  s.y = band.mean;
  s.lo = band.lo;
  s.hi = band.hi;
  return s;
}

std::vector<std::string> WritePlots(const std::map<std::string, PolicyRuns>& runs,
                                    const std::vector<std::string>& order,
                                    const std::string& plot_dir) {
  fs::create_directories(plot_dir);
  report::LinePlot test;
  test.title = "PEARL: test-task return during meta-training (mean, 95% CI over seeds)";
  test.x_label = "environment steps";
  test.y_label = "return of the last test trajectory";
  report::LinePlot meta;
  meta.title = "PEARL meta-test: return per trajectory (mean over test tasks; 95% CI over seeds)";
  meta.x_label = "trajectory";
  meta.y_label = "return";
  for (const auto& name : order) {
    const PolicyRuns& p = runs.at(name);
    test.series.push_back(Band(name, p.test_curves, p.curve_steps));
    std::vector<double> index;
    for (size_t i = 0; i < p.meta_curves.front().size(); ++i) index.push_back(double(i));
    meta.series.push_back(Band(name, p.meta_curves, index));
  }
  const std::string test_path = plot_dir + "/pearl_test_return.png";
  const std::string meta_path = plot_dir + "/pearl_meta_test.png";
  report::RenderLinePlot(test, test_path);
  report::RenderLinePlot(meta, meta_path);
  std::vector<std::string> written = {test_path, meta_path};
  report::SmallMultiples posterior;
  posterior.title = "PEARL: posterior mean vs goal angle (first seed of each policy)";
  posterior.columns = 2;
  for (const auto& name : order) {
    const PolicyRuns& p = runs.at(name);
    if (p.angle.empty()) continue;
    report::LinePlot panel;
    std::ostringstream title;
    title << name << ": goal read off mu, LOO R^2 ";
    if (std::isfinite(p.plotted_r2)) {
      title << std::fixed << std::setprecision(2) << p.plotted_r2;
    } else {
      title << "undefined";
    }
    panel.title = title.str();
    panel.x_label = "goal angle atan2(y, x), degrees";
    panel.y_label = "mu of q(z|c)";
    panel.legend = report::LegendPosition::kNone;
    for (size_t d = 0; d < p.mu.size(); ++d) {
      panel.series.push_back({Concat("mu_", d), p.angle, p.mu[d], {}, {}, {}});
    }
    posterior.panels.push_back(std::move(panel));
  }
  if (!posterior.panels.empty()) {
    posterior.columns = std::min<int>(2, static_cast<int>(posterior.panels.size()));
    if (posterior.columns == 1) posterior.title = "PEARL: posterior mean vs goal angle";
    const std::string path = plot_dir + "/pearl_posterior.png";
    report::RenderSmallMultiples(posterior, path, /*panel_width=*/520, /*panel_height=*/340);
    written.push_back(path);
  }
  return written;
}

}  // namespace

experiment::ReportResult ReportPearlExperiment(const std::vector<std::string>& dirs,
                                               const experiment::ReportRequest& request) {
  if (dirs.empty()) throw UsageError("report: no run directory given");
  std::map<std::string, PolicyRuns> runs;
  std::vector<std::string> order;
  for (const auto& dir : dirs) LoadRuns(dir, runs, order);
  // The experiment's policy order (spn before npn) where experiment.yaml gives it.
  const fs::path experiment_file = fs::path(dirs[0]) / "experiment.yaml";
  if (fs::exists(experiment_file)) {
    const Json experiment = LoadYamlFile(experiment_file.string());
    if (experiment.contains("methods") && experiment["methods"].is_array()) {
      std::vector<std::string> listed;
      for (const auto& m : experiment["methods"]) {
        if (m.is_string() && runs.contains(m.get<std::string>())) listed.push_back(m);
      }
      for (const auto& m : order) {
        if (std::find(listed.begin(), listed.end(), m) == listed.end()) listed.push_back(m);
      }
      order = listed;
    }
  }
  if (runs.empty()) {
    throw UsageError("report: no finished run (DIR/<policy>/seed<k>/summary.json) under " +
                     dirs[0]);
  }
  std::string against = request.against.empty() ? "spn" : request.against;
  if (!request.against.empty() && !runs.contains(against)) {  // asked for by name: never dropped
    std::string names;
    for (const auto& name : order) names += (names.empty() ? "" : ", ") + name;
    throw UsageError("--against '" + against +
                     "': no finished run of that policy (policies: " + names + ")");
  }
  const std::vector<report::TableColumn> columns = {{"Final test return", 1},
                                                    {"Meta-test return (last trajectory)", 1}};
  std::vector<report::ResultRow> rows;
  size_t max_seeds = 0;
  for (const auto& name : order) {
    const PolicyRuns& p = runs[name];
    max_seeds = std::max(max_seeds, p.final_return.size());
    rows.push_back({name,
                    {report::IntervalCell(p.final_return), report::IntervalCell(p.last_trajectory)},
                    {std::to_string(p.final_return.size())}});
  }
  std::ostringstream md;
  md << report::ResultsTable(columns, rows, {"Seeds"});
  md << "\nMean ± 95% t-interval over seeds. Final test return: oyster's test metric after the "
        "last iteration (mean over the test tasks of the last trajectory's return); meta-test: "
        "sim_policy's per-trajectory returns averaged over the test tasks.\n";
  if (runs.contains(against) && runs.size() > 1) {
    Rng rng(0);
    std::vector<report::SignificanceRow> sig;
    for (const auto& name : order) {
      if (name == against) continue;
      sig.push_back(
          {name,
           {report::CompareSamples(runs[against].final_return, runs[name].final_return, rng),
            report::CompareSamples(runs[against].last_trajectory, runs[name].last_trajectory,
                                   rng)}});
    }
    md << "\nAgainst " << against << " (Welch t-test; bootstrap 95% interval of mean(" << against
       << ") − mean(policy), 10,000 resamples):\n\n"
       << report::SignificanceTable(columns, sig);
  } else if (!runs.contains(against)) {
    md << "\nNo " << against << " run: no significance tests.\n";
  }
  bool goals = false;
  for (const auto& name : order) goals = goals || !runs[name].oracle_return.empty();
  if (goals) {
    const std::vector<report::TableColumn> inference = {{"Prior z (trajectory 0)", 1},
                                                        {"Posterior z (last trajectory)", 1},
                                                        {"Oracle", 1},
                                                        {"Goal from μ (LOO R²)", 2}};
    std::vector<report::ResultRow> inference_rows;
    for (const auto& name : order) {
      const PolicyRuns& p = runs[name];
      if (p.oracle_return.empty()) continue;
      std::vector<double> prior, posterior;
      for (const auto& c : p.meta_curves) prior.push_back(c.front()), posterior.push_back(c.back());
      inference_rows.push_back(
          {name,
           {report::IntervalCell(prior), report::IntervalCell(posterior),
            report::IntervalCell(p.oracle_return), report::IntervalCell(p.goal_r2)},
           {std::to_string(p.oracle_return.size())}});
    }
    md << "\nGoal inference (meta-test; mean over the test tasks, then mean ± 95% t-interval "
          "over seeds): the return of the first trajectory, acted on z from the prior before "
          "any context, and of the last, acted on the posterior; the oracle steps straight to "
          "the goal (optimal for the −distance reward); LOO R²: leave-one-out R² of the goal's "
          "x and y (averaged) fitted linearly from the posterior mean μ over all of a task's "
          "context — 1 is a perfect linear read-out, ≈ 0 none.\n\n"
       << report::ResultsTable(inference, inference_rows, {"Seeds"});
  }
  experiment::ReportResult result;
  if (request.plots) {
    result.plots = WritePlots(runs, order, dirs[0] + "/plots");
    md << "\nPlots:";
    for (const auto& p : result.plots) md << " " << fs::path(p).filename().string();
    md << "\n";
  }
  result.markdown = md.str();
  WriteFileAtomic(dirs[0] + "/report.md", result.markdown);
  return result;
}

}  // namespace neuromod::metarl
