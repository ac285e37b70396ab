// `neuromod report DIR` for PENN-A runs (thesis Ch. 3, §3.5–3.6).
//
// Table: one row per method, mean ± 95% t-interval over seeds (metrics/statistics.h) of the
// best fitness at the last generation, of the best fitness averaged over the last 10
// generations (the per-generation best is noisy: every generation draws new goals and switch
// points), of the maximum best fitness and of the final population mean, beside the optimal
// fitness (docs/penna.md) and the target (0.9 × optimal): the first generation whose
// best reached it and how many seeds did. The thesis's statements (its Figs. 3.4, 3.6 and 3.9
// give curves, not numbers) are printed from the experiment's `reference:` table.
// Plots (report/plots.h): best and mean fitness per generation and against the episodes the
// population consumed (the thesis's horizontal axis), mean and 95% band over seeds, with the
// optimum (Figs. 3.4, 3.6, 3.9); with `analysis`, the network analysis of penna_analysis.h
// (Figs. 3.7, 3.8 and the evolved network) for the best genome of the first seed.
#ifndef NEUROMOD_SYSTEMS_PENNA_PENNA_REPORT_H_
#define NEUROMOD_SYSTEMS_PENNA_PENNA_REPORT_H_

#include <string>
#include <vector>

namespace neuromod::systems::penna {

struct PennaReportOptions {
  bool plots = true;
  bool analysis = true;  // Figs. 3.7/3.8 and the network drawing (needs the run's checkpoint)
};

struct PennaReport {
  std::string markdown;
  std::vector<std::string> plots;
};

// Throws UsageError if no finished run (DIR/<method>/seed<k>/summary.json) is found.
PennaReport BuildPennaReport(const std::vector<std::string>& dirs,
                             const PennaReportOptions& options);

}  // namespace neuromod::systems::penna

#endif  // NEUROMOD_SYSTEMS_PENNA_PENNA_REPORT_H_
