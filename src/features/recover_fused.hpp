#pragma once
// The fused backend of features::recover_joints (recover.hpp): features [B, T, >=67], CPU.
#include <torch/torch.h>

namespace maskctl::features::detail {

torch::Tensor recover_joints_fused(const torch::Tensor& features);

}  // namespace maskctl::features::detail
