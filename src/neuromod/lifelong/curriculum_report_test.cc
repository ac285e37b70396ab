#include "neuromod/lifelong/curriculum_report.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "neuromod/core/files.h"

namespace neuromod::lifelong {
namespace {
namespace curriculum_report_test {
namespace fs = std::filesystem;

// Writes a finished run: summary.json plus a 2-task eval.csv with 2 points per task.
void WriteRun(const fs::path& dir, const std::string& method, int seed, double total,
              std::vector<double> ft, bool expert = false) {
  const fs::path d = dir / method / ("seed" + std::to_string(seed));
  CurriculumSummary s;
  s.run.experiment = "toy";
  s.run.method = method;
  s.run.seed = static_cast<uint64_t>(seed);
  s.run.single_task_expert = expert;
  s.total_eval = total;
  double sum = 0;
  for (double v : ft) {
    s.forward_transfer.per_task.push_back(v);
    sum += v;
  }
  s.forward_transfer.mean = sum / static_cast<double>(ft.size());
  s.final_eval = {1.0, 0.5};
  s.Write((d / "summary.json").string());
  WriteFileAtomic((d / "eval.csv").string(),
                  "iteration,env_steps,task,a,b\n10,100,0,0,0\n20,200,0,1,0\n30,300,1,1,0.5\n"
                  "40,400,1,1," +
                      std::to_string(seed % 2) + "\n");
}

fs::path Fresh(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() / ("neuromod_report_" + name + std::to_string(::getpid()));
  fs::remove_all(dir);
  return dir;
}

TEST(Report, ThesisStyleTableWithTIntervalsAndSignificance) {
  const fs::path dir = Fresh("table");
  WriteFileAtomic((dir / "experiment.yaml").string(),
                  "experiment: toy\nmethods: [mask-lc, ppo]\nagainst: mask-lc\n");
  // mask-lc totals 10, 12, 14: mean 12, s = 2, half-width t_{.975,2}·2/√3 = 4.968.
  WriteRun(dir, "mask-lc", 0, 10, {0.5, 0.5});
  WriteRun(dir, "mask-lc", 1, 12, {0.5, 0.5});
  WriteRun(dir, "mask-lc", 2, 14, {0.5, 1.0});
  WriteRun(dir, "ppo", 0, 3, {0.0, 0.1});
  WriteRun(dir, "ppo", 1, 3, {0.0, -0.1});
  WriteRun(dir, "ppo", 2, 4, {0.2, 0.0});
  WriteRun(dir, "ste", 0, 1, {0.0, 0.0}, /*expert=*/true);
  CurriculumReportOptions options;
  options.bootstrap_resamples = 2000;
  const CurriculumReport report = BuildCurriculumReport({dir.string()}, options);
  // mask-lc FT pooled over seeds × tasks: 0.5,0.5,0.5,0.5,0.5,1.0 -> mean 0.583, s = 0.2041,
  // half-width t_{.975,5}·s/√6 = 2.5706·0.0833 = 0.214.
  EXPECT_NE(report.markdown.find("| mask-lc | 12.0 ± 5.0 | 0.58 ± 0.21 |"), std::string::npos)
      << report.markdown;
  EXPECT_NE(report.markdown.find("Significance against mask-lc"), std::string::npos);
  EXPECT_NE(report.markdown.find("one mean per seed"), std::string::npos);
  EXPECT_NE(report.markdown.find("| ppo | "), std::string::npos);
  EXPECT_EQ(report.markdown.find("| ste |"), std::string::npos);  // the expert is no row
  EXPECT_EQ(ReadFile((dir / "report.md").string()), report.markdown);
  ASSERT_GE(report.plots.size(), 2u);
  for (const auto& p : report.plots) EXPECT_GT(fs::file_size(p), 1000u) << p;
  // Pooled significance, as the thesis: stated in the text.
  options.significance = "pooled";
  options.plots = false;
  EXPECT_NE(BuildCurriculumReport({dir.string()}, options).markdown.find("pooled over seeds"),
            std::string::npos);
  fs::remove_all(dir);
}

TEST(Report, OneSeedGivesNoIntervalsAndNoTests) {
  const fs::path dir = Fresh("one");
  WriteFileAtomic((dir / "experiment.yaml").string(),
                  "experiment: toy\nmethods: [mask-lc, ppo]\nagainst: mask-lc\n");
  WriteRun(dir, "mask-lc", 0, 10, {0.5, 0.5});
  WriteRun(dir, "ppo", 0, 3, {0.0, 0.1});
  CurriculumReportOptions options;
  options.plots = false;
  const std::string md = BuildCurriculumReport({dir.string()}, options).markdown;
  // The total has no interval; forward transfer pools this seed's two tasks (0.5, 0.5).
  EXPECT_NE(md.find("| mask-lc | 10.0 | 0.50 ± 0.00 |"), std::string::npos) << md;
  EXPECT_NE(md.find("no interval"), std::string::npos) << md;
  // No degenerate bootstrap interval, nothing bold.
  EXPECT_EQ(md.find("**"), std::string::npos) << md;
  EXPECT_NE(md.find("| ppo | — | — | — | — |"), std::string::npos) << md;
  fs::remove_all(dir);
}

TEST(Report, TheThesisFiguresStandBesideTheMeasuredOnes) {
  const fs::path dir = Fresh("thesis");
  WriteFileAtomic((dir / "experiment.yaml").string(),
                  "experiment: toy\nmethods: [mask-lc, ppo]\nagainst: mask-lc\n"
                  "reference:\n  source: \"Table 9.9\"\n  methods:\n"
                  "    mask-lc: {total_eval: [11.0, 2.0], forward_transfer: [0.1, 0.1]}\n"
                  "    ppo: {total_eval: [100.0, 1.0]}\n");
  for (int s = 0; s < 3; ++s) WriteRun(dir, "mask-lc", s, 10 + 2 * s, {0.5, 0.5});
  for (int s = 0; s < 3; ++s) WriteRun(dir, "ppo", s, 3, {0.0, 0.1});
  CurriculumReportOptions options;
  options.plots = false;
  const std::string md = BuildCurriculumReport({dir.string()}, options).markdown;
  EXPECT_NE(md.find("| Thesis Total Eval | Thesis Fwd Trnsf. |"), std::string::npos) << md;
  // 12.0 lies inside 11 ± 2 (✓); FT 0.50 does not lie inside 0.1 ± 0.1; ppo has no FT figure.
  EXPECT_NE(md.find("| 11.0 ± 2.0 ✓ | 0.10 ± 0.10 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| 100.0 ± 1.0 | — |"), std::string::npos) << md;
  EXPECT_NE(md.find("Table 9.9"), std::string::npos) << md;
  fs::remove_all(dir);
}

TEST(Report, UnfinishedRunsAreListed) {
  const fs::path dir = Fresh("unfinished");
  WriteFileAtomic((dir / "experiment.yaml").string(), "experiment: toy\nmethods: [ppo]\n");
  WriteRun(dir, "ppo", 0, 3, {0.0, 0.1});
  WriteFileAtomic((dir / "ppo" / "seed1" / "status.json").string(),
                  R"({"status": "failed", "message": "loss is NaN"})");
  CurriculumReportOptions options;
  options.plots = false;
  const std::string md = BuildCurriculumReport({dir.string()}, options).markdown;
  EXPECT_NE(md.find("ppo/seed1 (failed: loss is NaN)"), std::string::npos) << md;
  fs::remove_all(dir);
}

TEST(Report, PerTaskForwardTransferTableAsTheThesisAppendix) {
  const fs::path dir = Fresh("per_task");
  WriteFileAtomic((dir / "experiment.yaml").string(),
                  "experiment: toy\nmethods: [mask-lc, mask-ri, ppo]\nagainst: mask-lc\n");
  // mask-lc task 1: 0.2, 0.4, 0.6 -> 0.40, s = 0.2, half-width t_{.975,2}·0.2/√3 = 0.497;
  // task 2: 1.0 each -> 1.00 ± 0.00; seed means 0.6, 0.7, 0.8 -> 0.70 ± 0.25.
  WriteRun(dir, "mask-lc", 0, 10, {0.2, 1.0});
  WriteRun(dir, "mask-lc", 1, 12, {0.4, 1.0});
  WriteRun(dir, "mask-lc", 2, 14, {0.6, 1.0});
  // Mask_RI learns each task from scratch: it reports no forward transfer and gets no row.
  for (int s = 0; s < 3; ++s) WriteRun(dir, "mask-ri", s, 12, {0.0, 0.0});
  // ppo has one seed only: means without intervals.
  WriteRun(dir, "ppo", 0, 3, {-0.5, 0.3});
  for (int s = 0; s < 3; ++s) WriteRun(dir, "ste", s, 1, {0.0, 0.0}, /*expert=*/true);
  // The fixture's mask-ri says it reports no forward transfer, as real Mask_RI summaries do.
  for (int s = 0; s < 3; ++s) {
    const std::string path =
        (dir / "mask-ri" / ("seed" + std::to_string(s)) / "summary.json").string();
    CurriculumSummary summary = CurriculumSummary::Read(path);
    summary.run.reports_forward_transfer = false;
    summary.Write(path);
  }
  CurriculumReportOptions options;
  options.plots = false;
  EXPECT_EQ(BuildCurriculumReport({dir.string()}, options).markdown.find("per task"),
            std::string::npos);  // only when asked
  options.per_task = true;
  const std::string md = BuildCurriculumReport({dir.string()}, options).markdown;
  EXPECT_NE(md.find("Forward transfer per task (training curves"), std::string::npos) << md;
  EXPECT_NE(md.find("| Method | 1 | 2 | Avg |"), std::string::npos) << md;
  EXPECT_NE(md.find("| mask-lc | 0.40 ± 0.50 | 1.00 ± 0.00 | 0.70 ± 0.25 |"), std::string::npos)
      << md;
  EXPECT_NE(md.find("| ppo | -0.50 | 0.30 | -0.10 |"), std::string::npos) << md;
  EXPECT_EQ(md.find("| mask-ri | 0.00"), std::string::npos) << md;
  EXPECT_EQ(md.find("| ste | 0.00"), std::string::npos) << md;
  EXPECT_NE(md.find("Tasks: 1 = a, 2 = b."), std::string::npos) << md;
  fs::remove_all(dir);
}

TEST(Report, PerTaskWithoutExpertRunsSaysWhy) {
  const fs::path dir = Fresh("per_task_no_expert");
  WriteFileAtomic((dir / "experiment.yaml").string(), "experiment: toy\nmethods: [ppo]\n");
  WriteRun(dir, "ppo", 0, 3, {0.0, 0.1});
  // No expert: the forward-transfer pass leaves per_task empty and mean unset.
  const std::string path = (dir / "ppo" / "seed0" / "summary.json").string();
  CurriculumSummary summary = CurriculumSummary::Read(path);
  summary.forward_transfer = {};
  summary.Write(path);
  CurriculumReportOptions options;
  options.plots = false;
  options.per_task = true;
  const std::string md = BuildCurriculumReport({dir.string()}, options).markdown;
  EXPECT_NE(md.find("No method has a forward transfer"), std::string::npos) << md;
  fs::remove_all(dir);
}

TEST(Report, EmptyDirectoryIsAUsageError) {
  const fs::path dir = Fresh("empty");
  fs::create_directories(dir);
  EXPECT_THROW(BuildCurriculumReport({dir.string()}, {}), UsageError);
  fs::remove_all(dir);
}

}  // namespace curriculum_report_test
}  // namespace
}  // namespace neuromod::lifelong
