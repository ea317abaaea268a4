#pragma once
// Bone lengths of joint tensors, differentiable: the quantity a skeleton fit holds fixed, so
// control's body priors and the tokenizer's bone loss measure the same thing.
#include <torch/torch.h>

namespace maskctl::features {

// joints [B, T, 22, 3] -> bone lengths [B, T, 21] (child joint minus parent, SMPL-22 order of
// joints 1..21), metres.
torch::Tensor bone_lengths(const torch::Tensor& joints);

}  // namespace maskctl::features
