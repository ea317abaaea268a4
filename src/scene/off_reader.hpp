#pragma once
// OFF, read here rather than by OpenMesh: its reader stops at a '#' comment after the keyword and
// returns a mesh with no faces, and it cannot read the header forms real files use ("OFF 8 6 0" on
// one line, ModelNet's glued "OFF490 518 0"). The format is one page; see read_off.
#include <filesystem>
#include <string>

#include "maskctl/scene/mesh.hpp"
#include "maskctl/scene/mesh_io.hpp"

namespace maskctl::scene {

// `text` is the file's content, `path` names it in errors. Comments ('#' to the end of a line)
// and blank lines are skipped anywhere; the keyword is OFF, COFF, NOFF, CNOFF or their ST
// variants; vertex lines may carry colours or normals after x y z, face lines a colour after
// their corners. Polygons are triangulated as the other formats' are.
TriangleMesh read_off(const std::filesystem::path& path, const std::string& text, const MeshLimits& limits);

}  // namespace maskctl::scene
