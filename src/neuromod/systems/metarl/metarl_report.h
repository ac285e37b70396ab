// `neuromod report DIR...` for meta-RL runs (thesis Ch. 4: Figs. 4.2a, 4.6 and 4.13 as tables and
// curves, Figs. 4.8–4.12 and 4.14–4.17 as CKA heatmaps). The run directories are pooled as runs
// of one experiment (experiment.yaml of the first names it); every DIR/<policy>/seed<k>/ with a
// summary.json is one sample.
//
// Markdown: the meta-test return and success rate per policy × update step 0..K (mean ± 95% t
// interval over seeds), the parameter count per policy, Welch t-test p-values and bootstrap CIs
// of each policy against the reference policy (`against`, default the experiment's: spn) per
// update step, the mean off-diagonal CKA per policy, layer and activity before and after the
// inner updates, and the thesis's claims from the experiment's `reference:`. PNGs under
// DIR/plots/: meta-test return and success per update step with 95% CI bands over seeds, the
// meta-test during training, and tasks × tasks CKA heatmaps (first seed's final policy) per
// policy, layer and activity at update 0 and after the last update.
#ifndef NEUROMOD_SYSTEMS_METARL_METARL_REPORT_H_
#define NEUROMOD_SYSTEMS_METARL_METARL_REPORT_H_

#include <cstdint>
#include <string>
#include <vector>

namespace neuromod::metarl {

struct MetaRlReportOptions {
  std::string against;  // "" = the experiment's reference policy
  bool plots = true;
  int bootstrap_resamples = 10000;
  uint64_t bootstrap_seed = 0;
};

struct MetaRlReport {
  std::string markdown;            // also written to dirs[0]/report.md
  std::vector<std::string> plots;  // PNG files written
};

// Throws UsageError if no run under `dirs` has a summary.
MetaRlReport BuildMetaRlReport(const std::vector<std::string>& dirs,
                               const MetaRlReportOptions& options);

}  // namespace neuromod::metarl

#endif  // NEUROMOD_SYSTEMS_METARL_METARL_REPORT_H_
