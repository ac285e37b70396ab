// Markdown tables in the thesis's format (Chapter 5).
//
// Results tables (Tables 5.1–5.6): one row per method, columns "Total Eval" and "Fwd Trnsf.",
// each cell `mean ± half-width of the 95% t confidence interval`, an em dash where a metric does
// not apply (e.g. forward transfer of Mask_RI, whose tasks are learned independently).
// Significance tables (§5.9.1, Tables 5.7–5.13): each method against a reference method (Mask_LC
// in the thesis), per metric the two-sided Welch t-test p-value and the bootstrap confidence
// interval of µ1 − µ2, µ1 being the reference. The thesis colours significant cells green; here
// they are printed in bold (p < alpha, or an interval that excludes 0).
#ifndef NEUROMOD_REPORT_MARKDOWN_TABLE_H_
#define NEUROMOD_REPORT_MARKDOWN_TABLE_H_

#include <optional>
#include <span>
#include <string>
#include <vector>

#include "neuromod/core/rng.h"
#include "neuromod/metrics/statistics.h"

namespace neuromod::report {

// `value` with `decimals` digits after the point ("%.*f"); a value that rounds to zero prints
// without a sign ("0.00", never "-0.00").
std::string FormatFixed(double value, int decimals);

// "717.3 ± 2.9" with `decimals` digits after the point. A NaN half-width (a single sample) prints
// the mean alone: "717.3".
std::string FormatMeanInterval(const metrics::MeanInterval& value, int decimals);

// A p-value in scientific notation with 2 decimals, as in the thesis: "5.82e-09", "1.00e+00".
std::string FormatPValue(double p);

// A results-table cell for a sample that may be empty (a method with no finished run): the mean
// and 95% t interval, or nullopt, which the table prints as a dash.
std::optional<metrics::MeanInterval> IntervalCell(std::span<const double> values);

// "[-21.00, -13.67]".
std::string FormatInterval(double lo, double hi, int decimals);

struct TableColumn {
  std::string header;
  int decimals = 2;
};

// The thesis's columns: Total Eval with 1 decimal, Fwd Trnsf. with 2.
std::vector<TableColumn> ThesisResultColumns();

struct ResultRow {
  std::string method;
  // One entry per column; nullopt prints "—".
  std::vector<std::optional<metrics::MeanInterval>> cells;
  // Free-text cells after the numeric ones (e.g. the thesis's figures), one per extra header.
  std::vector<std::string> extra = {};
};

// | Method | <headers...> | <extra headers...> |, then one line per row. Throws UsageError if a
// row's cell count differs from the column count.
std::string ResultsTable(const std::vector<TableColumn>& columns,
                         const std::vector<ResultRow>& rows,
                         const std::vector<std::string>& extra_headers = {});

struct SignificanceCell {
  std::optional<double> p_value;  // nullopt where the test is undefined (fewer than 2 samples)
  std::optional<metrics::BootstrapInterval> interval;
};

// Welch p-value and bootstrap CI of mean(reference) − mean(other), both only when each sample
// has at least 2 values (with one value per group a test is undefined and a bootstrap interval
// degenerates to a point); an empty cell otherwise.
SignificanceCell CompareSamples(std::span<const double> reference, std::span<const double> other,
                                Rng& rng, const metrics::BootstrapOptions& options = {});

struct SignificanceRow {
  std::string method;
  std::vector<SignificanceCell> cells;  // one per metric; an empty cell prints "—"
};

// | Method | <m> p-value | <m> BCI | ... | with the columns' decimals used for the intervals.
// Significant entries (p < alpha; interval not containing 0) are bold.
std::string SignificanceTable(const std::vector<TableColumn>& metrics,
                              const std::vector<SignificanceRow>& rows, double alpha = 0.05);

}  // namespace neuromod::report

#endif  // NEUROMOD_REPORT_MARKDOWN_TABLE_H_
