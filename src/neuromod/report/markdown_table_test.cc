#include "neuromod/report/markdown_table.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "neuromod/core/error.h"

namespace neuromod::report {
namespace {
namespace markdown_table_test {

using metrics::BootstrapInterval;
using metrics::MeanInterval;

TEST(MarkdownTableTest, FormatMeanInterval) {
  EXPECT_EQ(FormatMeanInterval({717.3333, 2.8699}, 1), "717.3 \u00b1 2.9");
  EXPECT_EQ(FormatMeanInterval({0.6789, 0.0712}, 2), "0.68 \u00b1 0.07");
  EXPECT_EQ(FormatMeanInterval({-0.004, 0.2}, 2), "0.00 \u00b1 0.20");  // no "-0.00"
  EXPECT_EQ(FormatMeanInterval({5.0, std::numeric_limits<double>::quiet_NaN()}, 1), "5.0");
}

TEST(MarkdownTableTest, FormatFixedRoundsAndDropsTheSignOfZero) {
  EXPECT_EQ(FormatFixed(0.965, 4), "0.9650");
  EXPECT_EQ(FormatFixed(78.5, 0), "78");  // round-half-even of the binary value, as printf
  EXPECT_EQ(FormatFixed(-12.345, 1), "-12.3");
  EXPECT_EQ(FormatFixed(-0.0004, 3), "0.000");
}

TEST(MarkdownTableTest, IntervalCellIsEmptyForNoSample) {
  EXPECT_FALSE(IntervalCell(std::vector<double>{}).has_value());
  const std::vector<double> v = {1.0, 2.0, 3.0};
  const auto cell = IntervalCell(v);
  ASSERT_TRUE(cell.has_value());
  EXPECT_DOUBLE_EQ(cell->mean, 2.0);
  EXPECT_NEAR(cell->half_width, 4.302653 / std::sqrt(3.0), 1e-6);  // t(0.975, 2) · s / √n, s = 1
}

TEST(MarkdownTableTest, FormatPValueAndInterval) {
  EXPECT_EQ(FormatPValue(5.82e-9), "5.82e-09");
  EXPECT_EQ(FormatPValue(1.0), "1.00e+00");
  EXPECT_EQ(FormatInterval(-21.0, -13.666, 2), "[-21.00, -13.67]");
}

TEST(MarkdownTableTest, ResultsTableInThesisFormat) {
  const std::vector<ResultRow> rows = {
      {"mask-ri", {MeanInterval{699.333, 12.75}, std::nullopt}},
      {"mask-blc", {MeanInterval{717.333, 2.87}, MeanInterval{0.68, 0.07}}},
  };
  EXPECT_EQ(ResultsTable(ThesisResultColumns(), rows),
            "| Method | Total Eval | Fwd Trnsf. |\n"
            "|---|---|---|\n"
            "| mask-ri | 699.3 \u00b1 12.8 | \u2014 |\n"
            "| mask-blc | 717.3 \u00b1 2.9 | 0.68 \u00b1 0.07 |\n");
}

TEST(MarkdownTableTest, ResultsTableRejectsWrongCellCount) {
  EXPECT_THROW(ResultsTable(ThesisResultColumns(), {{"ppo", {MeanInterval{1, 1}}}}), UsageError);
}

TEST(MarkdownTableTest, SignificanceTableBoldsSignificantEntries) {
  const std::vector<SignificanceRow> rows = {
      {"ppo",
       {SignificanceCell{5.82e-9, BootstrapInterval{546.0, 540.0, 552.0}},
        SignificanceCell{0.116, BootstrapInterval{0.2, -0.03, 0.47}}}},
      {"mask-ri", {SignificanceCell{1.0, BootstrapInterval{0.0, -5.67, 5.67}}, SignificanceCell{}}},
  };
  EXPECT_EQ(SignificanceTable(ThesisResultColumns(), rows),
            "| Method | Total Eval p-value | Total Eval BCI | Fwd Trnsf. p-value | Fwd Trnsf. BCI "
            "|\n"
            "|---|---|---|---|---|\n"
            "| ppo | **5.82e-09** | **[540.0, 552.0]** | 1.16e-01 | [-0.03, 0.47] |\n"
            "| mask-ri | 1.00e+00 | [-5.7, 5.7] | \u2014 | \u2014 |\n");
}

TEST(MarkdownTableTest, CompareSamplesComputesWelchAndBootstrap) {
  const std::vector<double> reference = {1, 2, 3, 4};
  const std::vector<double> other = {2, 4, 6, 8, 10};
  Rng rng(5);
  const SignificanceCell cell = CompareSamples(reference, other, rng);
  ASSERT_TRUE(cell.p_value.has_value());
  EXPECT_NEAR(*cell.p_value, 0.069133593192392413, 1e-12);  // see statistics_test
  ASSERT_TRUE(cell.interval.has_value());
  EXPECT_DOUBLE_EQ(cell.interval->estimate, -3.5);
  EXPECT_LT(cell.interval->lo, -3.5);
  EXPECT_GT(cell.interval->hi, -3.5);
  // One value in a sample: neither a Welch test nor a (degenerate, [d, d]) bootstrap interval.
  const SignificanceCell single = CompareSamples(std::vector<double>{3}, other, rng);
  EXPECT_FALSE(single.p_value.has_value());
  EXPECT_FALSE(single.interval.has_value());
  EXPECT_FALSE(CompareSamples(std::vector<double>{}, other, rng).interval.has_value());
}

}  // namespace markdown_table_test
}  // namespace
}  // namespace neuromod::report
