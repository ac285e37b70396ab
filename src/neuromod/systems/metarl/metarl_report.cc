#include "neuromod/systems/metarl/metarl_report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>
#include <sstream>

#include "neuromod/core/config_io.h"
#include "neuromod/core/error.h"
#include "neuromod/core/files.h"
#include "neuromod/core/rng.h"
#include "neuromod/metrics/statistics.h"
#include "neuromod/report/markdown_table.h"
#include "neuromod/report/plots.h"
#include "neuromod/systems/metarl/run_files.h"

namespace neuromod::metarl {
namespace {
namespace fs = std::filesystem;

// One finished run.
struct SeedRun {
  uint64_t seed = 0;
  std::string dir;
  std::vector<double> returns, success;  // [update]
  int64_t num_parameters = 0;
  // Meta-tests during training: iteration → (return, success) after the last update.
  std::vector<int64_t> test_iterations;
  std::vector<double> test_returns, test_success;
};

struct PolicyRuns {
  std::string policy;
  std::vector<SeedRun> runs;
};

struct Loaded {
  std::string experiment;
  std::string against;
  Json reference;
  std::vector<PolicyRuns> policies;  // in the experiment's order
  std::vector<std::string> unfinished;
};

std::vector<double> Column(const Json& list, const char* key, const std::string& file) {
  std::vector<double> out;
  for (const auto& e : list) {
    if (!e.is_object() || !e.contains(key) || !e[key].is_number()) {
      throw RuntimeFailure(file + ": a meta_test entry lacks a numeric '" + key + "'");
    }
    out.push_back(e[key].get<double>());
  }
  return out;
}

SeedRun ReadRun(const fs::path& dir, uint64_t seed) {
  SeedRun run;
  run.seed = seed;
  run.dir = dir.string();
  const std::string file = (dir / "summary.json").string();
  Json summary;
  try {
    summary = Json::parse(ReadFile(file));
  } catch (const Json::exception& e) {
    throw RuntimeFailure(file + " is not valid JSON: " + e.what());
  }
  if (!summary.contains("meta_test") || !summary["meta_test"].is_array() ||
      summary["meta_test"].empty()) {
    throw RuntimeFailure(file + ": missing the meta_test list");
  }
  run.returns = Column(summary["meta_test"], "mean_return", file);
  run.success = Column(summary["meta_test"], "success_rate", file);
  run.num_parameters = summary.value("num_parameters", int64_t{0});
  const fs::path csv = dir / "meta_test.csv";
  if (fs::exists(csv)) {
    const auto rows = ReadMetaTestCsv(csv.string());
    const int64_t last = static_cast<int64_t>(run.returns.size()) - 1;
    for (const auto& r : rows) {
      if (r.checkpoint != "training" || r.update != last) continue;
      run.test_iterations.push_back(r.iteration);
      run.test_returns.push_back(r.mean_return);
      run.test_success.push_back(r.success_rate);
    }
  }
  return run;
}

Loaded Load(const std::vector<std::string>& dirs, const std::string& against) {
  Loaded loaded;
  const std::string yaml = dirs.at(0) + "/experiment.yaml";
  if (!fs::exists(yaml)) throw UsageError("'" + dirs[0] + "' has no experiment.yaml");
  const Json experiment = LoadYamlFile(yaml);
  loaded.experiment = experiment.value("experiment", std::string("metarl"));
  loaded.against = against.empty() ? experiment.value("against", std::string("spn")) : against;
  if (experiment.contains("reference")) loaded.reference = experiment["reference"];
  std::vector<std::string> order;
  if (experiment.contains("methods")) order = experiment["methods"].get<std::vector<std::string>>();
  std::map<std::string, std::map<uint64_t, SeedRun>> found;
  for (const auto& dir : dirs) {
    if (!fs::is_directory(dir)) throw UsageError("'" + dir + "' is not a directory");
    for (const auto& policy_dir : fs::directory_iterator(dir)) {
      if (!policy_dir.is_directory() || policy_dir.path().filename() == "plots") continue;
      const std::string policy = policy_dir.path().filename().string();
      for (const auto& seed_dir : fs::directory_iterator(policy_dir.path())) {
        const std::string name = seed_dir.path().filename().string();
        if (!seed_dir.is_directory() || !name.starts_with("seed")) continue;
        const std::string digits = name.substr(4);
        if (digits.empty() || digits.find_first_not_of("0123456789") != std::string::npos) continue;
        const uint64_t seed = std::stoull(digits);
        if (!fs::exists(seed_dir.path() / "summary.json")) {
          loaded.unfinished.push_back(policy + "/" + name);
          continue;
        }
        found[policy][seed] = ReadRun(seed_dir.path(), seed);
      }
      if (std::find(order.begin(), order.end(), policy) == order.end()) order.push_back(policy);
    }
  }
  for (const auto& p : order) {
    if (!found.contains(p)) continue;
    PolicyRuns runs{p, {}};
    for (auto& [seed, run] : found[p]) runs.runs.push_back(std::move(run));
    loaded.policies.push_back(std::move(runs));
  }
  if (loaded.policies.empty()) {
    throw UsageError("no finished meta-RL run (DIR/<policy>/seed<k>/summary.json) under '" +
                     dirs[0] + "'");
  }
  if (!against.empty() && !found.contains(against)) {  // asked for by name: never dropped silently
    std::string names;
    for (const auto& p : loaded.policies) names += (names.empty() ? "" : ", ") + p.policy;
    throw UsageError("--against '" + against +
                     "': no finished run of that policy (policies: " + names + ")");
  }
  return loaded;
}

// [seed][update] of one metric.
std::vector<std::vector<double>> Curves(const PolicyRuns& p, bool success) {
  std::vector<std::vector<double>> out;
  for (const auto& r : p.runs) out.push_back(success ? r.success : r.returns);
  return out;
}

std::vector<double> AtUpdate(const PolicyRuns& p, size_t k, bool success) {
  std::vector<double> out;
  for (const auto& r : p.runs) {
    const auto& v = success ? r.success : r.returns;
    if (k < v.size()) out.push_back(v[k]);
  }
  return out;
}

size_t Updates(const Loaded& l) {
  size_t n = std::numeric_limits<size_t>::max();
  for (const auto& p : l.policies) {
    for (const auto& r : p.runs) n = std::min(n, r.returns.size());
  }
  return n;
}

std::string MetricTable(const Loaded& l, size_t updates, bool success) {
  std::vector<report::TableColumn> columns;
  // CT-graph returns differ in the third decimal (a crash costs 0.01).
  const int decimals = success ? 2 : 3;
  for (size_t k = 0; k < updates; ++k) {
    columns.push_back({"update " + std::to_string(k), decimals});
  }
  std::vector<report::ResultRow> rows;
  for (const auto& p : l.policies) {
    report::ResultRow row;
    row.method = p.policy;
    for (size_t k = 0; k < updates; ++k) {
      row.cells.push_back(metrics::MeanCI95(AtUpdate(p, k, success)));
    }
    row.extra = {std::to_string(p.runs.size()), std::to_string(p.runs.front().num_parameters)};
    rows.push_back(std::move(row));
  }
  return report::ResultsTable(columns, rows, {"seeds", "parameters"});
}

// The policy the significance tables compare against, or null when it is absent or alone.
const PolicyRuns* Against(const Loaded& l) {
  if (l.policies.size() < 2) return nullptr;
  for (const auto& p : l.policies) {
    if (p.policy == l.against) return &p;
  }
  return nullptr;
}

// Welch/bootstrap rows of every policy but `against`, one cell per column from
// `samples(policy, column)` (one value per seed); one bootstrap generator, policies then columns.
template <typename Samples>
std::string SignificanceAgainst(const Loaded& l, const PolicyRuns& against,
                                const std::vector<report::TableColumn>& columns,
                                const MetaRlReportOptions& options, Samples&& samples) {
  Rng rng(options.bootstrap_seed);
  metrics::BootstrapOptions bootstrap;
  bootstrap.resamples = options.bootstrap_resamples;
  std::vector<report::SignificanceRow> rows;
  for (const auto& p : l.policies) {
    if (&p == &against) continue;
    report::SignificanceRow row;
    row.method = p.policy;
    for (size_t k = 0; k < columns.size(); ++k) {
      row.cells.push_back(
          report::CompareSamples(samples(against, k), samples(p, k), rng, bootstrap));
    }
    rows.push_back(std::move(row));
  }
  return report::SignificanceTable(columns, rows);
}

std::string Significance(const Loaded& l, size_t updates, bool success,
                         const MetaRlReportOptions& options) {
  const PolicyRuns* against = Against(l);
  if (against == nullptr) return "";
  std::vector<report::TableColumn> columns;
  for (size_t k = 0; k < updates; ++k)
    columns.push_back({"u" + std::to_string(k), success ? 2 : 3});
  return SignificanceAgainst(l, *against, columns, options, [&](const PolicyRuns& p, size_t k) {
    return AtUpdate(p, k, success);
  });
}

// Each seed's mean over its meta-tests during training (after the last inner update): the
// area under the learning curve of Figs. 4.2, 4.6 and 4.13 over its length.
std::vector<double> TrainingMeans(const PolicyRuns& p, bool success) {
  std::vector<double> out;
  for (const auto& r : p.runs) {
    const auto& v = success ? r.test_success : r.test_returns;
    if (v.empty()) continue;
    double sum = 0.0;
    for (double x : v) sum += x;
    out.push_back(sum / static_cast<double>(v.size()));
  }
  return out;
}

// The table of TrainingMeans per policy and, when there is a policy to compare against, its
// significance; empty when no run has a training meta-test.
std::string TrainingSummary(const Loaded& l, size_t updates, const MetaRlReportOptions& options) {
  const std::vector<report::TableColumn> columns = {{"return", 3}, {"success rate", 2}};
  std::vector<report::ResultRow> rows;
  bool any = false;
  for (const auto& p : l.policies) {
    report::ResultRow row;
    row.method = p.policy;
    for (bool success : {false, true}) {
      const auto means = TrainingMeans(p, success);
      any = any || !means.empty();
      row.cells.push_back(metrics::MeanCI95(means));
    }
    size_t tests = 0;
    for (const auto& r : p.runs) tests = std::max(tests, r.test_iterations.size());
    row.extra = {std::to_string(TrainingMeans(p, false).size()), std::to_string(tests)};
    rows.push_back(std::move(row));
  }
  if (!any) return "";
  std::ostringstream md;
  md << "\nMeta-test during training after " << updates - 1
     << " updates, each seed's mean over its meta-tests (the learning curve's area over its "
        "length; mean ± 95% t interval over seeds):\n\n"
     << report::ResultsTable(columns, rows, {"seeds", "meta-tests per seed"});
  if (const PolicyRuns* against = Against(l)) {
    md << "\nSignificance of the means over training against " << l.against
       << " (µ1 = " << l.against
       << "; Welch p-value and bootstrap 95% CI of µ1 − µ2 over seeds):\n\n"
       << SignificanceAgainst(l, *against, columns, options, [](const PolicyRuns& p, size_t k) {
            return TrainingMeans(p, k == 1);  // column 0 return, 1 success rate
          });
  }
  return md.str();
}

// The first seed's CKA analysis of a policy (analysis.json), or null.
Json FirstAnalysis(const PolicyRuns& p) {
  for (const auto& r : p.runs) {
    const fs::path file = fs::path(r.dir) / "analysis.json";
    if (!fs::exists(file)) continue;
    try {
      Json j = Json::parse(ReadFile(file.string()));
      j["_seed"] = r.seed;
      return j;
    } catch (const Json::exception& e) {
      throw RuntimeFailure(file.string() + " is not valid JSON: " + e.what());
    }
  }
  return nullptr;
}

// [task][task] of analysis.cka[update][layer][kind].
std::vector<std::vector<double>> CkaMatrix(const Json& a, int64_t update, int64_t layer,
                                           size_t kind) {
  const int64_t n = a.at("tasks").get<int64_t>();
  // NaN entries (an all-zero representation has no CKA) are stored as JSON null.
  const Json& cells =
      a.at("cka").at(static_cast<size_t>(update)).at(static_cast<size_t>(layer)).at(kind);
  std::vector<double> flat;
  for (const auto& v : cells) {
    flat.push_back(v.is_number() ? v.get<double>() : std::numeric_limits<double>::quiet_NaN());
  }
  if (static_cast<int64_t>(flat.size()) != n * n) {
    throw RuntimeFailure("analysis.json: a CKA matrix does not have tasks × tasks entries");
  }
  std::vector<std::vector<double>> m(static_cast<size_t>(n));
  for (int64_t i = 0; i < n; ++i) {
    m[static_cast<size_t>(i)].assign(flat.begin() + i * n, flat.begin() + (i + 1) * n);
  }
  return m;
}

double MeanOffDiagonal(const std::vector<std::vector<double>>& m) {
  double sum = 0;
  int64_t count = 0;
  for (size_t i = 0; i < m.size(); ++i) {
    for (size_t j = 0; j < m.size(); ++j) {
      if (i == j || !std::isfinite(m[i][j])) continue;
      sum += m[i][j];
      ++count;
    }
  }
  return count > 0 ? sum / static_cast<double>(count) : std::numeric_limits<double>::quiet_NaN();
}

// CKA is undefined when an activity is constant over every sample (e.g. a hard gate stuck at +1
// for every task): its centred Gram matrix is zero. Such entries are skipped; all of them → n/a.
std::string CkaCell(double mean) {
  if (!std::isfinite(mean)) return "n/a";
  char cell[16];
  std::snprintf(cell, sizeof(cell), "%.3f", mean);
  return cell;
}

std::string CkaSummary(const Loaded& l) {
  std::ostringstream md;
  bool any = false;
  for (const auto& p : l.policies) {
    const Json a = FirstAnalysis(p);
    if (a.is_null()) continue;
    if (!any) {
      md << "\nRepresentation similarity across tasks (linear CKA, final policy of the first "
            "seed): mean off-diagonal entry of the tasks × tasks matrix, before (update 0) and "
            "after the last inner update; lower = more distinct representations per task (n/a: the "
            "activity is constant over every sample, where CKA is undefined).\n\n"
            "| Policy | seed | tasks | layer | activity | update 0 | after updates |\n"
            "|---|---|---|---|---|---|---|\n";
      any = true;
    }
    const int64_t updates = a.at("updates").get<int64_t>();
    const auto kinds = a.at("kinds").get<std::vector<std::string>>();
    for (int64_t layer = 0; layer < a.at("layers").get<int64_t>(); ++layer) {
      for (size_t k = 0; k < kinds.size(); ++k) {
        md << "| " << p.policy << " | " << a["_seed"].get<uint64_t>() << " | "
           << a["tasks"].get<int64_t>() << " | " << layer + 1 << " | " << kinds[k] << " | "
           << CkaCell(MeanOffDiagonal(CkaMatrix(a, 0, layer, k))) << " | "
           << CkaCell(MeanOffDiagonal(CkaMatrix(a, updates - 1, layer, k))) << " |\n";
      }
    }
  }
  return md.str();
}

std::vector<std::string> WritePlots(const Loaded& l, size_t updates, const std::string& dir) {
  fs::create_directories(dir);
  std::vector<std::string> written;
  std::vector<double> x;
  for (size_t k = 0; k < updates; ++k) x.push_back(static_cast<double>(k));
  for (bool success : {false, true}) {
    report::LinePlot plot;
    plot.title = l.experiment + ": meta-test " + (success ? "success rate" : "return") +
                 " per inner update (mean, 95% CI over seeds)";
    plot.x_label = "inner update";
    plot.y_label = success ? "success rate" : "mean return";
    plot.legend = report::LegendPosition::kLowerRight;
    for (const auto& p : l.policies) {
      auto curves = Curves(p, success);
      for (auto& c : curves) c.resize(updates);
      const auto band = metrics::PointwiseMeanCI(curves);
      plot.series.push_back({p.policy, x, band.mean, band.lo, band.hi, std::nullopt});
    }
    if (success) {
      plot.y_min = 0.0;
      plot.y_max = 1.0;
    }
    const std::string path = dir + "/meta_test_" + (success ? "success" : "return") + ".png";
    report::RenderLinePlot(plot, path);
    written.push_back(path);
  }
  // Meta-tests during training (after the last update), common iterations of every seed.
  for (bool success : {false, true}) {
    report::LinePlot plot;
    plot.title = l.experiment + ": meta-test " + (success ? "success rate" : "return") + " after " +
                 std::to_string(updates - 1) + " updates during training";
    plot.x_label = "iteration";
    plot.y_label = success ? "success rate" : "mean return";
    plot.legend = report::LegendPosition::kLowerRight;
    for (const auto& p : l.policies) {
      size_t n = std::numeric_limits<size_t>::max();
      for (const auto& r : p.runs) n = std::min(n, r.test_iterations.size());
      if (n == 0 || n == std::numeric_limits<size_t>::max()) continue;
      std::vector<std::vector<double>> curves;
      for (const auto& r : p.runs) {
        const auto& v = success ? r.test_success : r.test_returns;
        curves.emplace_back(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(n));
      }
      std::vector<double> iters;
      for (size_t i = 0; i < n; ++i) {
        iters.push_back(static_cast<double>(p.runs.front().test_iterations[i]));
      }
      const auto band = metrics::PointwiseMeanCI(curves);
      plot.series.push_back({p.policy, iters, band.mean, band.lo, band.hi, std::nullopt});
    }
    if (plot.series.empty()) continue;
    if (success) {
      plot.y_min = 0.0;
      plot.y_max = 1.0;
    }
    const std::string path = dir + "/meta_training_" + (success ? "success" : "return") + ".png";
    report::RenderLinePlot(plot, path);
    written.push_back(path);
  }
  // CKA heatmaps.
  for (const auto& p : l.policies) {
    const Json a = FirstAnalysis(p);
    if (a.is_null()) continue;
    const int64_t updates_a = a.at("updates").get<int64_t>();
    const int64_t tasks = a.at("tasks").get<int64_t>();
    const auto kinds = a.at("kinds").get<std::vector<std::string>>();
    for (int64_t layer = 0; layer < a.at("layers").get<int64_t>(); ++layer) {
      for (size_t k = 0; k < kinds.size(); ++k) {
        for (int64_t u : {int64_t{0}, updates_a - 1}) {
          report::Heatmap h;
          h.title = l.experiment + " " + p.policy + " seed " +
                    std::to_string(a["_seed"].get<uint64_t>()) + ": CKA of layer " +
                    std::to_string(layer + 1) + " " + kinds[k] + ", update " + std::to_string(u);
          h.x_label = "task";
          h.y_label = "task";
          h.colorbar_label = "linear CKA";
          h.values = CkaMatrix(a, u, layer, k);
          h.v_min = 0.0;
          h.v_max = 1.0;
          h.show_values = tasks <= 10;
          const std::string path = dir + "/cka_" + p.policy + "_layer" + std::to_string(layer + 1) +
                                   "_" + kinds[k] + "_update" + std::to_string(u) + ".png";
          report::RenderHeatmap(h, path, tasks <= 10 ? 56 : 32);
          written.push_back(path);
        }
        if (updates_a == 1) break;
      }
    }
  }
  return written;
}

}  // namespace

MetaRlReport BuildMetaRlReport(const std::vector<std::string>& dirs,
                               const MetaRlReportOptions& options) {
  if (dirs.empty()) throw UsageError("report: no run directory given");
  const Loaded l = Load(dirs, options.against);
  const size_t updates = Updates(l);
  std::ostringstream md;
  md << "## " << l.experiment << ": meta-test after training (final policy)\n\n"
     << "Mean return per policy and inner update step (mean ± 95% t interval over seeds):\n\n"
     << MetricTable(l, updates, false) << "\nSuccess rate (CT-graph: return > 0; navigation: "
     << "reached the goal):\n\n"
     << MetricTable(l, updates, true);
  const std::string sig_return = Significance(l, updates, false, options);
  if (!sig_return.empty()) {
    md << "\nSignificance against " << l.against << " (µ1 = " << l.against
       << ", µ2 = the row's policy), per update step: two-sided Welch t-test p-value and "
          "bootstrap 95% CI of µ1 − µ2 ("
       << options.bootstrap_resamples
       << " resamples) over seeds; bold = significant at 5%; — = fewer than 2 seeds.\n\n"
       << "Return:\n\n"
       << sig_return << "\nSuccess rate:\n\n"
       << Significance(l, updates, true, options);
  }
  md << TrainingSummary(l, updates, options);
  md << CkaSummary(l);
  if (l.reference.is_object()) {
    md << "\nThesis: " << l.reference.value("source", std::string("")) << "\n";
    if (l.reference.contains("claims")) {
      for (const auto& c : l.reference["claims"]) md << "- " << c.get<std::string>() << "\n";
    }
  }
  if (!l.unfinished.empty()) {
    md << "\nNot in the table — runs without a summary:";
    for (const auto& u : l.unfinished) md << "\n- " << u;
    md << "\n";
  }
  MetaRlReport report;
  if (options.plots) {
    report.plots = WritePlots(l, updates, dirs[0] + "/plots");
    md << "\nFigures:";
    for (const auto& p : report.plots) md << " " << fs::path(p).filename().string();
    md << "\n";
  }
  report.markdown = md.str();
  WriteFileAtomic(dirs[0] + "/report.md", report.markdown);
  return report;
}

}  // namespace neuromod::metarl
