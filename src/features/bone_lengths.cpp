#include "maskctl/features/bone_lengths.hpp"

#include <vector>

#include "maskctl/skeleton/smpl22.hpp"

namespace maskctl::features {

torch::Tensor bone_lengths(const torch::Tensor& joints) {
  std::vector<int64_t> child, parent;
  for (int j = 1; j < smpl22::kJoints; ++j) child.push_back(j), parent.push_back(smpl22::kParents[size_t(j)]);
  torch::Tensor d = joints.index_select(2, torch::tensor(child)) - joints.index_select(2, torch::tensor(parent));
  // The epsilon keeps the gradient finite where a bone collapses to a point.
  return torch::sqrt((d * d).sum(-1) + 1e-12);
}

}  // namespace maskctl::features
