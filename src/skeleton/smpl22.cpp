#include "maskctl/skeleton/smpl22.hpp"

namespace maskctl::smpl22 {
int index_of(std::string_view name) {
  for (int i = 0; i < kJoints; ++i)
    if (kNames[size_t(i)] == name) return i;
  return -1;
}
}  // namespace maskctl::smpl22
