#pragma once
// The fused backend of the body priors (control/body_prior.hpp): each prior's whole loss, from
// the joints to mean + max of its hinge, as one autograd node with a plain C++ forward and
// backward; CPU tensors only. Each returns the loss [B] (differentiable) and what the prior
// reports, detached, computed in the same sweep.
#include <torch/torch.h>

namespace maskctl::control::detail {

struct FusedPrior {
  torch::Tensor loss;     // [B]: mean + max of relu(excess), / the prior's divisor
  torch::Tensor largest;  // [B]: the largest excess, relu'd (what excess_beyond_reference reports)
  torch::Tensor extra;    // [B]: the prior's own report (see each function), or undefined
};

// Excess |rigid[t+2] - 2 rigid[t+1] + rigid[t]| - limit over joints and frames (T >= 3);
// extra: the largest acceleration itself.
FusedPrior acceleration_hinge_fused(const torch::Tensor& rigid, double limit);

// Excess |joints - rigid| - allowed, allowed [B or 1, 1, 22] per joint; differentiable in joints and rigid.
FusedPrior rigidity_hinge_fused(const torch::Tensor& joints, const torch::Tensor& rigid, const torch::Tensor& allowed);

// Excess goals::physical::foot_skating_violation of the four foot joints (ankles, feet) minus
// `allowed` [B or 1, T - 1, 4] (undefined: none), loss / `divisor` (T >= 2).
FusedPrior skating_hinge_fused(const torch::Tensor& joints, const torch::Tensor& allowed, double max_speed, double contact_height,
                               double fps, double divisor);

// Excess |len / reference - 1| - allowed per bone and frame, reference [B or 1, 1, 21], allowed
// [B or 1, T, 21]; extra: the largest relative change of a bone from its own lower median over
// frames (bone_length_change).
FusedPrior bone_hinge_fused(const torch::Tensor& joints, const torch::Tensor& reference, const torch::Tensor& allowed);

}  // namespace maskctl::control::detail
