#pragma once
// R(features) -> joints: the differentiable map every control method uses (METHOD.md 1.4).
// Reads only channels 0..66; batched; gradients flow to the input.
#include <torch/torch.h>

namespace maskctl::features {

// features [B,T,263] (or [T,263]) -> joints [B,T,22,3] (or [T,22,3]).
torch::Tensor recover_joints(const torch::Tensor& features);

}  // namespace maskctl::features
