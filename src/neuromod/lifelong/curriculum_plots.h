// The figures of `neuromod report`: lifelong evaluation curve with CI band (Fig. 5.2 left),
// per-task training curves (Fig. 5.2 right, Fig. 5.19), β coefficient heatmaps (Fig. 5.7/5.16)
// and pairwise mask-distance heatmaps (Fig. 5.15).
#ifndef NEUROMOD_LIFELONG_CURRICULUM_PLOTS_H_
#define NEUROMOD_LIFELONG_CURRICULUM_PLOTS_H_

#include <string>
#include <vector>

namespace neuromod::lifelong {

struct CurriculumReport;

// Writes the figures for `report` into `plot_dir`; returns the files written.
std::vector<std::string> WriteReportPlots(const CurriculumReport& report,
                                          const std::string& plot_dir);

// The mask methods' analysis figures (β heatmaps, mask distances) from their analysis.json.
std::vector<std::string> AnalysisPlots(const CurriculumReport& report, const std::string& plot_dir);

}  // namespace neuromod::lifelong

#endif  // NEUROMOD_LIFELONG_CURRICULUM_PLOTS_H_
