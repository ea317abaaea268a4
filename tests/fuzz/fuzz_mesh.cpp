// Mesh loading goes through OpenMesh's file readers, so each input is written to a temporary
// file; its first byte picks the format.
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "fuzz_common.hpp"
#include "maskctl/scene/mesh_check.hpp"
#include "maskctl/scene/mesh_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* d, size_t n) {
  if (n < 1) return 0;
  static const char* ext[] = {".obj", ".ply", ".off", ".stl"};
  const auto path = std::filesystem::temp_directory_path() / ("maskctl_fuzz_mesh_" + std::to_string(::getpid()) + ext[d[0] % 4]);
  std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(d + 1), std::streamsize(n - 1));
  maskctl::fuzz::guarded([&] {
    maskctl::scene::MeshLimits lim;
    lim.max_vertices = 20000;
    lim.max_faces = 20000;
    auto m = maskctl::scene::read_mesh(path, lim);
    maskctl::scene::TriangleMesh repaired;
    (void)maskctl::scene::check_and_repair(m, repaired, m.triangles() < 2000);
  });
  std::filesystem::remove(path);
  return 0;
}
