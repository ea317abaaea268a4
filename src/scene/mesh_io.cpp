#include "maskctl/scene/mesh_io.hpp"

#include <OpenMesh/Core/IO/IOManager.hh>
#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/IO/importer/BaseImporter.hh>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <cmath>
#include <cerrno>
#include <cctype>
#include <cstdlib>
#include <fstream>
#include <optional>
#include <sstream>
#include <string_view>
#include <algorithm>

#include "maskctl/core/atomic_file.hpp"
#include "maskctl/core/error.hpp"
#include "maskctl/core/file_extension.hpp"
#include "maskctl/scene/polygon_triangulation.hpp"
#include "mesh_count_limit.hpp"
#include "off_reader.hpp"

namespace maskctl::scene {
namespace fs = std::filesystem;
using OMesh = OpenMesh::TriMesh_ArrayKernelT<>;

// A UTF-8 byte-order mark (Windows tools write one) and a line continued by a trailing '\' are
// OBJ's, but OpenMesh reads the first line's keyword as "\xEF\xBB\xBFv", drops that vertex and
// shifts every index after it. Returns the text with both undone, or nothing when it has neither.
static std::optional<std::string> normalized_obj(const std::string& text) {
  const bool bom = text.compare(0, 3, "\xEF\xBB\xBF") == 0;
  if (!bom && text.find("\\\n") == std::string::npos && text.find("\\\r\n") == std::string::npos) return std::nullopt;
  std::string out;
  out.reserve(text.size());
  for (size_t i = bom ? 3 : 0; i < text.size(); ++i) {
    if (text[i] == '\\' && i + 1 < text.size() && text[i + 1] == '\n') {
      out += ' ', ++i;
    } else if (text[i] == '\\' && i + 2 < text.size() && text[i + 1] == '\r' && text[i + 2] == '\n') {
      out += ' ', i += 2;
    } else {
      out += text[i];
    }
  }
  return out;
}

// ASCII STL in capitals ("SOLID", "FACET NORMAL", as some CAD tools write it) is read by OpenMesh
// only in lower case, and looks like a corrupt binary file otherwise.
static bool is_upper_case_ascii_stl(const std::string& head) {
  auto p = head.find_first_not_of(" \t\r\n");
  return p != std::string::npos && head.compare(p, 5, "SOLID") == 0 && head.find("FACET", p) != std::string::npos;
}

// OpenMesh trusts header counts; a quick look at the header bounds them by the file size first.
// Returns the text OpenMesh should read instead of the file, when the file needs undoing first.
static std::optional<std::string> check_header_counts(const fs::path& path, const std::string& ext, const MeshLimits& lim) {
  auto size = fs::file_size(path);
  std::ifstream in(path, std::ios::binary);
  auto refuse = [&](const std::string& what, unsigned long long n, unsigned long long limit) { refuse_mesh_count({path.string()}, what, n, limit); };

  if (ext == ".obj") {
    // OpenMesh's OBJ reader asserts (aborts) on a face corner without a vertex index ("f /1 2 3")
    // and indexes out of range on index 0 or a reference past the vertices: every face corner
    // is checked first. Corners are v, v/t, v//n or v/t/n; v counts from 1, or back from -1.
    // One pass over the file in memory (a scan has millions of lines): a forward reference is
    // checked against the final vertex count once it is known.
    std::string text(size, '\0');
    in.read(text.data(), std::streamsize(size));
    text.resize(size_t(in.gcount()));
    std::optional<std::string> normalized = normalized_obj(text);
    if (normalized) text = *normalized;
    unsigned long long seen = 0;
    struct Forward {
      int line;
      std::string corner;
      unsigned long long index, seen;
    };
    std::vector<Forward> forward;  // corners that point past the vertices read so far
    auto blank = [](char ch) { return ch == ' ' || ch == '\t' || ch == '\r' || ch == '\f' || ch == '\v'; };
    auto next_word = [&](std::string_view line, size_t& i) {
      while (i < line.size() && blank(line[i])) ++i;
      size_t b = i;
      while (i < line.size() && !blank(line[i])) ++i;
      return line.substr(b, i - b);
    };
    // The first word of each line, and the line after it.
    auto for_each_line = [&](auto&& fn) {
      int ln = 0;
      for (size_t pos = 0; pos < text.size();) {
        size_t eol = std::min(text.find('\n', pos), text.size());
        std::string_view line(text.data() + pos, eol - pos);
        pos = eol + 1;
        size_t i = 0;
        std::string_view w = next_word(line, i);
        fn(++ln, w, line.substr(i));
      }
    };
    auto vertex_lines = [&] {  // the whole file's, for an error message only
      unsigned long long n = 0;
      for_each_line([&](int, std::string_view w, std::string_view) { n += w == "v"; });
      return n;
    };
    auto corner_error = [&](int ln, const std::string& c, unsigned long long total, unsigned long long before) {
      throw Error({path.string(), ln}, "OBJ face corner '" + c + "': a vertex index in 1.." + std::to_string(total) +
                                           " (or -1..-" + std::to_string(before) + " counting back) expected, as v, v/t, v//n or v/t/n");
    };
    for_each_line([&](int ln, std::string_view w, std::string_view rest) {
      if (w == "v") ++seen;
      if (w != "f") return;
      size_t i = 0;
      auto word = [&] { return next_word(rest, i); };
      int corners = 0;
      for (std::string_view c = word(); !c.empty(); c = word(), ++corners) {
        std::string_view v = c.substr(0, std::min(c.find('/'), c.size()));
        bool ok = !v.empty() && v.size() < 19;
        size_t d = ok && (v[0] == '-' || v[0] == '+') ? 1 : 0;
        ok = ok && d < v.size();
        unsigned long long mag = 0;
        for (size_t k = d; ok && k < v.size(); ++k) {
          ok = std::isdigit(static_cast<unsigned char>(v[k])) != 0;
          mag = mag * 10 + unsigned(v[k] - '0');
        }
        ok = ok && mag != 0;
        for (char ch : c.substr(v.size())) ok = ok && (ch == '/' || ch == '-' || std::isdigit(static_cast<unsigned char>(ch)));
        if (ok && v[0] == '-') ok = mag <= seen;
        if (!ok) corner_error(ln, std::string(c), vertex_lines(), seen);
        if (v[0] != '-' && mag > seen) forward.push_back({ln, std::string(c), mag, seen});
        if ((unsigned long long)corners >= lim.max_face_vertices)
          throw Error({path.string(), ln}, "OBJ face has more than " + std::to_string(lim.max_face_vertices) + " corners (MeshLimits::max_face_vertices)");
      }
      if (corners < 3) throw Error({path.string(), ln}, "OBJ face with " + std::to_string(corners) + " corners: at least 3 expected");
    });
    if (seen > lim.max_vertices) refuse("vertex", seen, lim.max_vertices);
    for (const auto& f : forward)
      if (f.index > seen) corner_error(f.line, f.corner, seen, f.seen);
    return normalized;
  } else if (ext == ".ply") {
    // OpenMesh's PLY reader trusts the header's structure (a property before any element crashes
    // it), so the header is validated here first, line by line.
    static const std::vector<std::string> types = {"char", "uchar", "short", "ushort", "int", "uint", "float", "double",
                                                   "int8", "uint8", "int16", "uint16", "int32", "uint32", "float32", "float64"};
    auto is_type = [&](const std::string& t) { return std::find(types.begin(), types.end(), t) != types.end(); };
    std::string line;
    int ln = 0;
    bool have_element = false, ended = false, ascii = false;
    auto bad = [&](const std::string& what) { throw Error({path.string(), ln}, "PLY header: " + what + ", found '" + line + "'"); };
    // Each element's row count and its smallest row (bytes in a binary file): the body must hold
    // them, or OpenMesh reads past the end and makes faces of what it finds.
    struct Element {
      unsigned long long rows, min_row_bytes;
    };
    std::vector<Element> elements;
    auto type_size = [](const std::string& t) -> unsigned long long {
      if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return 1;
      if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
      if (t == "double" || t == "float64") return 8;
      return 4;
    };
    std::string element_name;
    while (std::getline(in, line)) {
      ++ln;
      if (!line.empty() && line.back() == '\r') line.pop_back();
      std::istringstream ls(line);
      std::string w;
      ls >> w;
      if (ln == 1) {
        if (w != "ply") bad("'ply' expected on the first line");
        continue;
      }
      if (ln == 2) {
        std::string f, v;
        ls >> f >> v;
        // Version 1.0 is the only PLY version; OpenMesh loops forever on some others ("solid1.0").
        std::string extra;
        if (w != "format" || (f != "ascii" && f != "binary_little_endian" && f != "binary_big_endian") || v != "1.0" || (ls >> extra))
          bad("'format ascii|binary_little_endian|binary_big_endian 1.0' expected");
        ascii = f == "ascii";
        continue;
      }
      if (w == "end_header") {
        ended = true;
        break;
      }
      if (w == "comment" || w == "obj_info") continue;
      if (w == "element") {
        std::string kind, extra;
        unsigned long long n = 0;
        if (!(ls >> kind >> n) || (ls >> extra)) bad("'element NAME COUNT' expected");
        unsigned long long limit = kind == "vertex" ? lim.max_vertices : lim.max_faces;
        if (n > limit || n > size) refuse(std::string("PLY ") + kind, n, std::min<unsigned long long>(limit, size));
        have_element = true;
        elements.push_back({n, 0});
        element_name = kind;
      } else if (w == "property") {
        if (!have_element) bad("'property' before any 'element'");
        std::string t, a, b, name, extra;
        if (!(ls >> t)) bad("'property TYPE NAME' expected");
        if (t == "list") {
          if (!(ls >> a >> b >> name) || !is_type(a) || !is_type(b) || (ls >> extra)) bad("'property list COUNT_TYPE ITEM_TYPE NAME' expected");
          elements.back().min_row_bytes += type_size(a) + (element_name == "face" ? 3 * type_size(b) : 0);
        } else if (!is_type(t) || !(ls >> name) || (ls >> extra)) {
          bad("'property TYPE NAME' expected");
        } else {
          elements.back().min_row_bytes += type_size(t);
        }
      } else {
        bad("'element', 'property', 'comment' or 'end_header' expected");
      }
    }
    if (!ended) throw Error({path.string(), ln}, "PLY header has no 'end_header'");
    unsigned long long rows = 0, bytes = 0;
    for (const auto& e : elements) rows += e.rows, bytes += e.rows * e.min_row_bytes;
    if (ascii) {
      unsigned long long lines = 0;
      while (std::getline(in, line))
        if (line.find_first_not_of(" \t\r") != std::string::npos) ++lines;
      if (lines < rows)
        throw Error({path.string()}, "PLY header declares " + std::to_string(rows) + " rows (vertices, faces, ...) but " +
                                         std::to_string(lines) + " lines follow it (truncated?)");
    } else {
      const auto at = in.tellg();
      const unsigned long long body = at < 0 ? 0 : size - (unsigned long long)at;
      if (body < bytes)
        throw Error({path.string()}, "PLY header's elements need at least " + std::to_string(bytes) + " bytes but " + std::to_string(body) +
                                         " follow it (truncated?)");
    }
  } else if (ext == ".stl") {
    char head[80];
    uint32_t n = 0;
    if (in.read(head, 80) && in.read(reinterpret_cast<char*>(&n), 4) && std::string(head, 5) != "solid") {
      if (is_upper_case_ascii_stl(std::string(head, 80))) {
        std::string text = read_text_file(path);
        std::transform(text.begin(), text.end(), text.begin(), [](char c) { return char(std::tolower(static_cast<unsigned char>(c))); });
        return text;
      }
      if (84 + uint64_t(n) * 50 != size)
        throw Error({path.string()}, "binary STL claims " + std::to_string(n) + " triangles but the file holds " +
                                         std::to_string((size - 84) / 50) + " (truncated?)");
      if (n > lim.max_faces) refuse("STL triangle", n, lim.max_faces);
    }
  }
  return std::nullopt;
}

namespace {

// OpenMesh's readers fill a halfedge mesh by default, and its TriMesh drops (without a word)
// any polygon whose edges clash with faces already added: one wrongly wound quad of a box loses
// triangles, and a scan's soup loses more. This importer keeps every polygon as the file has it,
// a polygon soup, and triangulates each (scene/polygon_triangulation.hpp); CGAL merges, orients
// and repairs the soup after (mesh_check.hpp), which is what it is made for.
class SoupImporter final : public OpenMesh::IO::BaseImporter {
 public:
  explicit SoupImporter(TriangleMesh& out) : out_(out) {}
  using VH = OpenMesh::VertexHandle;
  using HH = OpenMesh::HalfedgeHandle;
  using FH = OpenMesh::FaceHandle;
  using EH = OpenMesh::EdgeHandle;
  VH add_vertex(const OpenMesh::Vec3f& p) override {
    out_.vertices.push_back({p[0], p[1], p[2]});
    return VH(int(out_.vertices.size() - 1));
  }
  VH add_vertex(const OpenMesh::Vec3d& p) override { return add_vertex(OpenMesh::Vec3f(float(p[0]), float(p[1]), float(p[2]))); }
  VH add_vertex() override { return add_vertex(OpenMesh::Vec3f(0.f, 0.f, 0.f)); }
  FH add_face(const VHandles& corners) override {
    if (corners.size() < 3) return FH();
    for (const VH& v : corners)
      if (!v.is_valid() || size_t(v.idx()) >= out_.vertices.size()) {
        ++out_of_range_;
        return FH();
      }
    std::vector<uint32_t> c;
    for (const VH& v : corners) c.push_back(uint32_t(v.idx()));
    for (const auto& t : triangulate_polygon(out_.vertices, c)) out_.faces.push_back(t);
    return FH(int(polygons_++));
  }
  void set_point(VH v, const OpenMesh::Vec3f& p) override {
    if (v.is_valid() && size_t(v.idx()) < out_.vertices.size()) out_.vertices[size_t(v.idx())] = {p[0], p[1], p[2]};
  }
  size_t n_vertices() const override { return out_.vertices.size(); }
  size_t n_faces() const override { return polygons_; }
  size_t n_edges() const override { return 0; }
  // Halfedge connectivity (OpenMesh's own .om format only) and attributes: not kept.
  HH add_edge(VH, VH) override { return HH(); }
  FH add_face(HH) override { return FH(); }
  void add_face_texcoords(FH, VH, const std::vector<OpenMesh::Vec2f>&) override {}
  void add_face_texcoords(FH, VH, const std::vector<OpenMesh::Vec3f>&) override {}
  void set_face_texindex(FH, int) override {}
  void set_halfedge(VH, HH) override {}
  void set_normal(VH, const OpenMesh::Vec3f&) override {}
  void set_normal(VH, const OpenMesh::Vec3d&) override {}
  void set_color(VH, const OpenMesh::Vec3uc&) override {}
  void set_color(VH, const OpenMesh::Vec4uc&) override {}
  void set_color(VH, const OpenMesh::Vec3f&) override {}
  void set_color(VH, const OpenMesh::Vec4f&) override {}
  void set_texcoord(VH, const OpenMesh::Vec2f&) override {}
  void set_status(VH, const OpenMesh::Attributes::StatusInfo&) override {}
  void set_next(HH, HH) override {}
  void set_face(HH, FH) override {}
  void request_face_texcoords2D() override {}
  void set_texcoord(HH, const OpenMesh::Vec2f&) override {}
  void set_texcoord(VH, const OpenMesh::Vec3f&) override {}
  void set_texcoord(HH, const OpenMesh::Vec3f&) override {}
  void set_status(HH, const OpenMesh::Attributes::StatusInfo&) override {}
  void set_color(EH, const OpenMesh::Vec3uc&) override {}
  void set_color(EH, const OpenMesh::Vec4uc&) override {}
  void set_color(EH, const OpenMesh::Vec3f&) override {}
  void set_color(EH, const OpenMesh::Vec4f&) override {}
  void set_status(EH, const OpenMesh::Attributes::StatusInfo&) override {}
  void set_normal(FH, const OpenMesh::Vec3f&) override {}
  void set_normal(FH, const OpenMesh::Vec3d&) override {}
  void set_color(FH, const OpenMesh::Vec3uc&) override {}
  void set_color(FH, const OpenMesh::Vec4uc&) override {}
  void set_color(FH, const OpenMesh::Vec3f&) override {}
  void set_color(FH, const OpenMesh::Vec4f&) override {}
  void set_status(FH, const OpenMesh::Attributes::StatusInfo&) override {}
  void add_texture_information(int, std::string) override {}

  // Faces whose corners are not vertices of the file: refused after the read, not dropped.
  size_t out_of_range() const { return out_of_range_; }

 private:
  TriangleMesh& out_;
  size_t polygons_ = 0;
  size_t out_of_range_ = 0;
};

}  // namespace

TriangleMesh read_mesh(const fs::path& path, const MeshLimits& lim) {
  if (!fs::exists(path)) throw Error({path.string()}, "mesh file not found");
  std::string ext = lower_extension(path);
  if (ext != ".obj" && ext != ".ply" && ext != ".off" && ext != ".stl")
    throw Error({path.string()}, "unsupported mesh format '" + ext + "' (OBJ, PLY, OFF or STL expected)");
  TriangleMesh out;
  if (ext == ".off") {
    out = read_off(path, read_text_file(path), lim);
  } else {
    const std::optional<std::string> text = check_header_counts(path, ext, lim);
    SoupImporter soup(out);
    OpenMesh::IO::Options opt;
    // OpenMesh prints its own complaints to std::cerr; we report one clear error instead.
    std::streambuf* old = std::cerr.rdbuf(nullptr);
    bool ok = false;
    if (text) {
      std::istringstream is(*text);
      ok = OpenMesh::IO::IOManager().read(is, ext, soup, opt);
    } else {
      ok = OpenMesh::IO::IOManager().read(path.string(), soup, opt);
    }
    std::cerr.rdbuf(old);
    if (!ok) throw Error({path.string()}, "cannot parse mesh (malformed " + ext.substr(1) + " file)");
    if (soup.out_of_range() > 0)
      throw Error({path.string()}, (soup.out_of_range() == 1 ? std::string("1 face names") : std::to_string(soup.out_of_range()) + " faces name") +
                                       " vertices outside 0.." +
                                       std::to_string(out.vertices.empty() ? 0 : out.vertices.size() - 1) + " (the file's vertices)");
  }
  if (out.vertices.size() > lim.max_vertices) throw Error({path.string()}, "too many vertices");
  if (out.faces.size() > lim.max_faces) throw Error({path.string()}, "too many triangles");
  for (size_t v = 0; v < out.vertices.size(); ++v)
    for (float c : out.vertices[v])
      if (!std::isfinite(c)) throw Error({path.string()}, "vertex " + std::to_string(v) + " has a non-finite coordinate");
  if (out.faces.empty()) throw Error({path.string()}, "mesh has no faces");
  return out;
}

void write_mesh(const fs::path& path, const TriangleMesh& mesh) {
  std::string ext = lower_extension(path);
  if (ext == ".obj") {
    std::string s;
    char buf[96];
    for (const auto& v : mesh.vertices) {
      std::snprintf(buf, sizeof buf, "v %.6g %.6g %.6g\n", v[0], v[1], v[2]);
      s += buf;
    }
    for (const auto& f : mesh.faces) {
      std::snprintf(buf, sizeof buf, "f %u %u %u\n", f[0] + 1, f[1] + 1, f[2] + 1);
      s += buf;
    }
    write_text_atomically(path, s);
    return;
  }
  OMesh m;
  std::vector<OMesh::VertexHandle> vh;
  for (const auto& v : mesh.vertices) vh.push_back(m.add_vertex(OMesh::Point(v[0], v[1], v[2])));
  for (const auto& f : mesh.faces) m.add_face(vh[f[0]], vh[f[1]], vh[f[2]]);
  // Appended piecewise: GCC 12 warns (-Wrestrict, a false positive) on the chained operator+.
  std::string name = ".";
  name += path.stem().string();
  name += ".tmp";
  name += ext;
  fs::path tmp = path.parent_path() / name;
  if (!OpenMesh::IO::write_mesh(m, tmp.string())) throw Error({path.string()}, "cannot write mesh");
  fs::rename(tmp, path);
}

}  // namespace maskctl::scene
