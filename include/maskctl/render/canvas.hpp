#pragma once
// A small 2D canvas (lines, polylines, circles, rectangles, text) that writes PNG: the one
// interface the pictures draw through. Cairo lives behind it (src/render/cairo/), so a swap is one
// file. Coordinates are pixels, origin top left; colours are RGBA in 0..1.
#include <array>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace maskctl::render {

using Rgba = std::array<double, 4>;
using Point = std::array<double, 2>;

class Canvas {
 public:
  Canvas(int width, int height, Rgba background = {1, 1, 1, 1});
  ~Canvas();
  Canvas(const Canvas&) = delete;
  Canvas& operator=(const Canvas&) = delete;
  int width() const { return w_; }
  int height() const { return h_; }
  void polyline(const std::vector<Point>& p, Rgba colour, double width, bool dashed = false);
  void circle(Point c, double radius, Rgba colour, bool filled = true);
  void rect(Point min, Point max, Rgba colour, bool filled, double width = 1);
  // `max_width` > 0: a smaller font (down to 7 px) where the text would run past that many pixels.
  void text(Point at, const std::string& s, Rgba colour, double size = 12, double max_width = 0);
  // Writes the picture whole or not at all (temporary file, then rename).
  void save_png(const std::filesystem::path& path) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  int w_, h_;
};

// A PNG decoded to 8-bit RGBA rows (tests check pixels with it).
struct Image {
  int width = 0, height = 0;
  std::vector<std::array<unsigned char, 4>> pixels;  // row-major
  const std::array<unsigned char, 4>& at(int x, int y) const { return pixels[size_t(y) * size_t(width) + size_t(x)]; }
};
Image read_png(const std::filesystem::path& path);

}  // namespace maskctl::render
