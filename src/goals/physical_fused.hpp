#pragma once
// The fused backend of goals::physical::self_penetration (physical.hpp); CPU tensors only.
#include <torch/torch.h>

#include <vector>

namespace maskctl::goals::physical {

// The checked capsule pairs (skeleton/self_collision.hpp) as joint indices and summed radii (m).
struct CapsulePairs {
  std::vector<int64_t> a0, a1, b0, b1;  // capsule a: joints a0-a1, capsule b: b0-b1
  std::vector<double> radius;
};
const CapsulePairs& capsule_pairs();

namespace detail {

torch::Tensor self_penetration_fused(const torch::Tensor& joints, double margin);

}  // namespace detail

}  // namespace maskctl::goals::physical
