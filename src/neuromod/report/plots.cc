#include "neuromod/report/plots.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>

#include "neuromod/core/error.h"

namespace neuromod::report {
namespace {

constexpr double kTitleSize = 17.0;
constexpr double kLabelSize = 14.0;
constexpr double kTickSize = 12.0;
constexpr double kLegendSize = 12.5;
constexpr double kBandAlpha = 0.2;
const Color kAxisColor = Rgb255(60, 60, 60);
const Color kGridColor = Rgb255(228, 228, 228);
const Color kGuideColor = Rgb255(150, 150, 150);
const Color kMissingColor = Rgb255(225, 225, 225);

bool Finite(double v) { return std::isfinite(v); }

// 10^floor(log10(v)) · {1, 2, 5, 10}: rounded to the nearest nice value, or the next larger one.
double NiceNumber(double value, bool round) {
  const double exponent = std::floor(std::log10(value));
  const double base = std::pow(10.0, exponent);
  const double fraction = value / base;
  double nice;
  if (round) {
    nice = fraction < 1.5 ? 1.0 : fraction < 3.0 ? 2.0 : fraction < 7.0 ? 5.0 : 10.0;
  } else {
    nice = fraction <= 1.0 ? 1.0 : fraction <= 2.0 ? 2.0 : fraction <= 5.0 ? 5.0 : 10.0;
  }
  return nice * base;
}

double TickStep(double lo, double hi, int target) {
  const double range = NiceNumber(hi - lo, false);
  return NiceNumber(range / std::max(1, target - 1), true);
}

// Decimals needed to print multiples of `step` exactly.
int DecimalsForStep(double step) {
  const int d = static_cast<int>(std::ceil(-std::log10(step) - 1e-9));
  return std::clamp(d, 0, 6);
}

std::string FormatTick(double value, int decimals) {
  char buffer[64];
  if (std::fabs(value) >= 1e6 || (std::fabs(value) < 1e-4 && value != 0.0)) {
    std::snprintf(buffer, sizeof(buffer), "%.1e", value);
  } else {
    std::snprintf(buffer, sizeof(buffer), "%.*f", decimals, value);
  }
  std::string text(buffer);
  if (text.front() == '-' && text.find_first_not_of("-0.") == std::string::npos) text.erase(0, 1);
  return text;
}

// Widens [lo, hi] when it is empty or degenerate so that axes can be drawn.
void Widen(double& lo, double& hi) {
  if (!Finite(lo) || !Finite(hi)) {
    lo = 0.0;
    hi = 1.0;
  }
  if (hi - lo < 1e-12 * std::max(1.0, std::fabs(lo))) {
    const double pad = lo == 0.0 ? 1.0 : 0.5 * std::fabs(lo);
    lo -= pad;
    hi += pad;
  }
}

struct Range {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  void Add(double v) {
    if (!Finite(v)) return;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
};

// The value axis: the given limits, else the data's range widened and snapped outwards to the
// tick step (shared by line plots and bar charts).
std::pair<double, double> ValueAxis(std::optional<double> lo, std::optional<double> hi,
                                    const Range& data) {
  double y_min = lo.value_or(data.lo);
  double y_max = hi.value_or(data.hi);
  Widen(y_min, y_max);
  if (!lo || !hi) {
    const double step = TickStep(y_min, y_max, 6);
    if (!lo) y_min = std::floor(y_min / step + 1e-9) * step;
    if (!hi) y_max = std::ceil(y_max / step - 1e-9) * step;
  }
  return {y_min, y_max};
}

void ValidateSeries(const Series& s) {
  if (s.x.size() != s.y.size()) {
    throw UsageError(internal::Concat("series '", s.label, "' has ", s.x.size(), " x values and ",
                                      s.y.size(), " y values"));
  }
  const bool band = !s.lo.empty() || !s.hi.empty();
  if (band && (s.lo.size() != s.x.size() || s.hi.size() != s.x.size())) {
    throw UsageError(internal::Concat("series '", s.label, "' band has ", s.lo.size(), " lo and ",
                                      s.hi.size(), " hi values for ", s.x.size(), " points"));
  }
}

Color SeriesColor(const Series& s, int index) { return s.color ? *s.color : PaletteColor(index); }

struct LegendEntry {
  std::string label;
  Color color;
  bool patch = false;  // a filled square (bars) instead of a line (series)
};

void DrawLegend(Canvas& canvas, const Rect& area, const std::vector<LegendEntry>& entries,
                LegendPosition position) {
  if (position == LegendPosition::kNone || entries.empty()) return;
  const double line_h = kLegendSize * 1.55;
  const double swatch = 22.0;
  double text_w = 0.0;
  for (const auto& e : entries) text_w = std::max(text_w, canvas.TextWidth(e.label, kLegendSize));
  const double w = 10.0 + swatch + 8.0 + text_w + 10.0;
  const double h = 8.0 + line_h * entries.size() + 4.0;
  const double margin = 10.0;
  const bool left =
      position == LegendPosition::kUpperLeft || position == LegendPosition::kLowerLeft;
  const bool upper =
      position == LegendPosition::kUpperLeft || position == LegendPosition::kUpperRight;
  const double x = left ? area.x + margin : area.Right() - margin - w;
  const double y = upper ? area.y + margin : area.Bottom() - margin - h;
  canvas.FillRect({x, y, w, h}, Color{1.0, 1.0, 1.0, 0.88});
  canvas.StrokeRect({x + 0.5, y + 0.5, w - 1.0, h - 1.0}, Rgb255(205, 205, 205), 1.0);
  for (size_t i = 0; i < entries.size(); ++i) {
    const double cy = y + 6.0 + line_h * (i + 0.5);
    if (entries[i].patch) {
      canvas.FillRect({x + 10.0 + swatch / 2 - 6.0, cy - 6.0, 12.0, 12.0}, entries[i].color);
    } else {
      Color band = entries[i].color;
      band.a = kBandAlpha;
      canvas.FillRect({x + 10.0, cy - 5.0, swatch, 10.0}, band);
      canvas.DrawLine({x + 10.0, cy}, {x + 10.0 + swatch, cy}, entries[i].color, 2.2);
    }
    canvas.DrawText({x + 10.0 + swatch + 8.0, cy}, entries[i].label,
                    {.size = kLegendSize, .color = kAxisColor, .v_align = VAlign::kMiddle});
  }
}

// Draws title, axis labels, grid, ticks and tick labels around an area fitted into `bounds`, and
// returns the area. `x_ticks`/`y_ticks` are positions in data units; `x_tick_labels` (if not
// empty) replaces the numeric x labels (categorical axes).
PlotArea DrawAxes(Canvas& canvas, const Rect& bounds, const std::string& title,
                  const std::string& x_label, const std::string& y_label, double x_min,
                  double x_max, double y_min, double y_max, const std::vector<double>& x_ticks,
                  const std::vector<double>& y_ticks, const std::vector<std::string>& x_tick_labels,
                  bool x_grid, double title_size = kTitleSize) {
  const int y_decimals = y_ticks.size() >= 2 ? DecimalsForStep(y_ticks[1] - y_ticks[0]) : 1;
  const int x_decimals = x_ticks.size() >= 2 ? DecimalsForStep(x_ticks[1] - x_ticks[0]) : 1;
  double y_tick_w = 0.0;
  for (double t : y_ticks) {
    y_tick_w = std::max(y_tick_w, canvas.TextWidth(FormatTick(t, y_decimals), kTickSize));
  }
  const double top = bounds.y + (title.empty() ? 14.0 : title_size + 20.0);
  const double left =
      bounds.x + 12.0 + (y_label.empty() ? 0.0 : kLabelSize + 10.0) + y_tick_w + 8.0;
  const double bottom =
      bounds.Bottom() - 10.0 - (x_label.empty() ? 0.0 : kLabelSize + 10.0) - kTickSize - 10.0;
  // Leave room on the right for the last x tick label to overhang.
  const double right = bounds.Right() - 22.0;
  PlotArea area;
  area.rect = {left, top, std::max(10.0, right - left), std::max(10.0, bottom - top)};
  area.x_min = x_min;
  area.x_max = x_max;
  area.y_min = y_min;
  area.y_max = y_max;
  const Rect& r = area.rect;

  if (!title.empty()) {
    canvas.DrawText({r.x + r.w / 2.0, bounds.y + 8.0}, title,
                    {.size = title_size,
                     .color = kBlack,
                     .bold = true,
                     .h_align = HAlign::kCenter,
                     .v_align = VAlign::kTop});
  }
  // Grid lines.
  for (double t : y_ticks) {
    const double py = std::round(area.PixelY(t)) + 0.5;
    canvas.DrawLine({r.x, py}, {r.Right(), py}, kGridColor, 1.0);
  }
  if (x_grid) {
    for (double t : x_ticks) {
      const double px = std::round(area.PixelX(t)) + 0.5;
      canvas.DrawLine({px, r.y}, {px, r.Bottom()}, kGridColor, 1.0);
    }
  }
  // Tick labels and tick marks.
  for (double t : y_ticks) {
    const double py = std::round(area.PixelY(t)) + 0.5;
    canvas.DrawLine({r.x - 5.0, py}, {r.x, py}, kAxisColor, 1.0);
    canvas.DrawText({r.x - 8.0, py}, FormatTick(t, y_decimals),
                    {.size = kTickSize,
                     .color = kAxisColor,
                     .h_align = HAlign::kRight,
                     .v_align = VAlign::kMiddle});
  }
  for (size_t i = 0; i < x_ticks.size(); ++i) {
    const double px = std::round(area.PixelX(x_ticks[i])) + 0.5;
    canvas.DrawLine({px, r.Bottom()}, {px, r.Bottom() + 5.0}, kAxisColor, 1.0);
    const std::string text =
        x_tick_labels.empty() ? FormatTick(x_ticks[i], x_decimals) : x_tick_labels[i];
    canvas.DrawText({px, r.Bottom() + 8.0}, text,
                    {.size = kTickSize,
                     .color = kAxisColor,
                     .h_align = HAlign::kCenter,
                     .v_align = VAlign::kTop});
  }
  if (!x_label.empty()) {
    canvas.DrawText({r.x + r.w / 2.0, bounds.Bottom() - 10.0}, x_label,
                    {.size = kLabelSize,
                     .color = kBlack,
                     .h_align = HAlign::kCenter,
                     .v_align = VAlign::kBottom});
  }
  if (!y_label.empty()) {
    canvas.DrawText({bounds.x + 12.0, r.y + r.h / 2.0}, y_label,
                    {.size = kLabelSize,
                     .color = kBlack,
                     .h_align = HAlign::kCenter,
                     .v_align = VAlign::kTop,
                     .angle_degrees = 90.0});
  }
  return area;
}

void DrawSpines(Canvas& canvas, const PlotArea& area) {
  const Rect& r = area.rect;
  const double x = std::round(r.x) + 0.5;
  const double y = std::round(r.Bottom()) + 0.5;
  canvas.DrawLine({x, r.y}, {x, y}, kAxisColor, 1.2);
  canvas.DrawLine({x, y}, {r.Right(), y}, kAxisColor, 1.2);
}

std::vector<double> TicksWithin(double lo, double hi, int target) {
  std::vector<double> ticks;
  for (double t : NiceTicks(lo, hi, target)) {
    const double eps = 1e-9 * (hi - lo);
    if (t >= lo - eps && t <= hi + eps) ticks.push_back(t);
  }
  return ticks;
}

// Draws one line plot into `bounds` of `canvas`.
PlotArea DrawLinePlot(Canvas& canvas, const Rect& bounds, const LinePlot& plot,
                      LegendPosition legend, double title_size) {
  Range xr, yr;
  for (const auto& s : plot.series) {
    ValidateSeries(s);
    for (size_t i = 0; i < s.x.size(); ++i) {
      xr.Add(s.x[i]);
      yr.Add(s.y[i]);
      if (!s.lo.empty()) {
        yr.Add(s.lo[i]);
        yr.Add(s.hi[i]);
      }
    }
  }
  double x_min = plot.x_min.value_or(xr.lo);
  double x_max = plot.x_max.value_or(xr.hi);
  Widen(x_min, x_max);
  auto [y_min, y_max] = ValueAxis(plot.y_min, plot.y_max, yr);
  const std::vector<double> x_ticks = TicksWithin(x_min, x_max, 7);
  const std::vector<double> y_ticks = TicksWithin(y_min, y_max, 6);
  const PlotArea area = DrawAxes(canvas, bounds, plot.title, plot.x_label, plot.y_label, x_min,
                                 x_max, y_min, y_max, x_ticks, y_ticks, {}, true, title_size);
  const Rect& r = area.rect;
  canvas.Clip({r.x, r.y - 2.0, r.w + 2.0, r.h + 2.0});
  for (double v : plot.vertical_lines) {
    const double px = std::round(area.PixelX(v)) + 0.5;
    canvas.DrawLine({px, r.y}, {px, r.Bottom()}, kGuideColor, 1.0, true);
  }
  // Bands first, then lines, so that no band covers a line.
  for (size_t k = 0; k < plot.series.size(); ++k) {
    const Series& s = plot.series[k];
    if (s.lo.empty()) continue;
    Color band = SeriesColor(s, static_cast<int>(k));
    band.a = kBandAlpha;
    // One polygon per run of finite points.
    size_t i = 0;
    while (i < s.x.size()) {
      while (i < s.x.size() && !(Finite(s.x[i]) && Finite(s.lo[i]) && Finite(s.hi[i]))) ++i;
      std::vector<Point> upper, lower;
      while (i < s.x.size() && Finite(s.x[i]) && Finite(s.lo[i]) && Finite(s.hi[i])) {
        upper.push_back({area.PixelX(s.x[i]), area.PixelY(s.hi[i])});
        lower.push_back({area.PixelX(s.x[i]), area.PixelY(s.lo[i])});
        ++i;
      }
      if (upper.size() < 2) continue;
      std::vector<Point> polygon = upper;
      polygon.insert(polygon.end(), lower.rbegin(), lower.rend());
      canvas.FillPolygon(polygon, band);
    }
  }
  for (size_t k = 0; k < plot.series.size(); ++k) {
    const Series& s = plot.series[k];
    const Color color = SeriesColor(s, static_cast<int>(k));
    std::vector<Point> run;
    auto flush = [&] {
      if (run.size() == 1) canvas.FillCircle(run[0], 2.0, color);
      canvas.DrawPolyline(run, color, 2.0);
      run.clear();
    };
    for (size_t i = 0; i < s.x.size(); ++i) {
      if (Finite(s.x[i]) && Finite(s.y[i])) {
        run.push_back({area.PixelX(s.x[i]), area.PixelY(s.y[i])});
      } else {
        flush();
      }
    }
    flush();
  }
  canvas.ResetClip();
  DrawSpines(canvas, area);
  std::vector<LegendEntry> entries;
  for (size_t k = 0; k < plot.series.size(); ++k) {
    if (!plot.series[k].label.empty()) {
      entries.push_back({plot.series[k].label, SeriesColor(plot.series[k], static_cast<int>(k))});
    }
  }
  DrawLegend(canvas, r, entries, legend);
  return area;
}

}  // namespace

Color PaletteColor(int index) {
  // A colour-blind-friendly qualitative palette (blue, orange, green, red, purple, brown, pink,
  // gray, olive, cyan).
  static const std::array<Color, 10> kPalette = {
      Rgb255(31, 119, 180),  Rgb255(255, 127, 14), Rgb255(44, 160, 44),   Rgb255(214, 39, 40),
      Rgb255(148, 103, 189), Rgb255(140, 86, 75),  Rgb255(227, 119, 194), Rgb255(127, 127, 127),
      Rgb255(188, 189, 34),  Rgb255(23, 190, 207)};
  const int n = static_cast<int>(kPalette.size());
  return kPalette[((index % n) + n) % n];
}

Color MapColor(Colormap map, double t) {
  if (!Finite(t)) t = 0.0;
  t = std::clamp(t, 0.0, 1.0);
  // Piecewise-linear interpolation between control colours spaced evenly over [0, 1].
  static const std::array<std::array<int, 3>, 9> kViridis = {{{68, 1, 84},
                                                              {71, 44, 122},
                                                              {59, 81, 139},
                                                              {44, 113, 142},
                                                              {33, 144, 141},
                                                              {39, 173, 129},
                                                              {92, 200, 99},
                                                              {170, 220, 50},
                                                              {253, 231, 37}}};
  static const std::array<std::array<int, 3>, 5> kBlueWhiteRed = {
      {{33, 102, 172}, {146, 197, 222}, {247, 247, 247}, {244, 165, 130}, {178, 24, 43}}};
  auto interpolate = [t](const auto& stops) {
    const double pos = t * (stops.size() - 1);
    const size_t i = std::min(static_cast<size_t>(pos), stops.size() - 2);
    const double f = pos - static_cast<double>(i);
    Color c;
    c.r = ((1.0 - f) * stops[i][0] + f * stops[i + 1][0]) / 255.0;
    c.g = ((1.0 - f) * stops[i][1] + f * stops[i + 1][1]) / 255.0;
    c.b = ((1.0 - f) * stops[i][2] + f * stops[i + 1][2]) / 255.0;
    return c;
  };
  return map == Colormap::kViridis ? interpolate(kViridis) : interpolate(kBlueWhiteRed);
}

std::vector<double> NiceTicks(double lo, double hi, int target) {
  Widen(lo, hi);
  const double step = TickStep(lo, hi, std::max(2, target));
  const double first = std::floor(lo / step + 1e-9) * step;
  const double last = std::ceil(hi / step - 1e-9) * step;
  std::vector<double> ticks;
  const int count = static_cast<int>(std::llround((last - first) / step));
  for (int i = 0; i <= count; ++i) {
    double t = first + i * step;
    if (std::fabs(t) < 1e-12 * step) t = 0.0;
    ticks.push_back(t);
  }
  return ticks;
}

void FloorAtZeroUnlessNegative(LinePlot& plot) {
  for (const auto& s : plot.series) {
    for (const auto* values : {&s.y, &s.lo}) {
      for (double v : *values) {
        if (v < 0) {
          plot.y_min.reset();
          return;
        }
      }
    }
  }
  plot.y_min = 0;
}

PlotArea RenderLinePlot(const LinePlot& plot, const std::string& path, int width, int height) {
  Canvas canvas(width, height);
  const PlotArea area =
      DrawLinePlot(canvas, {0.0, 0.0, static_cast<double>(width), static_cast<double>(height)},
                   plot, plot.legend, kTitleSize);
  canvas.WritePng(path);
  return area;
}

std::vector<PlotArea> RenderSmallMultiples(const SmallMultiples& grid, const std::string& path,
                                           int panel_width, int panel_height) {
  if (grid.panels.empty()) throw UsageError("small multiples: no panels to draw");
  if (grid.columns < 1) {
    throw UsageError(internal::Concat("small multiples: columns=", grid.columns, " must be >= 1"));
  }
  const int columns = std::min<int>(grid.columns, static_cast<int>(grid.panels.size()));
  const int rows = (static_cast<int>(grid.panels.size()) + columns - 1) / columns;
  // Shared legend: one horizontal row of entries from the first panel's series.
  std::vector<LegendEntry> entries;
  const auto& first = grid.panels.front().series;
  for (size_t k = 0; k < first.size(); ++k) {
    if (!first[k].label.empty()) {
      entries.push_back({first[k].label, SeriesColor(first[k], static_cast<int>(k))});
    }
  }
  const double title_h = grid.title.empty() ? 6.0 : kTitleSize + 22.0;
  const double legend_h = entries.empty() ? 0.0 : kLegendSize + 18.0;
  const int width = columns * panel_width;
  const int height =
      static_cast<int>(std::ceil(title_h + legend_h + rows * static_cast<double>(panel_height)));
  Canvas canvas(width, height);
  if (!grid.title.empty()) {
    canvas.DrawText(
        {width / 2.0, 10.0}, grid.title,
        {.size = kTitleSize, .bold = true, .h_align = HAlign::kCenter, .v_align = VAlign::kTop});
  }
  if (!entries.empty()) {
    double total = 0.0;
    for (const auto& e : entries) total += 30.0 + canvas.TextWidth(e.label, kLegendSize) + 18.0;
    double x = std::max(4.0, (width - total) / 2.0);
    const double cy = title_h + legend_h / 2.0;
    for (const auto& e : entries) {
      Color band = e.color;
      band.a = kBandAlpha;
      canvas.FillRect({x, cy - 5.0, 22.0, 10.0}, band);
      canvas.DrawLine({x, cy}, {x + 22.0, cy}, e.color, 2.2);
      canvas.DrawText({x + 30.0, cy}, e.label,
                      {.size = kLegendSize, .color = kAxisColor, .v_align = VAlign::kMiddle});
      x += 30.0 + canvas.TextWidth(e.label, kLegendSize) + 18.0;
    }
  }
  std::vector<PlotArea> areas;
  for (size_t i = 0; i < grid.panels.size(); ++i) {
    const int row = static_cast<int>(i) / columns;
    const int column = static_cast<int>(i) % columns;
    const Rect bounds = {static_cast<double>(column * panel_width),
                         title_h + legend_h + row * static_cast<double>(panel_height),
                         static_cast<double>(panel_width), static_cast<double>(panel_height)};
    areas.push_back(
        DrawLinePlot(canvas, bounds, grid.panels[i], LegendPosition::kNone, kLabelSize));
  }
  canvas.WritePng(path);
  return areas;
}

HeatmapLayout RenderHeatmap(const Heatmap& heatmap, const std::string& path, int cell_size) {
  const int rows = static_cast<int>(heatmap.values.size());
  if (rows == 0 || heatmap.values.front().empty()) throw UsageError("heatmap: no values");
  const int columns = static_cast<int>(heatmap.values.front().size());
  for (const auto& row : heatmap.values) {
    if (static_cast<int>(row.size()) != columns) throw UsageError("heatmap: ragged value rows");
  }
  if (!heatmap.row_labels.empty() && static_cast<int>(heatmap.row_labels.size()) != rows) {
    throw UsageError(internal::Concat("heatmap: ", heatmap.row_labels.size(), " row labels for ",
                                      rows, " rows"));
  }
  if (!heatmap.column_labels.empty() && static_cast<int>(heatmap.column_labels.size()) != columns) {
    throw UsageError(internal::Concat("heatmap: ", heatmap.column_labels.size(),
                                      " column labels for ", columns, " columns"));
  }
  if (cell_size < 4) throw UsageError("heatmap: cell_size must be at least 4 pixels");
  Range vr;
  for (const auto& row : heatmap.values) {
    for (double v : row) vr.Add(v);
  }
  double v_min = heatmap.v_min.value_or(vr.lo);
  double v_max = heatmap.v_max.value_or(vr.hi);
  Widen(v_min, v_max);

  std::vector<std::string> row_labels = heatmap.row_labels;
  std::vector<std::string> column_labels = heatmap.column_labels;
  for (int r = static_cast<int>(row_labels.size()); r < rows && heatmap.row_labels.empty(); ++r) {
    row_labels.push_back(std::to_string(r));
  }
  for (int c = static_cast<int>(column_labels.size()); c < columns && heatmap.column_labels.empty();
       ++c) {
    column_labels.push_back(std::to_string(c));
  }
  // Measure labels with a scratch canvas.
  Canvas scratch(8, 8);
  double row_label_w = 0.0;
  for (const auto& l : row_labels)
    row_label_w = std::max(row_label_w, scratch.TextWidth(l, kTickSize));
  double column_label_w = 0.0;
  for (const auto& l : column_labels) {
    column_label_w = std::max(column_label_w, scratch.TextWidth(l, kTickSize));
  }
  const bool rotate_columns = column_label_w > cell_size - 4;
  const double column_label_h =
      rotate_columns ? column_label_w * std::sin(M_PI / 4) + kTickSize : kTickSize + 4.0;
  const std::vector<double> bar_ticks = TicksWithin(v_min, v_max, 6);
  const int bar_decimals = bar_ticks.size() >= 2 ? DecimalsForStep(bar_ticks[1] - bar_ticks[0]) : 2;
  double bar_tick_w = 0.0;
  for (double t : bar_ticks) {
    bar_tick_w = std::max(bar_tick_w, scratch.TextWidth(FormatTick(t, bar_decimals), kTickSize));
  }
  const double grid_w = static_cast<double>(columns) * cell_size;
  const double grid_h = static_cast<double>(rows) * cell_size;
  const double title_h = heatmap.title.empty() ? 12.0 : kTitleSize + 22.0;
  const double left =
      12.0 + (heatmap.y_label.empty() ? 0.0 : kLabelSize + 10.0) + row_label_w + 8.0;
  const double bar_w = 18.0;
  const double bar_gap = 16.0;
  const double right_extra = bar_gap + bar_w + 6.0 + bar_tick_w +
                             (heatmap.colorbar_label.empty() ? 0.0 : kLabelSize + 14.0) + 12.0;
  const double bottom_extra =
      6.0 + column_label_h + (heatmap.x_label.empty() ? 0.0 : kLabelSize + 12.0) + 10.0;
  const double title_w = scratch.TextWidth(heatmap.title, kTitleSize, true) + 24.0;
  const int width = static_cast<int>(std::ceil(std::max(left + grid_w + right_extra, title_w)));
  const int height = static_cast<int>(std::ceil(title_h + grid_h + bottom_extra));
  Canvas canvas(width, height);

  HeatmapLayout layout;
  layout.rows = rows;
  layout.columns = columns;
  layout.v_min = v_min;
  layout.v_max = v_max;
  layout.grid = {left, title_h, grid_w, grid_h};
  layout.colorbar = {left + grid_w + bar_gap, title_h, bar_w, grid_h};

  if (!heatmap.title.empty()) {
    canvas.DrawText(
        {width / 2.0, 10.0}, heatmap.title,
        {.size = kTitleSize, .bold = true, .h_align = HAlign::kCenter, .v_align = VAlign::kTop});
  }
  const double value_size = std::clamp(cell_size * 0.27, 7.0, 14.0);
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < columns; ++c) {
      const Rect cell = layout.Cell(r, c);
      const double v = heatmap.values[r][c];
      if (!Finite(v)) {
        canvas.FillRect(cell, kMissingColor);
        continue;
      }
      const Color color = MapColor(heatmap.colormap, (v - v_min) / (v_max - v_min));
      canvas.FillRect(cell, color);
      if (heatmap.show_values) {
        const double luminance = 0.299 * color.r + 0.587 * color.g + 0.114 * color.b;
        char buffer[64];
        std::snprintf(buffer, sizeof(buffer), "%.*f", heatmap.value_decimals, v);
        canvas.DrawText({cell.x + cell.w / 2.0, cell.y + cell.h / 2.0}, buffer,
                        {.size = value_size,
                         .color = luminance > 0.55 ? kBlack : kWhite,
                         .h_align = HAlign::kCenter,
                         .v_align = VAlign::kMiddle});
      }
    }
  }
  // Thin white separators between cells keep neighbouring cells distinguishable.
  for (int c = 1; c < columns; ++c) {
    const double x = layout.grid.x + c * static_cast<double>(cell_size);
    canvas.DrawLine({x, layout.grid.y}, {x, layout.grid.Bottom()}, kWhite, 1.0);
  }
  for (int r = 1; r < rows; ++r) {
    const double y = layout.grid.y + r * static_cast<double>(cell_size);
    canvas.DrawLine({layout.grid.x, y}, {layout.grid.Right(), y}, kWhite, 1.0);
  }
  for (int r = 0; r < rows; ++r) {
    const Rect cell = layout.Cell(r, 0);
    canvas.DrawText({left - 8.0, cell.y + cell.h / 2.0}, row_labels[r],
                    {.size = kTickSize,
                     .color = kAxisColor,
                     .h_align = HAlign::kRight,
                     .v_align = VAlign::kMiddle});
  }
  for (int c = 0; c < columns; ++c) {
    const Rect cell = layout.Cell(0, c);
    const double cx = cell.x + cell.w / 2.0;
    const double y = layout.grid.Bottom() + 6.0;
    if (rotate_columns) {
      canvas.DrawText({cx + 4.0, y + 2.0}, column_labels[c],
                      {.size = kTickSize,
                       .color = kAxisColor,
                       .h_align = HAlign::kRight,
                       .v_align = VAlign::kTop,
                       .angle_degrees = 45.0});
    } else {
      canvas.DrawText({cx, y}, column_labels[c],
                      {.size = kTickSize,
                       .color = kAxisColor,
                       .h_align = HAlign::kCenter,
                       .v_align = VAlign::kTop});
    }
  }
  if (!heatmap.x_label.empty()) {
    canvas.DrawText({layout.grid.x + grid_w / 2.0, height - 10.0}, heatmap.x_label,
                    {.size = kLabelSize, .h_align = HAlign::kCenter, .v_align = VAlign::kBottom});
  }
  if (!heatmap.y_label.empty()) {
    canvas.DrawText({12.0, layout.grid.y + grid_h / 2.0}, heatmap.y_label,
                    {.size = kLabelSize,
                     .h_align = HAlign::kCenter,
                     .v_align = VAlign::kTop,
                     .angle_degrees = 90.0});
  }
  // Colour bar: one-pixel rows from v_max (top) to v_min (bottom).
  const Rect& bar = layout.colorbar;
  const int bar_rows = static_cast<int>(std::ceil(bar.h));
  for (int i = 0; i < bar_rows; ++i) {
    const double t = 1.0 - (i + 0.5) / bar.h;
    canvas.FillRect({bar.x, bar.y + i, bar.w, 1.0}, MapColor(heatmap.colormap, t));
  }
  canvas.StrokeRect({bar.x - 0.5, bar.y - 0.5, bar.w + 1.0, bar.h + 1.0}, kAxisColor, 1.0);
  for (double t : bar_ticks) {
    const double py = bar.Bottom() - (t - v_min) / (v_max - v_min) * bar.h;
    canvas.DrawLine({bar.Right(), py}, {bar.Right() + 4.0, py}, kAxisColor, 1.0);
    canvas.DrawText({bar.Right() + 6.0, py}, FormatTick(t, bar_decimals),
                    {.size = kTickSize, .color = kAxisColor, .v_align = VAlign::kMiddle});
  }
  if (!heatmap.colorbar_label.empty()) {
    canvas.DrawText({bar.Right() + 6.0 + bar_tick_w + 10.0, bar.y + bar.h / 2.0},
                    heatmap.colorbar_label,
                    {.size = kLabelSize,
                     .h_align = HAlign::kCenter,
                     .v_align = VAlign::kBottom,
                     .angle_degrees = -90.0});
  }
  canvas.WritePng(path);
  return layout;
}

BarLayout RenderBarChart(const BarChart& chart, const std::string& path, int width, int height) {
  const int categories = static_cast<int>(chart.categories.size());
  if (categories == 0 || chart.groups.empty()) throw UsageError("bar chart: no data");
  Range yr;
  yr.Add(0.0);
  for (const auto& g : chart.groups) {
    if (static_cast<int>(g.values.size()) != categories) {
      throw UsageError(internal::Concat("bar group '", g.label, "' has ", g.values.size(),
                                        " values for ", categories, " categories"));
    }
    if (!g.errors.empty() && g.errors.size() != g.values.size()) {
      throw UsageError(internal::Concat("bar group '", g.label, "' has ", g.errors.size(),
                                        " error bars for ", g.values.size(), " values"));
    }
    for (int c = 0; c < categories; ++c) {
      const double e = g.errors.empty() ? 0.0 : std::fabs(g.errors[c]);
      yr.Add(g.values[c] + e);
      yr.Add(g.values[c] - e);
    }
  }
  auto [y_min, y_max] = ValueAxis(chart.y_min, chart.y_max, yr);
  std::vector<double> x_ticks;
  for (int c = 0; c < categories; ++c) x_ticks.push_back(c);
  Canvas canvas(width, height);
  BarLayout layout;
  layout.area =
      DrawAxes(canvas, {0.0, 0.0, static_cast<double>(width), static_cast<double>(height)},
               chart.title, chart.x_label, chart.y_label, -0.5, categories - 0.5, y_min, y_max,
               x_ticks, TicksWithin(y_min, y_max, 6), chart.categories, false);
  const PlotArea& area = layout.area;
  const int groups = static_cast<int>(chart.groups.size());
  const double slot = area.rect.w / categories;
  const double bar_w = slot * 0.8 / groups;
  const double baseline = area.PixelY(std::clamp(0.0, y_min, y_max));
  canvas.Clip(area.rect);
  for (int g = 0; g < groups; ++g) {
    const BarGroup& group = chart.groups[g];
    const Color color = group.color ? *group.color : PaletteColor(g);
    std::vector<Rect> rects;
    for (int c = 0; c < categories; ++c) {
      const double x = area.rect.x + slot * c + slot * 0.1 + bar_w * g;
      const double top = area.PixelY(group.values[c]);
      const Rect rect = {x + 0.5, std::min(top, baseline), bar_w - 1.0, std::fabs(baseline - top)};
      canvas.FillRect(rect, color);
      rects.push_back(rect);
    }
    layout.bars.push_back(rects);
  }
  // Error bars on top of all bars.
  for (int g = 0; g < groups; ++g) {
    const BarGroup& group = chart.groups[g];
    if (group.errors.empty()) continue;
    for (int c = 0; c < categories; ++c) {
      const Rect& rect = layout.bars[g][c];
      const double cx = rect.x + rect.w / 2.0;
      const double e = std::fabs(group.errors[c]);
      const double y0 = area.PixelY(group.values[c] - e);
      const double y1 = area.PixelY(group.values[c] + e);
      const double cap = std::min(6.0, rect.w * 0.3);
      canvas.DrawLine({cx, y0}, {cx, y1}, kBlack, 1.2);
      canvas.DrawLine({cx - cap, y0}, {cx + cap, y0}, kBlack, 1.2);
      canvas.DrawLine({cx - cap, y1}, {cx + cap, y1}, kBlack, 1.2);
    }
  }
  canvas.ResetClip();
  DrawSpines(canvas, area);
  std::vector<LegendEntry> entries;
  for (int g = 0; g < groups; ++g) {
    if (chart.groups[g].label.empty()) continue;
    entries.push_back({chart.groups[g].label,
                       chart.groups[g].color ? *chart.groups[g].color : PaletteColor(g), true});
  }
  DrawLegend(canvas, area.rect, entries, chart.legend);
  canvas.WritePng(path);
  return layout;
}

ImageGridLayout RenderImageGrid(const ImageGrid& grid, const std::string& path) {
  if (grid.images.empty()) throw UsageError("image grid: no images");
  if (!grid.captions.empty() && grid.captions.size() != grid.images.size()) {
    throw UsageError(internal::Concat("image grid: ", grid.captions.size(), " captions for ",
                                      grid.images.size(), " images"));
  }
  if (grid.columns < 1 || grid.scale < 1) {
    throw UsageError("image grid: columns and scale must be at least 1");
  }
  int max_w = 0;
  int max_h = 0;
  for (const auto& image : grid.images) {
    if (image.width < 1 || image.height < 1) throw UsageError("image grid: empty image");
    max_w = std::max(max_w, image.width * grid.scale);
    max_h = std::max(max_h, image.height * grid.scale);
  }
  const double caption_size = 12.0;
  const double pad = 12.0;
  Canvas scratch(8, 8);
  double caption_w = 0.0;
  for (const auto& c : grid.captions)
    caption_w = std::max(caption_w, scratch.TextWidth(c, caption_size));
  const double cell_w = std::max<double>(max_w, caption_w) + pad;
  const double cell_h = max_h + (grid.captions.empty() ? 0.0 : caption_size + 10.0) + pad;
  const int count = static_cast<int>(grid.images.size());
  const int columns = std::min(grid.columns, count);
  const int rows = (count + columns - 1) / columns;
  const double title_h = grid.title.empty() ? pad : kTitleSize + 24.0;
  const double title_w = scratch.TextWidth(grid.title, kTitleSize, true) + 2 * pad;
  const int width = static_cast<int>(std::ceil(std::max(pad + columns * cell_w, title_w)));
  const int height = static_cast<int>(std::ceil(title_h + rows * cell_h + pad / 2));
  Canvas canvas(width, height);
  if (!grid.title.empty()) {
    canvas.DrawText(
        {width / 2.0, 10.0}, grid.title,
        {.size = kTitleSize, .bold = true, .h_align = HAlign::kCenter, .v_align = VAlign::kTop});
  }
  const double x0 = (width - columns * cell_w) / 2.0 + pad / 2.0;
  ImageGridLayout layout;
  for (int i = 0; i < count; ++i) {
    const RasterImage& image = grid.images[i];
    const double cx = x0 + (i % columns) * cell_w + (cell_w - pad) / 2.0;
    const double top = title_h + (i / columns) * cell_h;
    const double w = image.width * grid.scale;
    const double h = image.height * grid.scale;
    const Rect dest = {std::round(cx - w / 2.0), std::round(top + (max_h - h) / 2.0), w, h};
    canvas.DrawImage(image, dest);
    canvas.StrokeRect({dest.x - 0.5, dest.y - 0.5, dest.w + 1.0, dest.h + 1.0},
                      Rgb255(170, 170, 170), 1.0);
    layout.cells.push_back(dest);
    if (!grid.captions.empty()) {
      canvas.DrawText({cx, top + max_h + 6.0}, grid.captions[i],
                      {.size = caption_size,
                       .color = kAxisColor,
                       .h_align = HAlign::kCenter,
                       .v_align = VAlign::kTop});
    }
  }
  canvas.WritePng(path);
  return layout;
}

}  // namespace neuromod::report
