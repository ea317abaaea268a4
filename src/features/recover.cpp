#include "maskctl/features/recover.hpp"

#include "maskctl/core/error.hpp"
#include "recover_fused.hpp"

namespace maskctl::features {
namespace ti = torch::indexing;

torch::Tensor recover_joints(const torch::Tensor& in, RecoverBackend backend) {
  const bool batched = in.dim() == 3;
  torch::Tensor f = batched ? in : in.unsqueeze(0);
  if (f.dim() != 3 || f.size(2) < 67)
    throw Error("recover_joints: features [B,T,>=67] expected, got " + std::to_string(in.dim()) + "-d tensor");
  const int64_t T = f.size(1);
  if (backend == RecoverBackend::kFused && f.device().is_cpu() && T > 0) {
    torch::Tensor out = detail::recover_joints_fused(f);
    return batched ? out : out.squeeze(0);
  }
  // Root yaw: alpha_t = 2 * sum_{k<t} dim0_k (dim 0 holds half-angles).
  torch::Tensor rate = f.index({ti::Slice(), ti::Slice(), 0});
  torch::Tensor theta = torch::cat({torch::zeros_like(rate.index({ti::Slice(), ti::Slice(0, 1)})),
                                    torch::cumsum(rate.index({ti::Slice(), ti::Slice(0, T - 1)}), 1)},
                                   1);
  torch::Tensor c = torch::cos(2 * theta), s = torch::sin(2 * theta);  // [B,T]
  // Root xz: r_t = r_{t-1} + rot_y(-alpha_t) vel_{t-1}.
  torch::Tensor vx = f.index({ti::Slice(), ti::Slice(0, T - 1), 1});
  torch::Tensor vz = f.index({ti::Slice(), ti::Slice(0, T - 1), 2});
  torch::Tensor c1 = c.index({ti::Slice(), ti::Slice(1, T)}), s1 = s.index({ti::Slice(), ti::Slice(1, T)});
  torch::Tensor dx = vx * c1 - vz * s1, dz = vx * s1 + vz * c1;
  torch::Tensor zero = torch::zeros_like(rate.index({ti::Slice(), ti::Slice(0, 1)}));
  torch::Tensor rx = torch::cumsum(torch::cat({zero, dx}, 1), 1);
  torch::Tensor rz = torch::cumsum(torch::cat({zero, dz}, 1), 1);
  torch::Tensor ry = f.index({ti::Slice(), ti::Slice(), 3});
  // Joints 1..21: root-relative positions in the facing frame, rotated back and shifted.
  torch::Tensor ric = f.index({ti::Slice(), ti::Slice(), ti::Slice(4, 67)}).reshape({f.size(0), T, 21, 3});
  torch::Tensor x = ric.index({"...", 0}), y = ric.index({"...", 1}), z = ric.index({"...", 2});
  torch::Tensor cc = c.unsqueeze(-1), ss = s.unsqueeze(-1);
  torch::Tensor gx = x * cc - z * ss + rx.unsqueeze(-1);
  torch::Tensor gz = x * ss + z * cc + rz.unsqueeze(-1);
  torch::Tensor joints = torch::stack({gx, y, gz}, -1);
  torch::Tensor root = torch::stack({rx, ry, rz}, -1).unsqueeze(2);
  torch::Tensor out = torch::cat({root, joints}, 2);
  return batched ? out : out.squeeze(0);
}

}  // namespace maskctl::features
