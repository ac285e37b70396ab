// A small raster drawing surface for the report figures, written to PNG.
//
// The thesis's Chapter 5 figures (lifelong evaluation and training curves, Fig. 5.2–5.5, 5.9;
// β-coefficient and mask-distance heatmaps, Fig. 5.7 and 5.15; action probabilities, Fig. 5.8;
// the CT-graph and grid-world pictures of §5.9.4) are drawn with these primitives. The canvas is
// backed by cairo (antialiased vector drawing onto an ARGB image); cairo stays an implementation
// detail, so this header can be included without it. Coordinates are pixels, origin top-left.
#ifndef NEUROMOD_REPORT_PNG_CANVAS_H_
#define NEUROMOD_REPORT_PNG_CANVAS_H_

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace neuromod::report {

// Colour with components in [0, 1].
struct Color {
  double r = 0.0;
  double g = 0.0;
  double b = 0.0;
  double a = 1.0;
};

// From 8-bit components, e.g. Rgb255(31, 119, 180).
Color Rgb255(int r, int g, int b, double alpha = 1.0);
inline constexpr Color kWhite{1.0, 1.0, 1.0, 1.0};
inline constexpr Color kBlack{0.0, 0.0, 0.0, 1.0};

struct Point {
  double x = 0.0;
  double y = 0.0;
};

struct Rect {
  double x = 0.0;
  double y = 0.0;
  double w = 0.0;
  double h = 0.0;
  double Right() const { return x + w; }
  double Bottom() const { return y + h; }
  bool Contains(double px, double py) const {
    return px >= x && px <= x + w && py >= y && py <= y + h;
  }
};

// An 8-bit image, row-major with interleaved channels: 1 = grayscale, 3 = RGB, 4 = RGBA
// (straight, not premultiplied, alpha).
struct RasterImage {
  int width = 0;
  int height = 0;
  int channels = 1;
  std::vector<uint8_t> pixels;

  // Channel c of pixel (x, y).
  uint8_t At(int x, int y, int c = 0) const {
    return pixels[(static_cast<size_t>(y) * width + x) * channels + c];
  }
};

enum class HAlign { kLeft, kCenter, kRight };
// kTop/kBottom align the font's ascent/descent line, kMiddle centres the text's ink vertically
// on y, kBaseline puts the baseline at y.
enum class VAlign { kTop, kMiddle, kBaseline, kBottom };

struct TextStyle {
  double size = 13.0;  // pixels
  Color color = kBlack;
  bool bold = false;
  HAlign h_align = HAlign::kLeft;
  VAlign v_align = VAlign::kBaseline;
  double angle_degrees = 0.0;  // counter-clockwise rotation around the anchor
};

class Canvas {
 public:
  // Throws UsageError for non-positive sizes (or sizes above 16384 pixels).
  Canvas(int width, int height, Color background = kWhite);
  ~Canvas();
  Canvas(Canvas&&) noexcept;
  Canvas& operator=(Canvas&&) noexcept;
  Canvas(const Canvas&) = delete;
  Canvas& operator=(const Canvas&) = delete;

  int width() const { return width_; }
  int height() const { return height_; }

  void FillRect(const Rect& rect, Color color);
  void StrokeRect(const Rect& rect, Color color, double line_width = 1.0);
  void DrawLine(Point from, Point to, Color color, double line_width = 1.0, bool dashed = false);
  void DrawPolyline(std::span<const Point> points, Color color, double line_width = 1.5);
  void FillPolygon(std::span<const Point> points, Color color);
  void FillCircle(Point center, double radius, Color color);
  void DrawText(Point anchor, const std::string& text, const TextStyle& style);
  // Width and height (ascent + descent) of `text` in pixels, unrotated.
  double TextWidth(const std::string& text, double size, bool bold = false) const;
  double TextHeight(double size) const;
  // Draws `image` scaled to fill `dest`; nearest-neighbour sampling keeps upscaled pixels sharp.
  void DrawImage(const RasterImage& image, const Rect& dest);
  // Restricts drawing to `rect` until ResetClip().
  void Clip(const Rect& rect);
  void ResetClip();

  // The current pixels as RGBA.
  RasterImage Snapshot() const;
  // Writes the canvas as PNG atomically: to `path + ".tmp"`, then renamed over `path`. Throws
  // RuntimeFailure (naming the path) on failure.
  void WritePng(const std::string& path) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  int width_ = 0;
  int height_ = 0;
};

// Reads a PNG file as RGBA (channels = 4). Throws RuntimeFailure naming the path on failure.
RasterImage ReadPng(const std::string& path);

}  // namespace neuromod::report

#endif  // NEUROMOD_REPORT_PNG_CANVAS_H_
