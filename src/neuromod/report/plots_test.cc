#include "neuromod/report/plots.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "neuromod/core/error.h"
#include "neuromod/report/png_canvas.h"

namespace neuromod::report {
namespace {
namespace plots_test {

namespace fs = std::filesystem;

// Output directory; the PNGs are left there for inspection.
std::string OutDir() {
  const fs::path dir = fs::path(::testing::TempDir()) / "neuromod_plots_test";
  fs::create_directories(dir);
  return dir.string();
}

std::string OutPath(const std::string& name) { return (fs::path(OutDir()) / name).string(); }

struct Rgb {
  int r, g, b;
};

Rgb PixelAt(const RasterImage& image, double x, double y) {
  const int px = static_cast<int>(std::floor(x));
  const int py = static_cast<int>(std::floor(y));
  EXPECT_GE(px, 0);
  EXPECT_GE(py, 0);
  EXPECT_LT(px, image.width);
  EXPECT_LT(py, image.height);
  return {image.At(px, py, 0), image.At(px, py, 1), image.At(px, py, 2)};
}

Rgb To255(Color c) {
  return {static_cast<int>(std::lround(c.r * 255)), static_cast<int>(std::lround(c.g * 255)),
          static_cast<int>(std::lround(c.b * 255))};
}

// Colour of `c` with opacity `alpha` over white.
Rgb OverWhite(Color c, double alpha) {
  return To255({1.0 - alpha + alpha * c.r, 1.0 - alpha + alpha * c.g, 1.0 - alpha + alpha * c.b});
}

::testing::AssertionResult Near(Rgb actual, Rgb expected, int tolerance) {
  if (std::abs(actual.r - expected.r) <= tolerance &&
      std::abs(actual.g - expected.g) <= tolerance &&
      std::abs(actual.b - expected.b) <= tolerance) {
    return ::testing::AssertionSuccess();
  }
  return ::testing::AssertionFailure()
         << "pixel (" << actual.r << "," << actual.g << "," << actual.b << ") vs expected ("
         << expected.r << "," << expected.g << "," << expected.b << ") ±" << tolerance;
}

// Number of pixels in the rectangle whose colour is within `tolerance` of `color`.
int CountNear(const RasterImage& image, Rect rect, Rgb color, int tolerance) {
  int count = 0;
  for (int y = std::max(0, static_cast<int>(rect.y));
       y < std::min<int>(image.height, rect.Bottom()); ++y) {
    for (int x = std::max(0, static_cast<int>(rect.x));
         x < std::min<int>(image.width, rect.Right()); ++x) {
      if (Near({image.At(x, y, 0), image.At(x, y, 1), image.At(x, y, 2)}, color, tolerance)) {
        ++count;
      }
    }
  }
  return count;
}

TEST(PngCanvasTest, FillWriteAndReadBack) {
  Canvas canvas(40, 30);
  canvas.FillRect({10, 5, 20, 10}, Rgb255(200, 30, 60));
  const std::string path = OutPath("canvas.png");
  canvas.WritePng(path);
  EXPECT_FALSE(fs::exists(path + ".tmp"));
  const RasterImage image = ReadPng(path);
  EXPECT_EQ(image.width, 40);
  EXPECT_EQ(image.height, 30);
  EXPECT_EQ(image.channels, 4);
  EXPECT_TRUE(Near(PixelAt(image, 15, 10), {200, 30, 60}, 0));
  EXPECT_TRUE(Near(PixelAt(image, 5, 5), {255, 255, 255}, 0));
  EXPECT_EQ(image.At(5, 5, 3), 255);
  EXPECT_THROW(ReadPng(OutPath("does_not_exist.png")), RuntimeFailure);
  EXPECT_THROW(Canvas(0, 10), UsageError);
  EXPECT_THROW(canvas.WritePng(OutPath("no_such_dir/x.png")), RuntimeFailure);
}

TEST(PngCanvasTest, DrawImageUpscalesWithNearestNeighbour) {
  // 2x2 grayscale: 0, 255 / 128, 64, drawn at 10x scale.
  const RasterImage gray{2, 2, 1, {0, 255, 128, 64}};
  Canvas canvas(30, 30, Rgb255(0, 0, 255));
  canvas.DrawImage(gray, {5, 5, 20, 20});
  const RasterImage out = canvas.Snapshot();
  EXPECT_TRUE(Near(PixelAt(out, 6, 6), {0, 0, 0}, 0));
  EXPECT_TRUE(Near(PixelAt(out, 14, 14), {0, 0, 0}, 0));
  EXPECT_TRUE(Near(PixelAt(out, 16, 6), {255, 255, 255}, 0));
  EXPECT_TRUE(Near(PixelAt(out, 6, 16), {128, 128, 128}, 0));
  EXPECT_TRUE(Near(PixelAt(out, 24, 24), {64, 64, 64}, 0));
  EXPECT_TRUE(Near(PixelAt(out, 2, 2), {0, 0, 255}, 0));  // outside the destination
  EXPECT_THROW(canvas.DrawImage(RasterImage{2, 2, 2, std::vector<uint8_t>(8)}, {0, 0, 4, 4}),
               UsageError);
}

TEST(PlotsTest, NiceTicks) {
  EXPECT_EQ(NiceTicks(0, 1), (std::vector<double>{0, 0.2, 0.4, 0.6000000000000001, 0.8, 1}));
  const std::vector<double> t = NiceTicks(0, 720);
  ASSERT_EQ(t.size(), 5u);
  EXPECT_DOUBLE_EQ(t[1], 200);
  EXPECT_DOUBLE_EQ(t.back(), 800);
  const std::vector<double> u = NiceTicks(-3, 7, 6);  // step 2
  EXPECT_DOUBLE_EQ(u.front(), -4);
  EXPECT_DOUBLE_EQ(u[1], -2);
  EXPECT_DOUBLE_EQ(u.back(), 8);
}

TEST(PlotsTest, ColormapEndpoints) {
  EXPECT_TRUE(Near(To255(MapColor(Colormap::kViridis, 0.0)), {68, 1, 84}, 0));
  EXPECT_TRUE(Near(To255(MapColor(Colormap::kViridis, 0.5)), {33, 144, 141}, 0));
  EXPECT_TRUE(Near(To255(MapColor(Colormap::kViridis, 1.0)), {253, 231, 37}, 0));
  EXPECT_TRUE(Near(To255(MapColor(Colormap::kViridis, 2.0)), {253, 231, 37}, 0));  // clamped
  EXPECT_TRUE(Near(To255(MapColor(Colormap::kBlueWhiteRed, 0.5)), {247, 247, 247}, 0));
}

LinePlot LifelongPlot() {
  LinePlot plot;
  plot.title = "CT8: lifelong evaluation";
  plot.x_label = "Iteration";
  plot.y_label = "Sum of task returns";
  Series blc{"mask-blc", {}, {}, {}, {}, std::nullopt};
  Series ppo{"ppo", {}, {}, {}, {}, std::nullopt};
  for (int i = 0; i <= 160; ++i) {
    const double x = i * 10.0;
    const double y = std::min(8.0, std::floor(i / 20.0) + 1.0 - std::exp(-(i % 20) / 2.0));
    blc.x.push_back(x);
    blc.y.push_back(y);
    blc.lo.push_back(std::max(0.0, y - 0.4));
    blc.hi.push_back(std::min(8.0, y + 0.4));
    ppo.x.push_back(x);
    ppo.y.push_back(0.9 - 0.4 * std::exp(-(i % 20) / 3.0));
  }
  plot.series = {blc, ppo};
  plot.y_min = 0.0;
  plot.y_max = 8.0;
  for (int k = 1; k < 8; ++k) plot.vertical_lines.push_back(200.0 * k);
  return plot;
}

TEST(PlotsTest, ReturnsStartAtZeroUnlessSomeAreNegative) {
  LinePlot plot;
  plot.series = {{"a", {0, 1}, {2.0, 3.0}, {1.5, 2.5}, {2.5, 3.5}, std::nullopt}};
  FloorAtZeroUnlessNegative(plot);
  ASSERT_TRUE(plot.y_min.has_value());
  EXPECT_EQ(*plot.y_min, 0.0);
  // A band reaching below zero (or a negative mean) lets the axis follow the data down.
  plot.series[0].lo = {-0.5, 2.5};
  FloorAtZeroUnlessNegative(plot);
  EXPECT_FALSE(plot.y_min.has_value());
  plot.series = {{"a", {0, 1}, {2.0, 3.0}, {}, {}, std::nullopt},
                 {"b", {0, 1}, {-40.0, -20.0}, {}, {}, std::nullopt}};
  plot.y_min = 0.0;
  FloorAtZeroUnlessNegative(plot);
  EXPECT_FALSE(plot.y_min.has_value());
  const PlotArea area = RenderLinePlot(plot, OutPath("negative_returns.png"), 640, 400);
  EXPECT_LE(area.y_min, -40.0);  // nothing is cut off
}

TEST(PlotsTest, LinePlotDrawsBandLineAndLegend) {
  LinePlot plot;
  plot.title = "Band test";
  plot.x_label = "x";
  plot.y_label = "y";
  Series band{"with band", {0, 10}, {0.5, 0.5}, {0.3, 0.3}, {0.7, 0.7}, std::nullopt};
  Series plain{"plain", {0, 10}, {0.9, 0.9}, {}, {}, std::nullopt};
  plot.series = {band, plain};
  plot.y_min = 0.0;
  plot.y_max = 1.0;
  plot.legend = LegendPosition::kLowerRight;
  const std::string path = OutPath("line_band.png");
  const PlotArea area = RenderLinePlot(plot, path, 640, 400);
  const RasterImage image = ReadPng(path);
  ASSERT_EQ(image.width, 640);
  ASSERT_EQ(image.height, 400);
  // The data range is as requested and the area sits inside the image.
  EXPECT_DOUBLE_EQ(area.y_min, 0.0);
  EXPECT_DOUBLE_EQ(area.y_max, 1.0);
  EXPECT_DOUBLE_EQ(area.x_min, 0.0);
  EXPECT_DOUBLE_EQ(area.x_max, 10.0);
  EXPECT_GT(area.rect.x, 30);
  EXPECT_LT(area.rect.Right(), 640);
  // Inside the band (between y = 0.3 and 0.7, away from the line and grid lines): the series
  // colour at 20% opacity over white.
  EXPECT_TRUE(Near(PixelAt(image, area.PixelX(4.5), area.PixelY(0.62)),
                   OverWhite(PaletteColor(0), 0.2), 3));
  // On the line: the series colour.
  EXPECT_GE(CountNear(image, {area.PixelX(4.5) - 1, area.PixelY(0.5) - 2, 3, 5},
                      To255(PaletteColor(0)), 12),
            2);
  // The second series' line is orange; outside any band the background is white.
  EXPECT_GE(CountNear(image, {area.PixelX(4.5) - 1, area.PixelY(0.9) - 2, 3, 5},
                      To255(PaletteColor(1)), 12),
            2);
  EXPECT_TRUE(Near(PixelAt(image, area.PixelX(4.5), area.PixelY(0.1)), {255, 255, 255}, 0));
  // The legend (lower right) shows both colours.
  const Rect legend = {area.PixelX(5), area.PixelY(0.25), area.rect.Right() - area.PixelX(5),
                       area.rect.Bottom() - area.PixelY(0.25)};
  EXPECT_GT(CountNear(image, legend, To255(PaletteColor(0)), 12), 10);
  EXPECT_GT(CountNear(image, legend, To255(PaletteColor(1)), 12), 10);
  // The title is drawn: dark pixels above the plot area.
  EXPECT_GT(CountNear(image, {0, 0, 640, area.rect.y - 2}, {0, 0, 0}, 90), 30);
}

TEST(PlotsTest, LifelongCurveFigure) {
  const std::string path = OutPath("lifelong_eval.png");
  const PlotArea area = RenderLinePlot(LifelongPlot(), path);
  const RasterImage image = ReadPng(path);
  EXPECT_EQ(image.width, 900);
  EXPECT_EQ(image.height, 560);
  EXPECT_DOUBLE_EQ(area.x_max, 1600.0);
  // The band around mask-blc at the end of the run (y = 8, band 7.6..8) is tinted.
  const Rgb tinted = PixelAt(image, area.PixelX(1590), area.PixelY(7.75));
  EXPECT_LT(tinted.r, 235);
  EXPECT_GT(tinted.b, tinted.r);
}

TEST(PlotsTest, LinePlotRejectsMismatchedSeries) {
  LinePlot plot;
  plot.series = {Series{"bad", {0, 1, 2}, {0, 1}, {}, {}, std::nullopt}};
  EXPECT_THROW(RenderLinePlot(plot, OutPath("bad.png")), UsageError);
  plot.series = {Series{"bad band", {0, 1}, {0, 1}, {0}, {1, 2}, std::nullopt}};
  EXPECT_THROW(RenderLinePlot(plot, OutPath("bad.png")), UsageError);
  EXPECT_FALSE(fs::exists(OutPath("bad.png")));
}

TEST(PlotsTest, SmallMultiplesPanels) {
  SmallMultiples grid;
  grid.title = "CT8: training curve per task";
  grid.columns = 4;
  for (int task = 0; task < 8; ++task) {
    LinePlot panel;
    panel.title = "Task " + std::to_string(task);
    panel.x_label = "Iteration";
    panel.y_label = task % 4 == 0 ? "Return" : "";
    for (int m = 0; m < 2; ++m) {
      Series s{m == 0 ? "mask-lc" : "mask-blc", {}, {}, {}, {}, std::nullopt};
      for (int i = 0; i <= 20; ++i) {
        const double y = 1.0 - std::exp(-i / (2.0 + task * 0.3 + m * 1.5));
        s.x.push_back(i * 10.0);
        s.y.push_back(y);
        s.lo.push_back(std::max(0.0, y - 0.15));
        s.hi.push_back(std::min(1.0, y + 0.15));
      }
      panel.series.push_back(s);
    }
    panel.y_min = 0.0;
    panel.y_max = 1.0;
    grid.panels.push_back(panel);
  }
  const std::string path = OutPath("small_multiples.png");
  const std::vector<PlotArea> areas = RenderSmallMultiples(grid, path);
  const RasterImage image = ReadPng(path);
  EXPECT_EQ(image.width, 4 * 330);
  ASSERT_EQ(areas.size(), 8u);
  // Panels are laid out row by row, and each panel's area stays within its cell.
  EXPECT_LT(areas[0].rect.x, areas[1].rect.x);
  EXPECT_DOUBLE_EQ(areas[0].rect.x, areas[4].rect.x);
  EXPECT_GT(areas[4].rect.y, areas[0].rect.Bottom());
  EXPECT_LT(areas[3].rect.Right(), 4 * 330);
  EXPECT_LT(areas[7].rect.Bottom(), image.height);
  // Every panel has its coloured curves.
  for (const PlotArea& a : areas) {
    EXPECT_GT(CountNear(image, a.rect, To255(PaletteColor(0)), 15), 20);
    EXPECT_GT(CountNear(image, a.rect, To255(PaletteColor(1)), 15), 20);
  }
  EXPECT_THROW(RenderSmallMultiples(SmallMultiples{}, OutPath("empty.png")), UsageError);
}

TEST(PlotsTest, HeatmapCellColoursFollowTheColormap) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  Heatmap heatmap;
  heatmap.title = "beta coefficients";
  heatmap.x_label = "mask";
  heatmap.y_label = "task";
  heatmap.colorbar_label = "beta";
  heatmap.values = {{0.0, nan, nan}, {0.5, 0.25, nan}, {1.0, 0.75, 0.5}};
  heatmap.row_labels = {"task 1", "task 2", "task 3"};
  heatmap.column_labels = {"m1", "m2", "m3"};
  heatmap.v_min = 0.0;
  heatmap.v_max = 1.0;
  const std::string path = OutPath("heatmap.png");
  const HeatmapLayout layout = RenderHeatmap(heatmap, path, 50);
  const RasterImage image = ReadPng(path);
  EXPECT_EQ(layout.grid.w, 150);
  EXPECT_EQ(layout.grid.h, 150);
  EXPECT_GT(image.width, layout.colorbar.Right());
  auto center = [&](int r, int c) {
    const Rect cell = layout.Cell(r, c);
    return PixelAt(image, cell.x + cell.w / 2, cell.y + cell.h / 2);
  };
  EXPECT_TRUE(Near(center(0, 0), {68, 1, 84}, 1));
  EXPECT_TRUE(Near(center(1, 0), {33, 144, 141}, 1));
  EXPECT_TRUE(Near(center(2, 0), {253, 231, 37}, 1));
  EXPECT_TRUE(Near(center(1, 1), To255(MapColor(Colormap::kViridis, 0.25)), 1));
  EXPECT_TRUE(Near(center(0, 2), {225, 225, 225}, 0));  // NaN
  // Colour bar: high values at the top, low at the bottom.
  const Rect& bar = layout.colorbar;
  EXPECT_TRUE(Near(PixelAt(image, bar.x + bar.w / 2, bar.y + 0.5), {253, 231, 37}, 6));
  EXPECT_TRUE(Near(PixelAt(image, bar.x + bar.w / 2, bar.Bottom() - 0.5), {68, 1, 84}, 6));
}

TEST(PlotsTest, HeatmapValueText) {
  Heatmap heatmap;
  heatmap.title = "Mask distances";
  heatmap.values = {{0.0, 3.2}, {3.2, 0.0}};
  heatmap.show_values = true;
  heatmap.value_decimals = 1;
  const std::string path = OutPath("heatmap_values.png");
  const HeatmapLayout layout = RenderHeatmap(heatmap, path, 60);
  const RasterImage image = ReadPng(path);
  EXPECT_DOUBLE_EQ(layout.v_min, 0.0);
  EXPECT_DOUBLE_EQ(layout.v_max, 3.2);
  // Dark cell (value 0) carries white text; bright cell (3.2) carries black text.
  EXPECT_GT(CountNear(image, layout.Cell(0, 0), {255, 255, 255}, 40), 10);
  EXPECT_GT(CountNear(image, layout.Cell(0, 1), {0, 0, 0}, 40), 10);
  // Most of each cell keeps its colour.
  EXPECT_GT(CountNear(image, layout.Cell(0, 0), {68, 1, 84}, 2), 60 * 60 / 2);
  heatmap.row_labels = {"only one"};
  EXPECT_THROW(RenderHeatmap(heatmap, path), UsageError);
}

TEST(PlotsTest, BarChartWithErrorBars) {
  BarChart chart;
  chart.title = "Action probabilities along the optimal path";
  chart.x_label = "Step";
  chart.y_label = "Probability";
  chart.categories = {"1", "2", "3", "4"};
  chart.groups = {BarGroup{"a0", {0.6, 0.2, 0.1, 0.3}, {0.05, 0.05, 0.05, 0.1}, std::nullopt},
                  BarGroup{"a1", {0.3, 0.7, 0.1, 0.3}, {}, std::nullopt},
                  BarGroup{"a2", {0.1, 0.1, 0.8, 0.4}, {}, std::nullopt}};
  chart.y_min = 0.0;
  chart.y_max = 1.0;
  const std::string path = OutPath("bars.png");
  const BarLayout layout = RenderBarChart(chart, path, 700, 420);
  const RasterImage image = ReadPng(path);
  EXPECT_EQ(image.width, 700);
  ASSERT_EQ(layout.bars.size(), 3u);
  ASSERT_EQ(layout.bars[0].size(), 4u);
  for (int g = 0; g < 3; ++g) {
    for (int c = 0; c < 4; ++c) {
      const Rect& bar = layout.bars[g][c];
      // The bar's height is proportional to its value and it starts at 0.
      EXPECT_NEAR(bar.h, chart.groups[g].values[c] * layout.area.rect.h, 1e-9);
      EXPECT_NEAR(bar.Bottom(), layout.area.PixelY(0.0), 1e-9);
      EXPECT_TRUE(Near(PixelAt(image, bar.x + bar.w * 0.25, bar.y + bar.h * 0.75),
                       To255(PaletteColor(g)), 1));
    }
  }
  // Bars within a category are side by side, categories left to right.
  EXPECT_LT(layout.bars[0][0].Right(), layout.bars[1][0].x + 1.0);
  EXPECT_LT(layout.bars[2][0].Right(), layout.bars[0][1].x);
  // The error bar of group 0, category 0 extends above the bar (0.6 + 0.05): black whisker.
  const Rect& b = layout.bars[0][0];
  EXPECT_GT(CountNear(image, {b.x, layout.area.PixelY(0.645), b.w, 3}, {0, 0, 0}, 60), 0);
  chart.groups[1].values.pop_back();
  EXPECT_THROW(RenderBarChart(chart, path), UsageError);
}

TEST(PlotsTest, ImageGridDrawsUpscaledImagesWithCaptions) {
  ImageGrid grid;
  grid.title = "CT-graph observations";
  grid.scale = 6;
  grid.columns = 2;
  // 4x4 grayscale checkerboard, 3x2 RGB (red, green, blue / white, black, gray), 4x4 gray ramp.
  RasterImage checker{4, 4, 1, {}};
  for (int y = 0; y < 4; ++y) {
    for (int x = 0; x < 4; ++x) checker.pixels.push_back((x + y) % 2 == 0 ? 255 : 0);
  }
  const RasterImage rgb{
      3, 2, 3, {255, 0, 0, 0, 255, 0, 0, 0, 255, 255, 255, 255, 0, 0, 0, 128, 128, 128}};
  RasterImage ramp{4, 4, 1, {}};
  for (int i = 0; i < 16; ++i) ramp.pixels.push_back(static_cast<uint8_t>(i * 17));
  grid.images = {checker, rgb, ramp};
  grid.captions = {"0: home", "1: wait", "2: decision"};
  const std::string path = OutPath("image_grid.png");
  const ImageGridLayout layout = RenderImageGrid(grid, path);
  const RasterImage image = ReadPng(path);
  ASSERT_EQ(layout.cells.size(), 3u);
  EXPECT_DOUBLE_EQ(layout.cells[0].w, 24);
  EXPECT_DOUBLE_EQ(layout.cells[1].w, 18);
  EXPECT_DOUBLE_EQ(layout.cells[1].h, 12);
  // Third image starts a second row.
  EXPECT_GT(layout.cells[2].y, layout.cells[0].Bottom());
  auto pixel = [&](int i, int ix, int iy) {
    const Rect& cell = layout.cells[i];
    return PixelAt(image, cell.x + ix * 6 + 3, cell.y + iy * 6 + 3);
  };
  EXPECT_TRUE(Near(pixel(0, 0, 0), {255, 255, 255}, 0));
  EXPECT_TRUE(Near(pixel(0, 1, 0), {0, 0, 0}, 0));
  EXPECT_TRUE(Near(pixel(0, 3, 3), {255, 255, 255}, 0));
  EXPECT_TRUE(Near(pixel(1, 0, 0), {255, 0, 0}, 0));
  EXPECT_TRUE(Near(pixel(1, 1, 0), {0, 255, 0}, 0));
  EXPECT_TRUE(Near(pixel(1, 2, 0), {0, 0, 255}, 0));
  EXPECT_TRUE(Near(pixel(1, 2, 1), {128, 128, 128}, 0));
  EXPECT_TRUE(Near(pixel(2, 3, 3), {255, 255, 255}, 0));
  EXPECT_TRUE(Near(pixel(2, 1, 0), {17, 17, 17}, 0));
  // Captions are drawn below the images.
  const Rect& c0 = layout.cells[0];
  EXPECT_GT(CountNear(image, {c0.x - 20, c0.Bottom() + 2, c0.w + 40, 18}, {60, 60, 60}, 60), 5);
  grid.captions.pop_back();
  EXPECT_THROW(RenderImageGrid(grid, path), UsageError);
}

}  // namespace plots_test
}  // namespace
}  // namespace neuromod::report
