#include "neuromod/report/markdown_table.h"

#include <cmath>
#include <cstdio>

#include "neuromod/core/error.h"

namespace neuromod::report {
namespace {

constexpr const char* kDash = "\u2014";

std::string Bold(const std::string& text, bool bold) { return bold ? "**" + text + "**" : text; }

std::string Line(const std::vector<std::string>& cells) {
  std::string line = "|";
  for (const auto& cell : cells) line += " " + cell + " |";
  return line + "\n";
}

std::string Separator(size_t columns) {
  std::string line = "|";
  for (size_t i = 0; i < columns; ++i) line += "---|";
  return line + "\n";
}

}  // namespace

std::string FormatFixed(double value, int decimals) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.*f", decimals, value);
  std::string text(buffer);
  if (text.front() == '-' && text.find_first_not_of("-0.") == std::string::npos) text.erase(0, 1);
  return text;
}

std::optional<metrics::MeanInterval> IntervalCell(std::span<const double> values) {
  if (values.empty()) return std::nullopt;
  return metrics::MeanCI95(values);
}

std::string FormatMeanInterval(const metrics::MeanInterval& value, int decimals) {
  if (std::isnan(value.half_width)) return FormatFixed(value.mean, decimals);
  return FormatFixed(value.mean, decimals) + " \u00b1 " + FormatFixed(value.half_width, decimals);
}

std::string FormatPValue(double p) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.2e", p);
  return buffer;
}

std::string FormatInterval(double lo, double hi, int decimals) {
  return "[" + FormatFixed(lo, decimals) + ", " + FormatFixed(hi, decimals) + "]";
}

std::vector<TableColumn> ThesisResultColumns() { return {{"Total Eval", 1}, {"Fwd Trnsf.", 2}}; }

std::string ResultsTable(const std::vector<TableColumn>& columns,
                         const std::vector<ResultRow>& rows,
                         const std::vector<std::string>& extra_headers) {
  std::vector<std::string> header = {"Method"};
  for (const auto& column : columns) header.push_back(column.header);
  for (const auto& h : extra_headers) header.push_back(h);
  std::string table = Line(header) + Separator(header.size());
  for (const auto& row : rows) {
    if (row.cells.size() != columns.size()) {
      throw UsageError(internal::Concat("results row '", row.method, "' has ", row.cells.size(),
                                        " cells for ", columns.size(), " columns"));
    }
    std::vector<std::string> cells = {row.method};
    for (size_t c = 0; c < columns.size(); ++c) {
      cells.push_back(row.cells[c] ? FormatMeanInterval(*row.cells[c], columns[c].decimals)
                                   : kDash);
    }
    for (size_t e = 0; e < extra_headers.size(); ++e) {
      cells.push_back(e < row.extra.size() && !row.extra[e].empty() ? row.extra[e] : kDash);
    }
    table += Line(cells);
  }
  return table;
}

SignificanceCell CompareSamples(std::span<const double> reference, std::span<const double> other,
                                Rng& rng, const metrics::BootstrapOptions& options) {
  SignificanceCell cell;
  if (reference.size() < 2 || other.size() < 2) return cell;
  cell.p_value = metrics::WelchTTest(reference, other).p_value;
  cell.interval = metrics::BootstrapMeanDifference(reference, other, rng, options);
  return cell;
}

std::string SignificanceTable(const std::vector<TableColumn>& metrics,
                              const std::vector<SignificanceRow>& rows, double alpha) {
  std::vector<std::string> header = {"Method"};
  for (const auto& metric : metrics) {
    header.push_back(metric.header + " p-value");
    header.push_back(metric.header + " BCI");
  }
  std::string table = Line(header) + Separator(header.size());
  for (const auto& row : rows) {
    if (row.cells.size() != metrics.size()) {
      throw UsageError(internal::Concat("significance row '", row.method, "' has ",
                                        row.cells.size(), " cells for ", metrics.size(),
                                        " metrics"));
    }
    std::vector<std::string> cells = {row.method};
    for (size_t m = 0; m < metrics.size(); ++m) {
      const SignificanceCell& cell = row.cells[m];
      cells.push_back(cell.p_value ? Bold(FormatPValue(*cell.p_value), *cell.p_value < alpha)
                                   : kDash);
      if (cell.interval) {
        const bool excludes_zero = cell.interval->lo > 0.0 || cell.interval->hi < 0.0;
        cells.push_back(
            Bold(FormatInterval(cell.interval->lo, cell.interval->hi, metrics[m].decimals),
                 excludes_zero));
      } else {
        cells.push_back(kDash);
      }
    }
    table += Line(cells);
  }
  return table;
}

}  // namespace neuromod::report
