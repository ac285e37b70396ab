#include "neuromod/systems/penna/penna_report.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <map>
#include <sstream>

#include "neuromod/core/config_io.h"
#include "neuromod/core/error.h"
#include "neuromod/core/files.h"
#include "neuromod/metrics/statistics.h"
#include "neuromod/report/markdown_table.h"
#include "neuromod/report/plots.h"
#include "neuromod/systems/penna/penna_analysis.h"
#include "neuromod/systems/penna/penna_run.h"

namespace neuromod::systems::penna {
namespace fs = std::filesystem;
namespace {

constexpr int kLastGenerations = 10;

struct SeedResult {
  std::string dir;
  uint64_t seed = 0;
  Json summary;
  std::vector<GenerationRow> rows;
};

struct MethodRuns {
  std::string method;
  std::vector<SeedResult> seeds;
};

std::vector<MethodRuns> LoadRuns(const std::string& dir, std::vector<std::string>& unfinished) {
  std::vector<MethodRuns> methods;
  for (const auto& method_dir : fs::directory_iterator(dir)) {
    if (!method_dir.is_directory()) continue;
    MethodRuns m;
    m.method = method_dir.path().filename().string();
    std::vector<fs::path> seeds;
    for (const auto& seed_dir : fs::directory_iterator(method_dir.path())) {
      if (!seed_dir.is_directory() || !seed_dir.path().filename().string().starts_with("seed")) {
        continue;
      }
      if (fs::exists(seed_dir.path() / "summary.json")) {
        seeds.push_back(seed_dir.path());
      } else if (fs::exists(seed_dir.path() / "generations.csv")) {
        unfinished.push_back(m.method + "/" + seed_dir.path().filename().string());
      }
    }
    std::sort(seeds.begin(), seeds.end());
    for (const auto& p : seeds) {
      SeedResult r;
      r.dir = p.string();
      const std::string summary = (p / "summary.json").string();
      try {
        r.summary = Json::parse(ReadFile(summary));
        r.seed = r.summary.at("seed").get<uint64_t>();
        r.summary.at("optimal_fitness").get<double>();
      } catch (const Json::exception& e) {
        throw RuntimeFailure("report: " + summary + " is malformed: " + e.what());
      }
      r.rows = ReadGenerationsCsv((p / "generations.csv").string());
      if (r.rows.empty()) throw RuntimeFailure("report: " + r.dir + "/generations.csv is empty");
      m.seeds.push_back(std::move(r));
    }
    if (!m.seeds.empty()) methods.push_back(std::move(m));
  }
  std::sort(methods.begin(), methods.end(),
            [](const MethodRuns& a, const MethodRuns& b) { return a.method < b.method; });
  return methods;
}

// Curves of one column over seeds, cut to the shortest run.
std::vector<std::vector<double>> Curves(const MethodRuns& m, double GenerationRow::*column) {
  size_t n = SIZE_MAX;
  for (const auto& s : m.seeds) n = std::min(n, s.rows.size());
  std::vector<std::vector<double>> curves;
  for (const auto& s : m.seeds) {
    std::vector<double> c;
    for (size_t g = 0; g < n; ++g) c.push_back(s.rows[g].*column);
    curves.push_back(std::move(c));
  }
  return curves;
}

report::Series Band(const std::string& label, const std::vector<double>& x,
                    const std::vector<std::vector<double>>& curves, int color) {
  const metrics::CurveBand band = metrics::PointwiseMeanCI(curves);
  report::Series s;
  s.label = label;
  s.x = x;
  s.y = band.mean;
  if (curves.size() > 1) {
    s.lo = band.lo;
    s.hi = band.hi;
  }
  s.color = report::PaletteColor(color);
  return s;
}

std::vector<std::string> FitnessPlots(const std::string& dir, const std::string& experiment,
                                      const std::vector<MethodRuns>& methods) {
  std::vector<std::string> written;
  const std::string plots = dir + "/plots";
  fs::create_directories(plots);
  for (const bool by_episodes : {false, true}) {
    report::LinePlot plot;
    plot.title = experiment + ": fitness" +
                 (methods[0].seeds.size() > 1 ? " (mean, 95% CI over seeds)" : "");
    plot.x_label = by_episodes ? "episodes (population total, millions)" : "generation";
    plot.y_label = "fitness (reward per trial)";
    plot.legend = report::LegendPosition::kLowerRight;
    int color = 0;
    for (const auto& m : methods) {
      const auto best = Curves(m, &GenerationRow::best);
      const size_t n = best[0].size();
      std::vector<double> x(n);
      double episodes = 0.0;
      for (size_t g = 0; g < n; ++g) {
        episodes += static_cast<double>(m.seeds[0].rows[g].episodes);
        x[g] = by_episodes ? episodes / 1e6 : static_cast<double>(g);
      }
      plot.series.push_back(Band(m.method + " best", x, best, color++));
      plot.series.push_back(
          Band(m.method + " population mean", x, Curves(m, &GenerationRow::mean), color++));
      plot.series.push_back(Band("optimal", x, Curves(m, &GenerationRow::optimal), 7));
    }
    const std::string path =
        plots + (by_episodes ? "/fitness_vs_episodes.png" : "/fitness_per_generation.png");
    report::RenderLinePlot(plot, path);
    written.push_back(path);
  }
  return written;
}

}  // namespace

PennaReport BuildPennaReport(const std::vector<std::string>& dirs,
                             const PennaReportOptions& options) {
  PennaReport out;
  std::ostringstream md;
  bool any = false;
  for (const auto& dir : dirs) {
    if (!fs::is_directory(dir)) throw UsageError("report: '" + dir + "' is not a directory");
    std::vector<std::string> unfinished;
    const auto methods = LoadRuns(dir, unfinished);
    if (methods.empty()) continue;
    any = true;
    Json experiment = Json::object();
    if (fs::exists(dir + "/experiment.yaml")) experiment = LoadYamlFile(dir + "/experiment.yaml");
    const std::string name = experiment.value("experiment", fs::path(dir).filename().string());
    const double fraction = experiment.value("target_fraction", 0.9);
    md << "## " << name << " — PENN-A (thesis Ch. 3)\n\n";
    std::vector<report::ResultRow> rows;
    std::vector<std::string> notes;
    for (const auto& m : methods) {
      std::vector<double> final_best, last_best, max_best, final_mean, optimal, reached, ratio;
      double wall = 0.0, episodes_per_second = 0.0;
      for (const auto& s : m.seeds) {
        const auto& r = s.rows;
        final_best.push_back(r.back().best);
        double sum = 0.0, best = r[0].best;
        const size_t last = std::min<size_t>(kLastGenerations, r.size());
        for (size_t g = r.size() - last; g < r.size(); ++g) sum += r[g].best;
        for (const auto& row : r) best = std::max(best, row.best);
        last_best.push_back(sum / static_cast<double>(last));
        max_best.push_back(best);
        final_mean.push_back(r.back().mean);
        const double opt = s.summary["optimal_fitness"].get<double>();
        optimal.push_back(opt);
        ratio.push_back(r.back().best / opt);
        for (const auto& row : r) {
          if (row.best >= fraction * opt) {
            reached.push_back(row.generation);
            break;
          }
        }
        wall += s.summary.value("wall_seconds", 0.0);
        episodes_per_second += s.summary.value("episodes_per_second", 0.0);
      }
      const double n = static_cast<double>(m.seeds.size());
      report::ResultRow row;
      row.method = m.method;
      row.cells = {report::IntervalCell(final_best), report::IntervalCell(last_best),
                   report::IntervalCell(max_best),   report::IntervalCell(final_mean),
                   report::IntervalCell(optimal),    report::IntervalCell(ratio),
                   report::IntervalCell(reached)};
      row.extra = {std::to_string(reached.size()) + "/" + std::to_string(m.seeds.size()),
                   std::to_string(m.seeds.size()), report::FormatFixed(wall / n, 1),
                   report::FormatFixed(episodes_per_second / n / 1e3, 1)};
      rows.push_back(row);
    }
    md << report::ResultsTable(
        {{"Best fitness (final gen.)", 2},
         {"Best, last 10 gens", 2},
         {"Max best", 2},
         {"Population mean (final)", 2},
         {"Optimal", 2},
         {"Final best / optimal", 3},
         {"First gen. ≥ " + report::FormatFixed(fraction, 2) + " × optimal", 1}},
        rows, {"Seeds that reached it", "Seeds", "Wall s (mean)", "k episodes/s"});
    md << "\nMean ± 95% t-interval over seeds. Fitness = mean over the trials of the summed "
          "episode rewards; optimal = the expected fitness of an agent that searches the goal "
          "systematically and exploits it (docs/penna.md). The first-generation column averages "
          "the seeds whose best reached the target in some generation.\n";
    if (experiment.contains("reference") && experiment["reference"].is_object()) {
      const Json& ref = experiment["reference"];
      md << "\nThesis: " << ref.value("source", std::string("")) << " — "
         << ref.value("result", std::string("")) << "\n";
    }
    if (!unfinished.empty()) {
      md << "\nUnfinished runs (no summary.json): ";
      for (size_t i = 0; i < unfinished.size(); ++i) md << (i ? ", " : "") << unfinished[i];
      md << "\n";
    }
    if (options.plots) {
      for (auto& p : FitnessPlots(dir, name, methods)) out.plots.push_back(p);
      if (options.analysis) {
        const std::string run_dir = methods[0].seeds[0].dir;
        try {
          const NetworkAnalysis analysis = AnalyseBestNetwork(run_dir, dir + "/plots");
          md << "\n" << analysis.markdown;
          for (auto& p : analysis.plots) out.plots.push_back(p);
        } catch (const RuntimeFailure& e) {
          md << "\nNo network analysis for " << run_dir << ": " << e.what() << "\n";
        }
      }
      md << "\nPlots: ";
      for (size_t i = 0; i < out.plots.size(); ++i) {
        md << (i ? ", " : "") << fs::path(out.plots[i]).filename().string();
      }
      md << "\n";
    }
    md << "\n";
    WriteFileAtomic(dir + "/report.md", md.str());
  }
  if (!any) {
    std::string joined;
    for (const auto& d : dirs) joined += (joined.empty() ? "" : ", ") + d;
    throw UsageError("report: no finished PENN-A run (DIR/<method>/seed<k>/summary.json) under " +
                     joined);
  }
  out.markdown = md.str();
  return out;
}

}  // namespace neuromod::systems::penna
