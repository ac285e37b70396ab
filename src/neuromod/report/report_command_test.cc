#include "neuromod/report/report_command.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "neuromod/core/files.h"

namespace neuromod::report {
namespace {
namespace fs = std::filesystem;

// Writes a finished run: summary.json plus a 2-task eval.csv with 2 points per task.
void WriteRun(const fs::path& dir, const std::string& method, int seed, double total,
              std::vector<double> ft) {
  const fs::path d = dir / method / ("seed" + std::to_string(seed));
  Json per_task = Json::array();
  for (double v : ft) per_task.push_back(v);
  Json summary = {{"experiment", "toy"},
                  {"method", method},
                  {"seed", seed},
                  {"total_eval", total},
                  {"forward_transfer", {{"mean", nullptr}, {"per_task", per_task}}}};
  WriteFileAtomic((d / "summary.json").string(), summary.dump());
  WriteFileAtomic((d / "eval.csv").string(),
                  "iteration,env_steps,task,a,b\n10,100,0,0,0\n20,200,0,1,0\n30,300,1,1,0.5\n"
                  "40,400,1,1," +
                      std::to_string(seed % 2) + "\n");
}

TEST(Report, ThesisStyleTableWithTIntervalsAndSignificance) {
  const fs::path dir =
      fs::temp_directory_path() / ("neuromod_report_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  WriteFileAtomic((dir / "experiment.yaml").string(),
                  "experiment: toy\nmethods: [mask-lc, ppo]\nagainst: mask-lc\n");
  // mask-lc totals 10, 12, 14: mean 12, s = 2, half-width t_{.975,2}·2/√3 = 4.968.
  WriteRun(dir, "mask-lc", 0, 10, {0.5, 0.5});
  WriteRun(dir, "mask-lc", 1, 12, {0.5, 0.5});
  WriteRun(dir, "mask-lc", 2, 14, {0.5, 1.0});
  WriteRun(dir, "ppo", 0, 3, {0.0, 0.1});
  WriteRun(dir, "ppo", 1, 3, {0.0, -0.1});
  WriteRun(dir, "ppo", 2, 4, {0.2, 0.0});
  ReportOptions options;
  options.bootstrap_resamples = 2000;
  const RunReport report = BuildRunReport({dir.string()}, options);
  EXPECT_NE(report.markdown.find("| mask-lc | 12.0 ± 5.0 | 0.58 ± 0.21 |"), std::string::npos)
      << report.markdown;
  // mask-lc FT pooled over seeds × tasks: 0.5,0.5,0.5,0.5,0.5,1.0 -> mean 0.583, s = 0.2041,
  // half-width t_{.975,5}·s/√6 = 2.5706·0.0833 = 0.214.
  EXPECT_NE(report.markdown.find("0.58 ± 0.21"), std::string::npos) << report.markdown;
  EXPECT_NE(report.markdown.find("Significance against mask-lc"), std::string::npos);
  EXPECT_NE(report.markdown.find("| ppo | "), std::string::npos);
  EXPECT_EQ(ReadFile((dir / "report.md").string()), report.markdown);
  ASSERT_GE(report.plots.size(), 2u);
  for (const auto& p : report.plots) EXPECT_GT(fs::file_size(p), 1000u) << p;
  fs::remove_all(dir);
}

TEST(Report, EmptyDirectoryIsAUsageError) {
  const fs::path dir =
      fs::temp_directory_path() / ("neuromod_report_empty" + std::to_string(::getpid()));
  fs::create_directories(dir);
  EXPECT_THROW(BuildRunReport({dir.string()}, {}), UsageError);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace neuromod::report
