#include "neuromod/report/png_canvas.h"

#include <cairo.h>

#include <cmath>
#include <cstdio>
#include <utility>

#include "neuromod/core/error.h"

namespace neuromod::report {
namespace {

constexpr const char* kFontFamily = "DejaVu Sans";
constexpr int kMaxSide = 16384;

uint8_t Clamp255(double v) {
  if (v <= 0.0) return 0;
  if (v >= 255.0) return 255;
  return static_cast<uint8_t>(std::lround(v));
}

// Converts cairo's premultiplied native-endian ARGB32 image into straight RGBA.
RasterImage SurfaceToRgba(cairo_surface_t* surface) {
  cairo_surface_flush(surface);
  RasterImage image;
  image.width = cairo_image_surface_get_width(surface);
  image.height = cairo_image_surface_get_height(surface);
  image.channels = 4;
  image.pixels.resize(static_cast<size_t>(image.width) * image.height * 4);
  const int stride = cairo_image_surface_get_stride(surface);
  const unsigned char* data = cairo_image_surface_get_data(surface);
  const cairo_format_t format = cairo_image_surface_get_format(surface);
  for (int y = 0; y < image.height; ++y) {
    const auto* row = reinterpret_cast<const uint32_t*>(data + static_cast<size_t>(y) * stride);
    for (int x = 0; x < image.width; ++x) {
      const uint32_t argb = row[x];
      const double a = format == CAIRO_FORMAT_RGB24 ? 255.0 : static_cast<double>(argb >> 24);
      const double r = (argb >> 16) & 0xFF;
      const double g = (argb >> 8) & 0xFF;
      const double b = argb & 0xFF;
      uint8_t* out = &image.pixels[(static_cast<size_t>(y) * image.width + x) * 4];
      if (a == 0.0) {
        out[0] = out[1] = out[2] = out[3] = 0;
        continue;
      }
      out[0] = Clamp255(r * 255.0 / a);
      out[1] = Clamp255(g * 255.0 / a);
      out[2] = Clamp255(b * 255.0 / a);
      out[3] = static_cast<uint8_t>(a);
    }
  }
  return image;
}

}  // namespace

struct Canvas::Impl {
  cairo_surface_t* surface = nullptr;
  cairo_t* cr = nullptr;

  ~Impl() {
    if (cr != nullptr) cairo_destroy(cr);
    if (surface != nullptr) cairo_surface_destroy(surface);
  }

  void SetColor(Color c) const { cairo_set_source_rgba(cr, c.r, c.g, c.b, c.a); }

  void SelectFont(double size, bool bold) const {
    cairo_select_font_face(cr, kFontFamily, CAIRO_FONT_SLANT_NORMAL,
                           bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
    cairo_set_font_size(cr, size);
  }
};

Color Rgb255(int r, int g, int b, double alpha) { return {r / 255.0, g / 255.0, b / 255.0, alpha}; }

Canvas::Canvas(int width, int height, Color background)
    : impl_(std::make_unique<Impl>()), width_(width), height_(height) {
  if (width < 1 || height < 1 || width > kMaxSide || height > kMaxSide) {
    throw UsageError(internal::Concat("canvas size ", width, "x", height, " is outside 1..",
                                      kMaxSide, " pixels per side"));
  }
  impl_->surface = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, width, height);
  if (cairo_surface_status(impl_->surface) != CAIRO_STATUS_SUCCESS) {
    throw RuntimeFailure(
        internal::Concat("cannot create a ", width, "x", height,
                         " image: ", cairo_status_to_string(cairo_surface_status(impl_->surface))));
  }
  impl_->cr = cairo_create(impl_->surface);
  cairo_set_line_join(impl_->cr, CAIRO_LINE_JOIN_ROUND);
  cairo_set_line_cap(impl_->cr, CAIRO_LINE_CAP_BUTT);
  impl_->SetColor(background);
  cairo_paint(impl_->cr);
}

Canvas::~Canvas() = default;
Canvas::Canvas(Canvas&&) noexcept = default;
Canvas& Canvas::operator=(Canvas&&) noexcept = default;

void Canvas::FillRect(const Rect& rect, Color color) {
  impl_->SetColor(color);
  cairo_rectangle(impl_->cr, rect.x, rect.y, rect.w, rect.h);
  cairo_fill(impl_->cr);
}

void Canvas::StrokeRect(const Rect& rect, Color color, double line_width) {
  impl_->SetColor(color);
  cairo_set_line_width(impl_->cr, line_width);
  cairo_rectangle(impl_->cr, rect.x, rect.y, rect.w, rect.h);
  cairo_stroke(impl_->cr);
}

void Canvas::DrawLine(Point from, Point to, Color color, double line_width, bool dashed) {
  cairo_t* cr = impl_->cr;
  impl_->SetColor(color);
  cairo_set_line_width(cr, line_width);
  if (dashed) {
    const double dashes[] = {4.0 * line_width + 2.0, 3.0 * line_width + 1.0};
    cairo_set_dash(cr, dashes, 2, 0.0);
  }
  cairo_move_to(cr, from.x, from.y);
  cairo_line_to(cr, to.x, to.y);
  cairo_stroke(cr);
  cairo_set_dash(cr, nullptr, 0, 0.0);
}

void Canvas::DrawPolyline(std::span<const Point> points, Color color, double line_width) {
  if (points.size() < 2) return;
  cairo_t* cr = impl_->cr;
  impl_->SetColor(color);
  cairo_set_line_width(cr, line_width);
  cairo_move_to(cr, points[0].x, points[0].y);
  for (size_t i = 1; i < points.size(); ++i) cairo_line_to(cr, points[i].x, points[i].y);
  cairo_stroke(cr);
}

void Canvas::FillPolygon(std::span<const Point> points, Color color) {
  if (points.size() < 3) return;
  cairo_t* cr = impl_->cr;
  impl_->SetColor(color);
  cairo_move_to(cr, points[0].x, points[0].y);
  for (size_t i = 1; i < points.size(); ++i) cairo_line_to(cr, points[i].x, points[i].y);
  cairo_close_path(cr);
  cairo_fill(cr);
}

void Canvas::FillCircle(Point center, double radius, Color color) {
  impl_->SetColor(color);
  cairo_new_sub_path(impl_->cr);
  cairo_arc(impl_->cr, center.x, center.y, radius, 0.0, 2.0 * M_PI);
  cairo_fill(impl_->cr);
}

double Canvas::TextWidth(const std::string& text, double size, bool bold) const {
  impl_->SelectFont(size, bold);
  cairo_text_extents_t extents;
  cairo_text_extents(impl_->cr, text.c_str(), &extents);
  return extents.x_advance;
}

double Canvas::TextHeight(double size) const {
  impl_->SelectFont(size, false);
  cairo_font_extents_t font;
  cairo_font_extents(impl_->cr, &font);
  return font.ascent + font.descent;
}

void Canvas::DrawText(Point anchor, const std::string& text, const TextStyle& style) {
  if (text.empty()) return;
  cairo_t* cr = impl_->cr;
  impl_->SelectFont(style.size, style.bold);
  cairo_text_extents_t extents;
  cairo_text_extents(cr, text.c_str(), &extents);
  cairo_font_extents_t font;
  cairo_font_extents(cr, &font);
  double dx = 0.0;
  switch (style.h_align) {
    case HAlign::kLeft:
      dx = 0.0;
      break;
    case HAlign::kCenter:
      dx = -extents.x_advance / 2.0;
      break;
    case HAlign::kRight:
      dx = -extents.x_advance;
      break;
  }
  double dy = 0.0;  // offset of the baseline from the anchor
  switch (style.v_align) {
    case VAlign::kTop:
      dy = font.ascent;
      break;
    case VAlign::kMiddle:
      // Centre the ink of typical text (digits and capitals sit between the baseline and roughly
      // 0.72 em) rather than the font box, which has a deep descent.
      dy = 0.36 * style.size;
      break;
    case VAlign::kBaseline:
      dy = 0.0;
      break;
    case VAlign::kBottom:
      dy = -font.descent;
      break;
  }
  cairo_save(cr);
  cairo_translate(cr, anchor.x, anchor.y);
  cairo_rotate(cr, -style.angle_degrees * M_PI / 180.0);
  impl_->SetColor(style.color);
  cairo_move_to(cr, dx, dy);
  cairo_show_text(cr, text.c_str());
  cairo_restore(cr);
}

void Canvas::DrawImage(const RasterImage& image, const Rect& dest) {
  if (image.width < 1 || image.height < 1) return;
  if (image.channels != 1 && image.channels != 3 && image.channels != 4) {
    throw UsageError(internal::Concat("image has ", image.channels,
                                      " channels; expected 1 (gray), 3 (RGB) or 4 (RGBA)"));
  }
  if (image.pixels.size() != static_cast<size_t>(image.width) * image.height * image.channels) {
    throw UsageError(internal::Concat("image of ", image.width, "x", image.height, "x",
                                      image.channels, " has ", image.pixels.size(), " bytes"));
  }
  cairo_surface_t* source =
      cairo_image_surface_create(CAIRO_FORMAT_ARGB32, image.width, image.height);
  const int stride = cairo_image_surface_get_stride(source);
  unsigned char* data = cairo_image_surface_get_data(source);
  for (int y = 0; y < image.height; ++y) {
    auto* row = reinterpret_cast<uint32_t*>(data + static_cast<size_t>(y) * stride);
    for (int x = 0; x < image.width; ++x) {
      uint32_t r, g, b, a = 255;
      if (image.channels == 1) {
        r = g = b = image.At(x, y);
      } else {
        r = image.At(x, y, 0);
        g = image.At(x, y, 1);
        b = image.At(x, y, 2);
        if (image.channels == 4) a = image.At(x, y, 3);
      }
      // Premultiply.
      r = (r * a + 127) / 255;
      g = (g * a + 127) / 255;
      b = (b * a + 127) / 255;
      row[x] = (a << 24) | (r << 16) | (g << 8) | b;
    }
  }
  cairo_surface_mark_dirty(source);
  cairo_t* cr = impl_->cr;
  cairo_save(cr);
  cairo_rectangle(cr, dest.x, dest.y, dest.w, dest.h);
  cairo_clip(cr);
  cairo_translate(cr, dest.x, dest.y);
  cairo_scale(cr, dest.w / image.width, dest.h / image.height);
  cairo_set_source_surface(cr, source, 0.0, 0.0);
  cairo_pattern_set_filter(cairo_get_source(cr), CAIRO_FILTER_NEAREST);
  cairo_paint(cr);
  cairo_restore(cr);
  cairo_surface_destroy(source);
}

void Canvas::Clip(const Rect& rect) {
  cairo_reset_clip(impl_->cr);
  cairo_rectangle(impl_->cr, rect.x, rect.y, rect.w, rect.h);
  cairo_clip(impl_->cr);
}

void Canvas::ResetClip() { cairo_reset_clip(impl_->cr); }

RasterImage Canvas::Snapshot() const { return SurfaceToRgba(impl_->surface); }

void Canvas::WritePng(const std::string& path) const {
  cairo_surface_flush(impl_->surface);
  const std::string tmp = path + ".tmp";
  const cairo_status_t status = cairo_surface_write_to_png(impl_->surface, tmp.c_str());
  if (status != CAIRO_STATUS_SUCCESS) {
    std::remove(tmp.c_str());
    throw RuntimeFailure(
        internal::Concat("cannot write PNG '", tmp, "': ", cairo_status_to_string(status)));
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw RuntimeFailure(internal::Concat("cannot rename '", tmp, "' to '", path, "'"));
  }
}

RasterImage ReadPng(const std::string& path) {
  cairo_surface_t* surface = cairo_image_surface_create_from_png(path.c_str());
  const cairo_status_t status = cairo_surface_status(surface);
  if (status != CAIRO_STATUS_SUCCESS) {
    cairo_surface_destroy(surface);
    throw RuntimeFailure(
        internal::Concat("cannot read PNG '", path, "': ", cairo_status_to_string(status)));
  }
  RasterImage image = SurfaceToRgba(surface);
  cairo_surface_destroy(surface);
  return image;
}

}  // namespace neuromod::report
