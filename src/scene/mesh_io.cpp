#include "maskctl/scene/mesh_io.hpp"

#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <cmath>
#include <fstream>

#include "maskctl/core/atomic_file.hpp"
#include "maskctl/core/error.hpp"

namespace maskctl::scene {
namespace fs = std::filesystem;
using OMesh = OpenMesh::TriMesh_ArrayKernelT<>;

static std::string lower_ext(const fs::path& p) {
  std::string e = p.extension().string();
  for (auto& c : e) c = char(std::tolower(static_cast<unsigned char>(c)));
  return e;
}

// OpenMesh trusts header counts; a quick look at the header bounds them by the file size first.
static void check_header_counts(const fs::path& path, const std::string& ext, const MeshLimits& lim) {
  auto size = fs::file_size(path);
  std::ifstream in(path, std::ios::binary);
  auto refuse = [&](const std::string& what, unsigned long long n, unsigned long long limit) {
    throw Error({path.string()}, what + " count " + std::to_string(n) + " exceeds " + std::to_string(limit) +
                                     " (the file size or the limit; raise MeshLimits if this mesh is real)");
  };
  if (ext == ".off") {
    std::string magic;
    unsigned long long nv = 0, nf = 0;
    in >> magic;
    if (magic.find("OFF") == std::string::npos) throw Error({path.string(), 1}, "OFF file must start with 'OFF'");
    if (!(in >> nv >> nf)) throw Error({path.string(), 2}, "OFF header: vertex and face counts expected");
    if (nv > lim.max_vertices || nv * 6 > size) refuse("vertex", nv, std::min<unsigned long long>(lim.max_vertices, size / 6));
    if (nf > lim.max_faces || nf * 8 > size) refuse("face", nf, std::min<unsigned long long>(lim.max_faces, size / 8));
  } else if (ext == ".ply") {
    std::string line;
    while (std::getline(in, line) && line.rfind("end_header", 0) != 0) {
      unsigned long long n = 0;
      char kind[32] = {0};
      if (std::sscanf(line.c_str(), "element %31s %llu", kind, &n) == 2) {
        unsigned long long limit = std::string(kind) == "vertex" ? lim.max_vertices : lim.max_faces;
        if (n > limit || n > size) refuse(std::string("PLY ") + kind, n, std::min<unsigned long long>(limit, size));
      }
    }
  } else if (ext == ".stl") {
    char head[80];
    uint32_t n = 0;
    if (in.read(head, 80) && in.read(reinterpret_cast<char*>(&n), 4) && std::string(head, 5) != "solid") {
      if (84 + uint64_t(n) * 50 != size)
        throw Error({path.string()}, "binary STL claims " + std::to_string(n) + " triangles but the file holds " +
                                         std::to_string((size - 84) / 50) + " (truncated?)");
      if (n > lim.max_faces) refuse("STL triangle", n, lim.max_faces);
    }
  }
}

TriangleMesh read_mesh(const fs::path& path, const MeshLimits& lim) {
  if (!fs::exists(path)) throw Error({path.string()}, "mesh file not found");
  std::string ext = lower_ext(path);
  if (ext != ".obj" && ext != ".ply" && ext != ".off" && ext != ".stl")
    throw Error({path.string()}, "unsupported mesh format '" + ext + "' (OBJ, PLY, OFF or STL expected)");
  check_header_counts(path, ext, lim);
  OMesh m;
  OpenMesh::IO::Options opt;
  // OpenMesh prints its own complaints to std::cerr; we report one clear error instead.
  std::streambuf* old = std::cerr.rdbuf(nullptr);
  bool ok = OpenMesh::IO::read_mesh(m, path.string(), opt);
  std::cerr.rdbuf(old);
  if (!ok) throw Error({path.string()}, "cannot parse mesh (malformed " + ext.substr(1) + " file)");
  if (m.n_vertices() > lim.max_vertices) throw Error({path.string()}, "too many vertices");
  TriangleMesh out;
  out.vertices.reserve(m.n_vertices());
  for (auto v : m.vertices()) {
    auto p = m.point(v);
    for (int c = 0; c < 3; ++c)
      if (!std::isfinite(p[c])) throw Error({path.string()}, "vertex " + std::to_string(v.idx()) + " has a non-finite coordinate");
    out.vertices.push_back({p[0], p[1], p[2]});
  }
  for (auto f : m.faces()) {
    std::array<uint32_t, 3> t{};
    int k = 0;
    for (auto v : m.fv_range(f))
      if (k < 3) t[size_t(k++)] = uint32_t(v.idx());
    if (k == 3) out.faces.push_back(t);
  }
  if (out.faces.empty()) throw Error({path.string()}, "mesh has no faces");
  return out;
}

void write_mesh(const fs::path& path, const TriangleMesh& mesh) {
  std::string ext = lower_ext(path);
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
  fs::path tmp = path.parent_path() / ("." + path.stem().string() + ".tmp" + ext);
  if (!OpenMesh::IO::write_mesh(m, tmp.string())) throw Error({path.string()}, "cannot write mesh");
  fs::rename(tmp, path);
}

}  // namespace maskctl::scene
