#include "maskctl/render/canvas.hpp"

#include <cairo.h>

#include <algorithm>

#include "maskctl/core/atomic_file.hpp"
#include "maskctl/core/error.hpp"

namespace maskctl::render {

struct Canvas::Impl {
  cairo_surface_t* surface = nullptr;
  cairo_t* cr = nullptr;
  void colour(const Rgba& c) const { cairo_set_source_rgba(cr, c[0], c[1], c[2], c[3]); }
};

Canvas::Canvas(int width, int height, Rgba background) : impl_(std::make_unique<Impl>()), w_(width), h_(height) {
  if (width < 1 || height < 1 || width > 16384 || height > 16384) throw Error("canvas: size must be 1..16384 pixels");
  impl_->surface = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, width, height);
  impl_->cr = cairo_create(impl_->surface);
  impl_->colour(background);
  cairo_paint(impl_->cr);
}

Canvas::~Canvas() {
  cairo_destroy(impl_->cr);
  cairo_surface_destroy(impl_->surface);
}

void Canvas::polyline(const std::vector<Point>& p, Rgba colour, double width, bool dashed) {
  if (p.size() < 2) return;
  cairo_t* cr = impl_->cr;
  cairo_new_path(cr);
  cairo_move_to(cr, p[0][0], p[0][1]);
  for (size_t i = 1; i < p.size(); ++i) cairo_line_to(cr, p[i][0], p[i][1]);
  const double dash[2] = {6, 4};
  cairo_set_dash(cr, dash, dashed ? 2 : 0, 0);
  cairo_set_line_width(cr, width);
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
  impl_->colour(colour);
  cairo_stroke(cr);
  cairo_set_dash(cr, dash, 0, 0);
}

void Canvas::circle(Point c, double radius, Rgba colour, bool filled) {
  cairo_t* cr = impl_->cr;
  cairo_new_path(cr);
  cairo_arc(cr, c[0], c[1], radius, 0, 6.283185307179586);
  impl_->colour(colour);
  if (filled) cairo_fill(cr);
  else cairo_set_line_width(cr, 1.5), cairo_stroke(cr);
}

void Canvas::rect(Point min, Point max, Rgba colour, bool filled, double width) {
  cairo_t* cr = impl_->cr;
  cairo_new_path(cr);
  cairo_rectangle(cr, min[0], min[1], max[0] - min[0], max[1] - min[1]);
  impl_->colour(colour);
  if (filled) cairo_fill(cr);
  else cairo_set_line_width(cr, width), cairo_stroke(cr);
}

void Canvas::text(Point at, const std::string& s, Rgba colour, double size, double max_width) {
  cairo_t* cr = impl_->cr;
  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, size);
  if (max_width > 0) {
    cairo_text_extents_t e;
    cairo_text_extents(cr, s.c_str(), &e);
    if (e.x_advance > max_width) cairo_set_font_size(cr, std::max(7.0, size * max_width / e.x_advance));
  }
  impl_->colour(colour);
  cairo_move_to(cr, at[0], at[1]);
  cairo_show_text(cr, s.c_str());
}

namespace {
cairo_status_t append_bytes(void* closure, const unsigned char* data, unsigned int length) {
  static_cast<std::string*>(closure)->append(reinterpret_cast<const char*>(data), length);
  return CAIRO_STATUS_SUCCESS;
}
}  // namespace

void Canvas::save_png(const std::filesystem::path& path) const {
  cairo_surface_flush(impl_->surface);
  std::string bytes;
  if (cairo_surface_write_to_png_stream(impl_->surface, append_bytes, &bytes) != CAIRO_STATUS_SUCCESS)
    throw Error({path.string()}, "could not encode the picture as PNG");
  write_text_atomically(path, bytes);
}

Image read_png(const std::filesystem::path& path) {
  cairo_surface_t* s = cairo_image_surface_create_from_png(path.c_str());
  if (cairo_surface_status(s) != CAIRO_STATUS_SUCCESS) {
    cairo_surface_destroy(s);
    throw Error({path.string()}, "not a readable PNG");
  }
  Image im;
  im.width = cairo_image_surface_get_width(s);
  im.height = cairo_image_surface_get_height(s);
  const int stride = cairo_image_surface_get_stride(s);
  const unsigned char* d = cairo_image_surface_get_data(s);
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x) {
      const unsigned char* p = d + y * stride + 4 * x;  // native-endian ARGB32: B, G, R, A on little-endian
      im.pixels.push_back({p[2], p[1], p[0], p[3]});
    }
  cairo_surface_destroy(s);
  return im;
}

}  // namespace maskctl::render
