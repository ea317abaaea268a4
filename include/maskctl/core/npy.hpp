#pragma once
// NumPy .npy files (format 1.0/2.0/3.0): float32 or float64, either byte order, C or Fortran
// order (numpy writes the latter for a transposed array) are read; other dtypes are refused with a
// clear error. Written files are little-endian float32 in C order, numpy's default.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace maskctl {

struct NpyArray {
  std::vector<int64_t> shape;
  std::vector<float> data;  // row-major
  int64_t size() const;
};

struct NpyLimits {
  int64_t max_elements = int64_t(1) << 31;  // 8 GiB of float32; raise with --max-elements
};

NpyArray read_npy(const std::filesystem::path& path, const NpyLimits& limits = {});
NpyArray parse_npy(const std::string& bytes, const std::string& name, const NpyLimits& limits = {});
void write_npy(const std::filesystem::path& path, const std::vector<int64_t>& shape,
               const float* data);
std::string encode_npy(const std::vector<int64_t>& shape, const float* data);

}  // namespace maskctl
