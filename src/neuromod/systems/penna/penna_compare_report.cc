// `neuromod report` for penna-compare runs (penna_compare.h): a table per method (final and best
// average reward per episode, ÷ the optimum, training episodes, wall time; mean ± 95% t-interval
// over seeds) and plots/compare_reward_per_episode.png — each method's curve against log10 of its
// training episodes with the seeds' 95% band, and the optimum.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <sstream>

#include "neuromod/core/config_io.h"
#include "neuromod/core/error.h"
#include "neuromod/core/files.h"
#include "neuromod/metrics/statistics.h"
#include "neuromod/report/markdown_table.h"
#include "neuromod/report/plots.h"
#include "neuromod/systems/penna/penna_compare.h"

namespace neuromod::systems::penna {
namespace {

namespace fs = std::filesystem;

struct SeedCurve {
  Json summary;
  std::vector<CurvePoint> curve;
};

struct MethodCurves {
  std::string method;
  std::vector<SeedCurve> seeds;
};

const std::vector<std::string>& MethodOrder() {
  static const std::vector<std::string> m = {"penna", "maml", "cavia", "rl2", "rl2-extra"};
  return m;
}

std::string Label(const std::string& method) {
  if (method == "penna") return "PENN-A";
  if (method == "maml") return "MAML";
  if (method == "cavia") return "CAVIA";
  if (method == "rl2") return "RL2";
  return "RL2 + extra input";
}

std::vector<MethodCurves> LoadCurves(const std::string& dir) {
  std::vector<MethodCurves> out;
  for (const auto& method : MethodOrder()) {
    const fs::path method_dir = fs::path(dir) / method;
    if (!fs::is_directory(method_dir)) continue;
    MethodCurves m;
    m.method = method;
    std::vector<fs::path> seeds;
    for (const auto& seed_dir : fs::directory_iterator(method_dir)) {
      if (seed_dir.is_directory() && fs::exists(seed_dir.path() / "compare.json")) {
        seeds.push_back(seed_dir.path());
      }
    }
    std::sort(seeds.begin(), seeds.end());
    for (const auto& p : seeds) {
      SeedCurve s;
      s.summary = Json::parse(ReadFile((p / "compare.json").string()));
      s.curve = ReadCurveCsv((p / "curve.csv").string());
      if (!s.curve.empty()) m.seeds.push_back(std::move(s));
    }
    if (!m.seeds.empty()) out.push_back(std::move(m));
  }
  return out;
}

}  // namespace

experiment::ReportResult ReportPennaCompare(const std::vector<std::string>& dirs,
                                            const experiment::ReportRequest& request) {
  experiment::ReportResult out;
  std::ostringstream md;
  bool any = false;
  for (const auto& dir : dirs) {
    if (!fs::is_directory(dir)) throw UsageError("report: '" + dir + "' is not a directory");
    const auto methods = LoadCurves(dir);
    if (methods.empty()) continue;
    any = true;
    Json experiment = Json::object();
    if (fs::exists(dir + "/experiment.yaml")) experiment = LoadYamlFile(dir + "/experiment.yaml");
    const std::string name = experiment.value("experiment", fs::path(dir).filename().string());
    md << "## " << name << " — PENN-A against meta-RL baselines (thesis Figs. 3.4, 3.5)\n\n";
    std::vector<report::ResultRow> rows;
    double optimum = 0.0, episodes_per_trial = 100.0;
    report::LinePlot plot;
    plot.title = name + ": average reward per episode" +
                 (methods[0].seeds.size() > 1 ? " (mean, 95% CI over seeds)" : "");
    plot.x_label = "training episodes (log10)";
    plot.y_label = "average reward per episode";
    plot.legend = report::LegendPosition::kLowerRight;
    double x_lo = 1e300, x_hi = -1e300;
    int color = 0;
    for (const auto& m : methods) {
      std::vector<double> final_reward, best_reward, ratio, trained, wall;
      size_t points = m.seeds[0].curve.size();
      for (const auto& s : m.seeds) {
        points = std::min(points, s.curve.size());
        episodes_per_trial = s.summary.at("episodes_per_trial").get<double>();
        optimum = s.summary.at("optimal_trial_reward").get<double>() / episodes_per_trial;
        double best = -1e300;
        for (const auto& p : s.curve) best = std::max(best, p.trial_reward / episodes_per_trial);
        final_reward.push_back(s.curve.back().trial_reward / episodes_per_trial);
        best_reward.push_back(best);
        ratio.push_back(final_reward.back() / optimum);
        trained.push_back(static_cast<double>(s.curve.back().episodes));
        wall.push_back(s.summary.at("wall_seconds").get<double>());
      }
      report::ResultRow row;
      row.method = Label(m.method);
      row.cells = {report::IntervalCell(final_reward), report::IntervalCell(best_reward),
                   report::IntervalCell(ratio), report::IntervalCell(trained),
                   report::IntervalCell(wall)};
      row.extra = {std::to_string(m.seeds.size())};
      rows.push_back(row);
      // Curves aligned by point index (every seed logs at the same episode counts, up to one
      // update's worth for RL²), x = mean over seeds.
      std::vector<std::vector<double>> curves;
      std::vector<double> x(points, 0.0);
      for (const auto& s : m.seeds) {
        std::vector<double> c(points);
        for (size_t i = 0; i < points; ++i) {
          c[i] = s.curve[i].trial_reward / episodes_per_trial;
          x[i] += std::log10(static_cast<double>(std::max<int64_t>(1, s.curve[i].episodes))) /
                  static_cast<double>(m.seeds.size());
        }
        curves.push_back(std::move(c));
      }
      const metrics::CurveBand band = metrics::PointwiseMeanCI(curves);
      report::Series series;
      series.label = Label(m.method);
      series.x = x;
      series.y = band.mean;
      if (curves.size() > 1) {
        series.lo = band.lo;
        series.hi = band.hi;
      }
      series.color = report::PaletteColor(color++);
      plot.series.push_back(series);
      x_lo = std::min(x_lo, x.front());
      x_hi = std::max(x_hi, x.back());
    }
    report::Series optimal;
    optimal.label = "optimal";
    optimal.x = {x_lo, x_hi};
    optimal.y = {optimum, optimum};
    optimal.color = report::PaletteColor(7);
    plot.series.push_back(optimal);
    md << report::ResultsTable({{"Reward/episode (final)", 3},
                                {"Reward/episode (best point)", 3},
                                {"Final ÷ optimal", 3},
                                {"Training episodes", 0},
                                {"Wall s", 1}},
                               rows, {"Seeds"});
    md << "\nMean ± 95% t-interval over seeds. Reward per episode = the mean summed reward of a "
          "trial ÷ "
       << report::FormatFixed(episodes_per_trial, 0)
       << " episodes; the optimum (an agent that searches the "
       << "goal systematically, then exploits it) is " << report::FormatFixed(optimum, 4)
       << ". PENN-A: the best individual of each generation; MAML/CAVIA: evaluation trials "
          "with within-trial adaptation; RL²: the training trials (docs/penna.md).\n";
    if (experiment.contains("reference") && experiment["reference"].is_object()) {
      const Json& ref = experiment["reference"];
      md << "\nThesis: " << ref.value("source", std::string(""));
      if (ref.contains("claims")) {
        for (const auto& c : ref["claims"]) md << "\n- " << c.get<std::string>();
      }
      md << "\n";
    }
    if (request.plots) {
      fs::create_directories(dir + "/plots");
      const std::string path = dir + "/plots/compare_reward_per_episode.png";
      report::RenderLinePlot(plot, path);
      out.plots.push_back(path);
      md << "\nPlots: " << fs::path(path).filename().string() << "\n";
    }
    md << "\n";
    WriteFileAtomic(dir + "/report.md", md.str());
  }
  if (!any) {
    std::string joined;
    for (const auto& d : dirs) joined += (joined.empty() ? "" : ", ") + d;
    throw UsageError(
        "report: no finished penna-compare run (DIR/<method>/seed<k>/compare.json) "
        "under " +
        joined);
  }
  out.markdown = md.str();
  return out;
}

}  // namespace neuromod::systems::penna
