#include "recover_fused.hpp"

#include <cmath>
#include <vector>

namespace maskctl::features::detail {

namespace {

using torch::autograd::AutogradContext;
using torch::autograd::tensor_list;

// The root's yaw (cos, sin of alpha_t = 2 * sum_{k<t} f[k][0]) of one motion's T frames.
template <class S>
void root_yaw(const S* f, int64_t T, int64_t C, std::vector<S>& c, std::vector<S>& s) {
  S theta = 0;
  for (int64_t t = 0; t < T; ++t) {
    c[size_t(t)] = std::cos(2 * theta), s[size_t(t)] = std::sin(2 * theta);
    theta += f[t * C];
  }
}

// As the reference (recover.cpp): r_t = r_{t-1} + rot_y(-alpha_t) v_{t-1}; joint k at
// rot_y(-alpha_t) ric_k + r_t, its height as given; the root's height is channel 3.
template <class S>
void recover_motion(const S* f, int64_t T, int64_t C, S* out) {
  const size_t n = static_cast<size_t>(T);
  std::vector<S> c(n), s(n);
  root_yaw(f, T, C, c, s);
  S rx = 0, rz = 0;
  for (int64_t t = 0; t < T; ++t) {
    const S* ft = f + t * C;
    if (t > 0) {
      const S vx = f[(t - 1) * C + 1], vz = f[(t - 1) * C + 2];
      rx += vx * c[size_t(t)] - vz * s[size_t(t)];
      rz += vx * s[size_t(t)] + vz * c[size_t(t)];
    }
    S* o = out + t * 66;
    o[0] = rx, o[1] = ft[3], o[2] = rz;
    for (int k = 1; k < 22; ++k) {
      const S x = ft[4 + 3 * (k - 1)], y = ft[5 + 3 * (k - 1)], z = ft[6 + 3 * (k - 1)];
      o[3 * k] = x * c[size_t(t)] - z * s[size_t(t)] + rx;
      o[3 * k + 1] = y;
      o[3 * k + 2] = x * s[size_t(t)] + z * c[size_t(t)] + rz;
    }
  }
}

// The chain rule through recover_motion, backwards: `G` [T, 22, 3] -> `gf` [T, C] (zeroed here).
template <class S>
void recover_motion_backward(const S* f, const S* G, int64_t T, int64_t C, S* gf) {
  const size_t n = static_cast<size_t>(T);
  std::vector<S> c(n), s(n), gc(n, 0), gs(n, 0), Rx(n, 0), Rz(n, 0);
  root_yaw(f, T, C, c, s);
  for (int64_t i = 0; i < T * C; ++i) gf[i] = 0;
  for (int64_t t = 0; t < T; ++t) {
    const S *ft = f + t * C, *g = G + t * 66;
    S* gt = gf + t * C;
    Rx[size_t(t)] = g[0], Rz[size_t(t)] = g[2];
    gt[3] = g[1];
    for (int k = 1; k < 22; ++k) {
      const S gx = g[3 * k], gy = g[3 * k + 1], gz = g[3 * k + 2];
      const S x = ft[4 + 3 * (k - 1)], z = ft[6 + 3 * (k - 1)];
      Rx[size_t(t)] += gx, Rz[size_t(t)] += gz;
      gt[4 + 3 * (k - 1)] = gx * c[size_t(t)] + gz * s[size_t(t)];
      gt[5 + 3 * (k - 1)] = gy;
      gt[6 + 3 * (k - 1)] = -gx * s[size_t(t)] + gz * c[size_t(t)];
      gc[size_t(t)] += gx * x + gz * z;
      gs[size_t(t)] += -gx * z + gz * x;
    }
  }
  // r_t is a running sum of the steps 1..t: step u's gradient is the sum of r's from u on.
  S Sx = 0, Sz = 0;
  for (int64_t t = T - 1; t >= 1; --t) {
    Sx += Rx[size_t(t)], Sz += Rz[size_t(t)];
    const S vx = f[(t - 1) * C + 1], vz = f[(t - 1) * C + 2];
    gf[(t - 1) * C + 1] = Sx * c[size_t(t)] + Sz * s[size_t(t)];
    gf[(t - 1) * C + 2] = -Sx * s[size_t(t)] + Sz * c[size_t(t)];
    gc[size_t(t)] += Sx * vx + Sz * vz;
    gs[size_t(t)] += -Sx * vz + Sz * vx;
  }
  // alpha_t = 2 * sum_{k<t} rate_k: rate k's gradient is the sum of alpha's beyond k.
  S acc = 0;
  for (int64_t k = T - 2; k >= 0; --k) {
    const size_t t = size_t(k + 1);
    acc += 2 * (-s[t] * gc[t] + c[t] * gs[t]);
    gf[k * C] = acc;
  }
}

struct Recover : torch::autograd::Function<Recover> {
  static torch::Tensor forward(AutogradContext* ctx, const torch::Tensor& features) {
    const torch::Tensor f = features.contiguous();
    ctx->save_for_backward({f});
    const int64_t B = f.size(0), T = f.size(1), C = f.size(2);
    torch::Tensor out = torch::empty({B, T, 22, 3}, f.options());
    AT_DISPATCH_FLOATING_TYPES(f.scalar_type(), "recover_joints_fused", [&] {
      for (int64_t b = 0; b < B; ++b) recover_motion(f.data_ptr<scalar_t>() + b * T * C, T, C, out.data_ptr<scalar_t>() + b * T * 66);
    });
    return out;
  }

  static tensor_list backward(AutogradContext* ctx, tensor_list grads) {
    const torch::Tensor f = ctx->get_saved_variables()[0];
    if (!grads[0].defined()) return {torch::Tensor()};
    const torch::Tensor G = grads[0].to(f.scalar_type()).contiguous();
    const int64_t B = f.size(0), T = f.size(1), C = f.size(2);
    torch::Tensor gf = torch::empty_like(f);
    AT_DISPATCH_FLOATING_TYPES(f.scalar_type(), "recover_joints_fused_backward", [&] {
      for (int64_t b = 0; b < B; ++b)
        recover_motion_backward(f.data_ptr<scalar_t>() + b * T * C, G.data_ptr<scalar_t>() + b * T * 66, T, C,
                                gf.data_ptr<scalar_t>() + b * T * C);
    });
    return {gf};
  }
};

}  // namespace

torch::Tensor recover_joints_fused(const torch::Tensor& features) { return Recover::apply(features); }

}  // namespace maskctl::features::detail
