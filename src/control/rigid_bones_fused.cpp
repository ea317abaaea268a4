#include "rigid_bones_fused.hpp"

#include <cmath>

#include "maskctl/skeleton/smpl22.hpp"

namespace maskctl::control::detail {

namespace {

using torch::autograd::AutogradContext;
using torch::autograd::tensor_list;

constexpr int kJ = smpl22::kJoints;
constexpr double kEps = 1e-12;  // as the reference: keeps a collapsed bone's direction finite

// One frame: o[k] = o[parent] + L[k-1] * (j[k] - j[parent]) / |j[k] - j[parent]|, o[0] = j[0].
template <class S>
void rebone_frame(const S* j, const S* L, S* o) {
  for (int c = 0; c < 3; ++c) o[c] = j[c];
  for (int k = 1; k < kJ; ++k) {
    const int p = smpl22::kParents[size_t(k)];  // parents come before their children
    const S d0 = j[3 * k] - j[3 * p], d1 = j[3 * k + 1] - j[3 * p + 1], d2 = j[3 * k + 2] - j[3 * p + 2];
    const S s = L[k - 1] / std::sqrt(d0 * d0 + d1 * d1 + d2 * d2 + S(kEps));
    o[3 * k] = o[3 * p] + s * d0, o[3 * k + 1] = o[3 * p + 1] + s * d1, o[3 * k + 2] = o[3 * p + 2] + s * d2;
  }
}

// One frame's gradients: `g` (the output's, overwritten as the accumulated gradient at each
// output joint) -> `gj` (the joints'), `gL` += (the lengths'). Children are visited before their
// parents, so each joint's accumulated gradient is complete when it is passed up.
template <class S>
void rebone_frame_backward(const S* j, const S* L, S* g, S* gj, S* gL) {
  for (int c = 0; c < 3 * kJ; ++c) gj[c] = 0;
  for (int k = kJ - 1; k >= 1; --k) {
    const int p = smpl22::kParents[size_t(k)];
    S d[3] = {j[3 * k] - j[3 * p], j[3 * k + 1] - j[3 * p + 1], j[3 * k + 2] - j[3 * p + 2]};
    const S n = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2] + S(kEps));
    const S u[3] = {d[0] / n, d[1] / n, d[2] / n};
    const S* G = g + 3 * k;
    const S uG = u[0] * G[0] + u[1] * G[1] + u[2] * G[2];
    gL[k - 1] += uG;
    // d(L u)/d(d) = L (I - u u^T) / n
    for (int c = 0; c < 3; ++c) {
      const S gd = L[k - 1] * (G[c] - u[c] * uG) / n;
      gj[3 * k + c] += gd;
      gj[3 * p + c] -= gd;
      g[3 * p + c] += G[c];
    }
  }
  for (int c = 0; c < 3; ++c) gj[c] += g[c];
}

struct RigidBones : torch::autograd::Function<RigidBones> {
  static torch::Tensor forward(AutogradContext* ctx, const torch::Tensor& joints, const torch::Tensor& lengths) {
    const torch::Tensor j = joints.contiguous(), L = lengths.to(joints.scalar_type()).contiguous();
    ctx->save_for_backward({j, L});
    torch::Tensor out = torch::empty_like(j);
    const int64_t B = j.size(0), T = j.size(1);
    AT_DISPATCH_FLOATING_TYPES(j.scalar_type(), "with_bone_lengths_fused", [&] {
      const scalar_t *jp = j.data_ptr<scalar_t>(), *Lp = L.data_ptr<scalar_t>();
      scalar_t* op = out.data_ptr<scalar_t>();
      for (int64_t b = 0; b < B; ++b)
        for (int64_t t = 0; t < T; ++t) rebone_frame(jp + (b * T + t) * 3 * kJ, Lp + b * (kJ - 1), op + (b * T + t) * 3 * kJ);
    });
    return out;
  }

  static tensor_list backward(AutogradContext* ctx, tensor_list grads) {
    const auto saved = ctx->get_saved_variables();
    const torch::Tensor &j = saved[0], &L = saved[1];
    if (!grads[0].defined()) return {torch::Tensor(), torch::Tensor()};
    torch::Tensor g = grads[0].to(j.scalar_type()).contiguous().clone();  // overwritten while accumulating
    torch::Tensor gj = torch::empty_like(j), gL = torch::zeros_like(L);
    const int64_t B = j.size(0), T = j.size(1);
    AT_DISPATCH_FLOATING_TYPES(j.scalar_type(), "with_bone_lengths_fused_backward", [&] {
      const scalar_t *jp = j.data_ptr<scalar_t>(), *Lp = L.data_ptr<scalar_t>();
      scalar_t *gp = g.data_ptr<scalar_t>(), *gjp = gj.data_ptr<scalar_t>(), *gLp = gL.data_ptr<scalar_t>();
      for (int64_t b = 0; b < B; ++b)
        for (int64_t t = 0; t < T; ++t) {
          const int64_t f = (b * T + t) * 3 * kJ;
          rebone_frame_backward(jp + f, Lp + b * (kJ - 1), gp + f, gjp + f, gLp + b * (kJ - 1));
        }
    });
    return {gj, gL};
  }
};

}  // namespace

torch::Tensor with_bone_lengths_fused(const torch::Tensor& joints, const torch::Tensor& lengths) {
  return RigidBones::apply(joints, lengths);
}

}  // namespace maskctl::control::detail
