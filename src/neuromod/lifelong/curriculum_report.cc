#include "neuromod/lifelong/curriculum_report.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <sstream>

#include "neuromod/core/config_io.h"
#include "neuromod/core/files.h"
#include "neuromod/core/json_file.h"
#include "neuromod/lifelong/agent.h"
#include "neuromod/lifelong/curriculum_plots.h"
#include "neuromod/lifelong/per_task_forward_transfer.h"
#include "neuromod/metrics/statistics.h"
#include "neuromod/report/markdown_table.h"

namespace neuromod::lifelong {
namespace fs = std::filesystem;
namespace {

using report::ResultRow;
using report::SignificanceCell;
using report::SignificanceRow;

std::vector<double> TotalEval(const MethodRuns& m) {
  std::vector<double> out;
  for (const auto& s : m.summaries) {
    if (std::isfinite(s.total_eval)) out.push_back(s.total_eval);
  }
  return out;
}

const ForwardTransferSummary* ForwardTransferOf(const CurriculumSummary& s, bool training) {
  if (training) return &s.forward_transfer;
  return s.forward_transfer_evaluation ? &*s.forward_transfer_evaluation : nullptr;
}

// Forward transfer samples pooled over seeds × tasks, as the thesis computes its CI (§5.5).
std::vector<double> PooledForwardTransfer(const MethodRuns& m, bool training) {
  std::vector<double> out;
  for (const auto& s : m.summaries) {
    if (const auto* ft = ForwardTransferOf(s, training)) {
      for (const auto& v : ft->per_task) {
        if (v && std::isfinite(*v)) out.push_back(*v);
      }
    }
  }
  return out;
}

// One forward transfer per run (its mean over tasks): the independent samples.
std::vector<double> PerSeedForwardTransfer(const MethodRuns& m, bool training) {
  std::vector<double> out;
  for (const auto& s : m.summaries) {
    if (const auto* ft = ForwardTransferOf(s, training)) {
      if (ft->mean && std::isfinite(*ft->mean)) out.push_back(*ft->mean);
    }
  }
  return out;
}

// Metadata of a run written before summaries carried it: ask the method registry.
void FillLegacyMetadata(const Json& raw, MethodRuns& runs) {
  if (raw.contains("method_info")) return;
  const auto& registry = MethodRegistry::Global();
  if (registry.Contains(runs.method)) {
    const auto& type = registry.Get(runs.method, "method");
    runs.single_task_expert = type.single_task_expert;
    runs.reports_forward_transfer = type.reports_forward_transfer;
  }
}

struct Loaded {
  std::map<std::string, MethodRuns> methods;
  std::vector<std::string> order;
  std::vector<std::string> task_names;
  std::string against;
  Json reference;                       // the experiment's `reference:` (thesis figures), or null
  std::vector<std::string> unfinished;  // "method/seedK: why" of runs without a summary
};

void LoadDirectory(const std::string& dir, Loaded& loaded) {
  const std::string experiment = dir + "/experiment.yaml";
  if (fs::exists(experiment)) {
    const Json e = LoadYamlFile(experiment);
    if (e.contains("methods")) {
      for (const auto& m : e["methods"]) {
        const auto name = m.get<std::string>();
        if (std::find(loaded.order.begin(), loaded.order.end(), name) == loaded.order.end()) {
          loaded.order.push_back(name);
        }
      }
    }
    if (loaded.against.empty() && e.contains("against")) {
      loaded.against = e["against"].get<std::string>();
    }
    if (loaded.reference.is_null() && e.contains("reference") && e["reference"].is_object()) {
      loaded.reference = e["reference"];
    }
  }
  for (const auto& method_dir : fs::directory_iterator(dir)) {
    if (!method_dir.is_directory() || method_dir.path().filename() == "plots") continue;
    const std::string name = method_dir.path().filename().string();
    std::vector<fs::path> seeds;
    for (const auto& seed_dir : fs::directory_iterator(method_dir.path())) {
      if (!seed_dir.is_directory()) continue;
      if (fs::exists(seed_dir.path() / "summary.json")) {
        seeds.push_back(seed_dir.path());
        continue;
      }
      std::string why = "unfinished";
      const fs::path status = seed_dir.path() / "status.json";
      if (fs::exists(status)) {
        try {
          const Json j = ReadJsonFile(status.string());
          why = j.value("status", std::string("unfinished")) + ": " +
                j.value("message", std::string());
        } catch (const std::exception&) {  // unreadable status: the run is still unfinished
        }
      }
      loaded.unfinished.push_back(name + "/" + seed_dir.path().filename().string() + " (" + why +
                                  ")");
    }
    std::sort(seeds.begin(), seeds.end());
    for (const auto& p : seeds) {
      MethodRuns& runs = loaded.methods[name];
      runs.method = name;
      const std::string summary_path = (p / "summary.json").string();
      const Json raw = ReadJsonFile(summary_path);
      const CurriculumSummary summary = CurriculumSummary::FromJson(raw, summary_path);
      if (std::find(runs.seeds.begin(), runs.seeds.end(), summary.run.seed) != runs.seeds.end()) {
        throw UsageError("report: " + name + " seed " + std::to_string(summary.run.seed) +
                         " appears twice (" + summary_path + "); each seed may be reported once");
      }
      runs.single_task_expert = summary.run.single_task_expert;
      runs.reports_forward_transfer = summary.run.reports_forward_transfer;
      FillLegacyMetadata(raw, runs);
      runs.seeds.push_back(summary.run.seed);
      runs.summaries.push_back(summary);
      std::vector<std::string> names;
      runs.eval.push_back(ReadEvalCsv((p / "eval.csv").string(), &names));
      if (loaded.task_names.empty()) loaded.task_names = names;
      runs.train.push_back(fs::exists(p / "train.csv") ? ReadTrainCsv((p / "train.csv").string())
                                                       : std::vector<TrainRow>{});
      auto optional_json = [&p](const char* file) {
        return fs::exists(p / file) ? ReadJsonFile((p / file).string()) : Json::object();
      };
      runs.analysis.push_back(optional_json("analysis.json"));
      runs.action_probabilities.push_back(optional_json("action_probabilities.json"));
    }
    if (!loaded.methods.contains(name)) continue;
    if (std::find(loaded.order.begin(), loaded.order.end(), name) == loaded.order.end()) {
      loaded.order.push_back(name);
    }
  }
}

// "717.3 ± 2.9 ✓" from the experiment's reference entry [mean, half-width]; the mark says the
// measured mean lies inside the thesis's interval.
std::string ThesisCell(const Json& entry, const std::optional<metrics::MeanInterval>& measured,
                       int decimals) {
  if (!entry.is_array() || entry.size() != 2 || !entry[0].is_number() || !entry[1].is_number()) {
    return "";
  }
  const metrics::MeanInterval thesis{entry[0].get<double>(), entry[1].get<double>()};
  std::string text = report::FormatMeanInterval(thesis, decimals);
  if (measured && std::abs(measured->mean - thesis.mean) <= thesis.half_width) text += " ✓";
  return text;
}

}  // namespace

CurriculumReport BuildCurriculumReport(const std::vector<std::string>& dirs,
                                       const CurriculumReportOptions& options) {
  if (dirs.empty()) throw UsageError("report: give at least one run directory");
  if (options.forward_transfer != "training" && options.forward_transfer != "evaluation") {
    throw UsageError("--forward-transfer: '" + options.forward_transfer +
                     "' is not allowed; expected training or evaluation");
  }
  if (options.significance != "per-seed" && options.significance != "pooled") {
    throw UsageError("--ft-significance: '" + options.significance +
                     "' is not allowed; expected per-seed or pooled");
  }
  const bool training = options.forward_transfer == "training";
  Loaded loaded;
  loaded.against = options.against;
  for (const auto& d : dirs) {
    if (!fs::is_directory(d)) throw UsageError("report: '" + d + "' is not a directory");
    LoadDirectory(d, loaded);
  }
  if (!options.against.empty() && !loaded.methods.contains(options.against)) {
    std::string found;
    for (const auto& [name, runs] : loaded.methods) found += (found.empty() ? "" : ", ") + name;
    throw UsageError("--against '" + options.against +
                     "': no finished run of that method in the given directories (methods: " +
                     (found.empty() ? "none" : found) + "); no significance tests against it");
  }
  CurriculumReport report;
  report.task_names = loaded.task_names;
  for (const auto& name : loaded.order) {
    if (loaded.methods.contains(name)) report.methods.push_back(loaded.methods[name]);
  }
  if (report.methods.empty()) {
    throw UsageError("report: no finished run (DIR/<method>/seed<k>/summary.json) under " +
                     dirs[0]);
  }
  const auto columns = report::ThesisResultColumns();
  const Json& reference = loaded.reference;
  const bool with_thesis = reference.is_object() && reference.contains("methods");
  std::ostringstream md;
  std::vector<ResultRow> rows;
  size_t max_seeds = 0, min_seeds = SIZE_MAX;
  for (const auto& m : report.methods) {
    if (m.single_task_expert) continue;
    max_seeds = std::max(max_seeds, m.summaries.size());
    min_seeds = std::min(min_seeds, m.summaries.size());
    ResultRow row;
    row.method = m.method;
    row.cells.push_back(report::IntervalCell(TotalEval(m)));
    row.cells.push_back(m.reports_forward_transfer
                            ? report::IntervalCell(PooledForwardTransfer(m, training))
                            : std::nullopt);
    if (with_thesis) {
      const Json entry = reference["methods"].value(m.method, Json::object());
      row.extra.push_back(
          ThesisCell(entry.value("total_eval", Json()), row.cells[0], columns[0].decimals));
      row.extra.push_back(
          ThesisCell(entry.value("forward_transfer", Json()), row.cells[1], columns[1].decimals));
    }
    rows.push_back(std::move(row));
  }
  std::vector<std::string> extra_headers;
  if (with_thesis) extra_headers = {"Thesis Total Eval", "Thesis Fwd Trnsf."};
  md << report::ResultsTable(columns, rows, extra_headers);
  md << "\nMean ± 95% t-interval over seeds (" << (min_seeds == max_seeds ? "" : "up to ")
     << max_seeds << " per method); forward transfer pooled over seeds × tasks"
     << (training ? " (training curves, §5.5)" : " (evaluation windows)") << ".";
  if (with_thesis) {
    md << " Thesis: " << reference.value("source", std::string("the thesis's table"))
       << "; ✓ = the measured mean lies inside the thesis's interval.";
  }
  if (max_seeds < 2) {
    md << " One seed per method: no interval for the total evaluation (it needs at least 2 "
          "runs; the forward-transfer interval pools the tasks).";
  }
  md << "\n";
  if (!loaded.unfinished.empty()) {
    std::sort(loaded.unfinished.begin(), loaded.unfinished.end());
    md << "\nNot in the table — runs without a summary:";
    for (const auto& u : loaded.unfinished) md << "\n- " << u;
    md << "\n";
  }

  const MethodRuns* against = nullptr;
  for (const auto& m : report.methods) {
    if (m.method == loaded.against) against = &m;
  }
  const bool has_comparisons =
      std::any_of(report.methods.begin(), report.methods.end(),
                  [&](const MethodRuns& m) { return &m != against && !m.single_task_expert; });
  if (against != nullptr && has_comparisons) {
    const bool pooled = options.significance == "pooled";
    md << "\nSignificance against " << loaded.against << " (µ1 = " << loaded.against
       << ", µ2 = the row's method): two-sided Welch t-test p-value and bootstrap 95% CI of "
       << "µ1 − µ2 (" << options.bootstrap_resamples << " resamples); bold = significant at 5%. "
       << "Forward transfer is compared on "
       << (pooled ? "the values pooled over seeds × tasks (as the thesis)"
                  : "one mean per seed (independent runs; --ft-significance pooled for the "
                    "thesis's pooling)")
       << ". — = fewer than 2 values in a group (no test).\n\n";
    Rng rng(options.bootstrap_seed);
    metrics::BootstrapOptions bootstrap;
    bootstrap.resamples = options.bootstrap_resamples;
    auto ft_samples = [&](const MethodRuns& m) {
      return pooled ? PooledForwardTransfer(m, training) : PerSeedForwardTransfer(m, training);
    };
    std::vector<SignificanceRow> significance;
    for (const auto& m : report.methods) {
      if (&m == against || m.single_task_expert) continue;
      SignificanceRow row;
      row.method = m.method;
      row.cells.push_back(
          report::CompareSamples(TotalEval(*against), TotalEval(m), rng, bootstrap));
      if (m.reports_forward_transfer && against->reports_forward_transfer) {
        row.cells.push_back(
            report::CompareSamples(ft_samples(*against), ft_samples(m), rng, bootstrap));
      } else {
        row.cells.push_back(SignificanceCell{});
      }
      significance.push_back(std::move(row));
    }
    md << report::SignificanceTable(columns, significance);
  }
  if (options.per_task) {
    md << PerTaskForwardTransferSection(report.methods, report.task_names, training);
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

}  // namespace neuromod::lifelong
