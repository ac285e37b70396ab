// Publication-style figures of the thesis's Chapter 5, rendered to PNG.
//
// - Line plots with shaded confidence bands: the lifelong evaluation curve (Fig. 5.2–5.5 and 5.9,
//   left: sum of per-task returns over the run, mean and 95% CI over seeds) and per-task training
//   curves (the right panels, mean and CI over tasks × seeds); small multiples of them show each
//   task separately (Fig. 5.10, 5.19).
// - Heatmaps with a colour bar: the linear-combination coefficients β per task and layer
//   (Fig. 5.7) and pairwise distances between task masks (Fig. 5.15).
// - Grouped bar charts with error bars: action probabilities along the optimal trajectory of a new
//   task (Fig. 5.8).
// - Image grids: small observations upscaled with captions (the CT-graph image set and the grid
//   worlds of §5.9.4), used by `neuromod env ... --render`.
//
// Inputs are plain data; each Render* function writes the PNG atomically (path.tmp, then renamed)
// and returns the layout it used (pixel rectangles and data ranges), so callers and tests can
// relate data to pixels. Invalid inputs (mismatched lengths, empty data) throw UsageError.
#ifndef NEUROMOD_REPORT_PLOTS_H_
#define NEUROMOD_REPORT_PLOTS_H_

#include <optional>
#include <string>
#include <vector>

#include "neuromod/report/png_canvas.h"

namespace neuromod::report {

// The i-th colour of the qualitative palette used for series and bar groups (10 colours, cycled).
Color PaletteColor(int index);

enum class Colormap {
  kViridis,      // sequential, dark blue (low) to yellow (high)
  kBlueWhiteRed  // diverging, for signed values centred at the middle of the range
};

// Colour of t in [0, 1] (clamped) under `map`.
Color MapColor(Colormap map, double t);

// "Nice" axis ticks (steps of 1, 2 or 5 × 10^k) covering [lo, hi], about `target` of them.
std::vector<double> NiceTicks(double lo, double hi, int target = 6);

// One curve. `lo`/`hi` (both empty, or both as long as x) bound a shaded band around it. NaN
// y values break the line.
struct Series {
  std::string label;
  std::vector<double> x;
  std::vector<double> y;
  std::vector<double> lo;
  std::vector<double> hi;
  std::optional<Color> color;  // default: PaletteColor(index in the plot)
};

enum class LegendPosition { kNone, kUpperLeft, kUpperRight, kLowerLeft, kLowerRight };

struct LinePlot {
  std::string title;
  std::string x_label;
  std::string y_label;
  std::vector<Series> series;
  // Axis limits; by default x spans the data and y is widened to the enclosing nice ticks.
  std::optional<double> x_min, x_max, y_min, y_max;
  // Dashed vertical guide lines, e.g. task boundaries of the curriculum.
  std::vector<double> vertical_lines;
  LegendPosition legend = LegendPosition::kUpperLeft;
};

// Where the data went: the plot area in pixels and the data range it shows.
struct PlotArea {
  Rect rect;
  double x_min = 0.0;
  double x_max = 1.0;
  double y_min = 0.0;
  double y_max = 1.0;
  double PixelX(double x) const { return rect.x + (x - x_min) / (x_max - x_min) * rect.w; }
  double PixelY(double y) const { return rect.Bottom() - (y - y_min) / (y_max - y_min) * rect.h; }
};

PlotArea RenderLinePlot(const LinePlot& plot, const std::string& path, int width = 900,
                        int height = 560);

// Sets y_min to 0 (the thesis's return plots start there) when no y value or band is negative,
// and clears it otherwise, so negative returns (e.g. Half-Cheetah's control cost) are not cut off.
void FloorAtZeroUnlessNegative(LinePlot& plot);

// A grid of line plots (e.g. one per task) under one title, with one legend shared by all
// panels (taken from the first panel's series labels) above the grid.
struct SmallMultiples {
  std::string title;
  std::vector<LinePlot> panels;
  int columns = 4;
};

// Returns the plot area of each panel, in panel order.
std::vector<PlotArea> RenderSmallMultiples(const SmallMultiples& grid, const std::string& path,
                                           int panel_width = 330, int panel_height = 250);

struct Heatmap {
  std::string title;
  std::string x_label;
  std::string y_label;
  std::string colorbar_label;
  std::vector<std::string> row_labels;      // one per row (or empty: row indices)
  std::vector<std::string> column_labels;   // one per column (or empty: column indices)
  std::vector<std::vector<double>> values;  // [row][column]; NaN cells are drawn light gray
  bool show_values = false;                 // print each value in its cell
  int value_decimals = 2;
  std::optional<double> v_min, v_max;  // colour range; default: the data's range
  Colormap colormap = Colormap::kViridis;
};

struct HeatmapLayout {
  Rect grid;  // all cells
  int rows = 0;
  int columns = 0;
  double v_min = 0.0;
  double v_max = 1.0;
  Rect colorbar;
  Rect Cell(int row, int column) const {
    const double w = grid.w / columns;
    const double h = grid.h / rows;
    return {grid.x + column * w, grid.y + row * h, w, h};
  }
};

// `cell_size` is the side of one cell in pixels.
HeatmapLayout RenderHeatmap(const Heatmap& heatmap, const std::string& path, int cell_size = 48);

struct BarGroup {
  std::string label;
  std::vector<double> values;  // one per category
  std::vector<double> errors;  // empty, or one half-length of the error bar per category
  std::optional<Color> color;
};

struct BarChart {
  std::string title;
  std::string x_label;
  std::string y_label;
  std::vector<std::string> categories;
  std::vector<BarGroup> groups;  // drawn side by side within each category
  std::optional<double> y_min, y_max;
  LegendPosition legend = LegendPosition::kUpperRight;
};

struct BarLayout {
  PlotArea area;
  std::vector<std::vector<Rect>> bars;  // [group][category]
};

BarLayout RenderBarChart(const BarChart& chart, const std::string& path, int width = 900,
                         int height = 500);

struct ImageGrid {
  std::string title;
  std::vector<RasterImage> images;    // gray (1), RGB (3) or RGBA (4) channels
  std::vector<std::string> captions;  // empty, or one per image
  int columns = 8;
  int scale = 4;  // each image pixel becomes scale × scale screen pixels
};

struct ImageGridLayout {
  std::vector<Rect> cells;  // where each image was drawn
};

ImageGridLayout RenderImageGrid(const ImageGrid& grid, const std::string& path);

}  // namespace neuromod::report

#endif  // NEUROMOD_REPORT_PLOTS_H_
