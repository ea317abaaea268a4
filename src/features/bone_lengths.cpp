#include "maskctl/features/bone_lengths.hpp"

#include <vector>

#include "maskctl/skeleton/smpl22.hpp"

namespace maskctl::features {

torch::Tensor bone_lengths(const torch::Tensor& joints) {
  // Built once: control evaluates bone lengths at every decoder pass.
  static const torch::Tensor child = torch::arange(1, smpl22::kJoints, torch::kLong), parent = [] {
    std::vector<int64_t> p;
    for (int j = 1; j < smpl22::kJoints; ++j) p.push_back(smpl22::kParents[size_t(j)]);
    return torch::tensor(p);
  }();
  torch::Tensor d = joints.index_select(2, child.to(joints.device())) - joints.index_select(2, parent.to(joints.device()));
  // The epsilon keeps the gradient finite where a bone collapses to a point.
  return torch::sqrt((d * d).sum(-1) + 1e-12);
}

}  // namespace maskctl::features
