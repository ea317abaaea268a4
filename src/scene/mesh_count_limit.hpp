#pragma once
// The one message every mesh reader gives for a count its header claims beyond the file's size or
// MeshLimits (mesh_io.cpp's OBJ, PLY and STL checks, off_reader.cpp).
#include <string>

#include "maskctl/core/error.hpp"

namespace maskctl::scene {

[[noreturn]] inline void refuse_mesh_count(const Where& where, const std::string& what, unsigned long long n, unsigned long long limit) {
  throw Error(where, what + " count " + std::to_string(n) + " exceeds " + std::to_string(limit) +
                         " (the file size or the limit; raise MeshLimits if this mesh is real)");
}

}  // namespace maskctl::scene
