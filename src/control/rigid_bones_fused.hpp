#pragma once
// The fused backend of control::with_bone_lengths (rigid_bones.hpp); CPU tensors only.
#include <torch/torch.h>

namespace maskctl::control::detail {

torch::Tensor with_bone_lengths_fused(const torch::Tensor& joints, const torch::Tensor& lengths);

}  // namespace maskctl::control::detail
