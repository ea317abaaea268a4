#include "off_reader.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <string_view>
#include <vector>

#include "maskctl/core/error.hpp"
#include "maskctl/scene/polygon_triangulation.hpp"
#include "mesh_count_limit.hpp"

namespace maskctl::scene {
namespace {

// The file's meaningful lines, comments cut, each split into words.
class OffLines {
 public:
  OffLines(const std::string& text, const std::filesystem::path& path) : text_(text), path_(path.string()) {}

  // False at the end of the file.
  bool next() {
    words.clear();
    while (pos_ < text_.size() && words.empty()) {
      size_t eol = std::min(text_.find('\n', pos_), text_.size());
      std::string_view line(text_.data() + pos_, eol - pos_);
      pos_ = eol + 1;
      ++line_;
      line = line.substr(0, std::min(line.find('#'), line.size()));
      for (size_t i = 0; i < line.size();) {
        while (i < line.size() && is_blank(line[i])) ++i;
        size_t b = i;
        while (i < line.size() && !is_blank(line[i])) ++i;
        if (i > b) words.push_back(line.substr(b, i - b));
      }
    }
    return !words.empty();
  }
  [[noreturn]] void fail(const std::string& what) const {
    // Appended piecewise: GCC 12 warns (-Wrestrict, a false positive) on chained operator+.
    std::string shown;
    for (auto w : words) {
      if (!shown.empty()) shown += ' ';
      shown += w;
    }
    if (shown.size() > 60) shown.replace(60, std::string::npos, "...");
    std::string message = "OFF ";
    message += what;
    message += ", found '";
    message += shown;
    message += "'";
    throw Error({path_, line_}, message);
  }
  int line() const { return line_; }
  const std::string& path() const { return path_; }

  std::vector<std::string_view> words;

 private:
  static bool is_blank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }
  const std::string& text_;
  std::string path_;
  size_t pos_ = 0;
  int line_ = 0;
};

bool parse_count(std::string_view w, unsigned long long& n) {
  if (w.empty() || w.size() > 18) return false;
  auto [p, ec] = std::from_chars(w.data(), w.data() + w.size(), n);
  return ec == std::errc() && p == w.data() + w.size();
}

bool parse_coordinate(std::string_view w, float& x) {
  // strtod, not from_chars: GCC 12's float from_chars is there, but strtod also takes "+1" and
  // what other tools print.
  std::string s(w);
  char* end = nullptr;
  double v = std::strtod(s.c_str(), &end);
  if (end != s.c_str() + s.size() || !std::isfinite(v)) return false;
  x = float(v);
  return std::isfinite(x);
}

}  // namespace

TriangleMesh read_off(const std::filesystem::path& path, const std::string& text, const MeshLimits& lim) {
  OffLines in(text, path);
  if (!in.next()) throw Error({path.string(), 1}, "empty OFF file");
  // The keyword, then the counts on the same line or the next; ModelNet glues the first count on.
  static const char* magics[] = {"STCNOFF", "STNOFF", "STCOFF", "STOFF", "CNOFF", "NOFF", "COFF", "OFF"};
  std::string_view first = in.words[0];
  const char* magic = nullptr;
  for (const char* m : magics)
    if (first.substr(0, std::string_view(m).size()) == m) {
      magic = m;
      break;
    }
  if (!magic) in.fail("file must start with the keyword OFF (or COFF, NOFF, ...)");
  std::vector<std::string_view> counts(in.words.begin() + 1, in.words.end());
  if (first.size() > std::string_view(magic).size()) counts.insert(counts.begin(), first.substr(std::string_view(magic).size()));
  if (!counts.empty() && counts[0] == "BINARY") in.fail("binary OFF is not supported (ASCII OFF expected)");
  if (counts.empty()) {
    if (!in.next()) throw Error({path.string(), in.line()}, "OFF header: vertex, face and edge counts expected");
    counts = in.words;
  }
  unsigned long long nv = 0, nf = 0, ne = 0;
  if (counts.size() < 2 || counts.size() > 3 || !parse_count(counts[0], nv) || !parse_count(counts[1], nf) ||
      (counts.size() == 3 && !parse_count(counts[2], ne)))
    in.fail("header: vertex, face and (optional) edge counts, non-negative integers, expected");
  // Each vertex line holds at least 6 bytes ("0 0 0\n"), each face line 8.
  const Where header{path.string(), in.line()};
  if (nv > lim.max_vertices || nv * 6 > text.size())
    refuse_mesh_count(header, "vertex", nv, std::min<unsigned long long>(lim.max_vertices, text.size() / 6));
  if (nf > lim.max_faces || nf * 8 > text.size())
    refuse_mesh_count(header, "face", nf, std::min<unsigned long long>(lim.max_faces, text.size() / 8));

  TriangleMesh out;
  out.vertices.reserve(size_t(nv));
  for (unsigned long long v = 0; v < nv; ++v) {
    if (!in.next())
      throw Error({path.string(), in.line()}, "OFF file ends after " + std::to_string(v) + " of " + std::to_string(nv) + " vertices");
    std::array<float, 3> p{};
    if (in.words.size() < 3 || !parse_coordinate(in.words[0], p[0]) || !parse_coordinate(in.words[1], p[1]) ||
        !parse_coordinate(in.words[2], p[2]))
      in.fail("vertex: three finite coordinates expected");
    out.vertices.push_back(p);
  }
  const unsigned long long max_corners = std::min<unsigned long long>(lim.max_face_vertices, std::max<unsigned long long>(nv, 3));
  std::vector<uint32_t> corners;
  for (unsigned long long f = 0; f < nf; ++f) {
    if (!in.next())
      throw Error({path.string(), in.line()}, "OFF file ends after " + std::to_string(f) + " of " + std::to_string(nf) + " faces");
    unsigned long long k = 0;
    if (!parse_count(in.words[0], k) || k < 3 || k > max_corners)
      in.fail("face: a corner count in 3.." + std::to_string(max_corners) +
              " expected first (at most the vertex count and MeshLimits::max_face_vertices)");
    if (in.words.size() < k + 1) in.fail("face: " + std::to_string(k) + " vertex indices expected after the count");
    corners.clear();
    for (unsigned long long c = 1; c <= k; ++c) {
      unsigned long long i = 0;
      if (!parse_count(in.words[c], i) || i >= nv)
        in.fail("face: vertex indices in 0.." + std::to_string(nv ? nv - 1 : 0) + " expected");
      corners.push_back(uint32_t(i));
    }
    for (const auto& t : triangulate_polygon(out.vertices, corners)) out.faces.push_back(t);
  }
  return out;
}

}  // namespace maskctl::scene
