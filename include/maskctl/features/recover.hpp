#pragma once
// R(features) -> joints: the differentiable map every control method uses (METHOD.md 1.4).
// Reads only channels 0..66; batched; gradients flow to the input.
#include <torch/torch.h>

namespace maskctl::features {

// Which implementation of R runs. kFused: one autograd node with a plain C++ forward and backward
// (features/recover_fused.cpp), the default: control runs R forward and backward at every decoder
// pass, where its 30-odd small libtorch ops cost a fifth of the pass at batch 1. kLibtorch: the
// graph of libtorch ops, the reference the fused kernel is held to (tests/test_recover.cpp), as
// recover_cpu.hpp is the plain-data one.
enum class RecoverBackend { kFused, kLibtorch };

// The channels R reads: [0, kRecoverChannels), the root and the joints' positions (humanml3d.hpp).
inline constexpr int kRecoverChannels = 67;

// features [B,T,263] (or [T,263]) -> joints [B,T,22,3] (or [T,22,3]).
torch::Tensor recover_joints(const torch::Tensor& features, RecoverBackend backend = RecoverBackend::kFused);

}  // namespace maskctl::features
