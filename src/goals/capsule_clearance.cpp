#include "maskctl/goals/capsule_clearance.hpp"

#include <ATen/Parallel.h>

#include <atomic>
#include <cmath>
#include <tuple>
#include <vector>

#include "maskctl/goals/objectives.hpp"
#include "maskctl/goals/scene_fields.hpp"

namespace maskctl::goals {

namespace {

using torch::autograd::AutogradContext;
using torch::autograd::variable_list;

// The capsule samples: bone ends a, b, the place t along the bone and the capsule's radius.
struct CapsuleSamples {
  std::vector<int64_t> a, b;
  std::vector<float> t, radius;
};

const CapsuleSamples& capsule_samples() {
  static const CapsuleSamples s = [] {
    // Bones with radii (m): legs, torso, arms, head. Five samples per bone.
    static const std::vector<std::tuple<int, int, float>> bones = {
        {0, 1, 0.09f}, {0, 2, 0.09f}, {1, 4, 0.08f}, {2, 5, 0.08f}, {4, 7, 0.06f}, {5, 8, 0.06f}, {7, 10, 0.04f},
        {8, 11, 0.04f}, {0, 3, 0.13f}, {3, 6, 0.13f}, {6, 9, 0.13f}, {9, 12, 0.06f}, {12, 15, 0.09f}, {9, 13, 0.06f},
        {9, 14, 0.06f}, {13, 16, 0.05f}, {14, 17, 0.05f}, {16, 18, 0.045f}, {17, 19, 0.045f}, {18, 20, 0.04f}, {19, 21, 0.04f}};
    CapsuleSamples c;
    for (const auto& [i, j, rad] : bones)
      for (float t : {0.f, 0.25f, 0.5f, 0.75f, 1.f}) c.a.push_back(i), c.b.push_back(j), c.t.push_back(t), c.radius.push_back(rad);
    return c;
  }();
  return s;
}

// Forward computes values and the field's gradient at every sample in one pass over frames (the
// escape of scene_fields.cpp applied in place); backward scatters the scaled gradient to the two
// ends of each sample's bone, (1 - t) and t. Frames are independent: both passes split over them.
struct CapsuleClearanceFn : torch::autograd::Function<CapsuleClearanceFn> {
  static torch::Tensor forward(AutogradContext* ctx, const torch::Tensor& joints, const scene::SignedDistanceGrid* grid, int64_t* outside) {
    const torch::Tensor j = joints.contiguous();
    const CapsuleSamples& S = capsule_samples();
    const int64_t B = j.size(0), F = j.size(1), N = int64_t(S.t.size()), frames = B * F;
    torch::Tensor out = torch::empty({B, F, N}, j.options());
    torch::Tensor field_grad = torch::empty({frames, N, 3});  // float, as the grid's
    std::atomic<int64_t> off{0};
    AT_DISPATCH_FLOATING_TYPES(j.scalar_type(), "capsule_clearance", [&] {
      const scalar_t* jp = j.data_ptr<scalar_t>();
      scalar_t* op = out.data_ptr<scalar_t>();
      float* gp = field_grad.data_ptr<float>();
      at::parallel_for(0, frames, 16, [&](int64_t begin, int64_t end) {
        std::vector<float> pts(static_cast<size_t>(3 * N)), val(static_cast<size_t>(N));
        for (int64_t bf = begin; bf < end; ++bf) {
          const scalar_t* f = jp + bf * 66;
          for (int64_t i = 0; i < N; ++i)
            for (int c = 0; c < 3; ++c) {
              const scalar_t pa = f[3 * S.a[size_t(i)] + c], pb = f[3 * S.b[size_t(i)] + c];
              pts[size_t(3 * i + c)] = float(pa + (pb - pa) * scalar_t(S.t[size_t(i)]));
            }
          float* g = gp + bf * N * 3;
          off += grid->lookup_many(pts.data(), N, val.data(), g);
          const float ax = float(f[0]), az = float(f[2]);
          for (int64_t i = 0; i < N; ++i) {
            float* gi = g + 3 * i;
            float tx = ax - pts[size_t(3 * i)], tz = az - pts[size_t(3 * i + 2)];
            const float len = std::sqrt(tx * tx + tz * tz), scale = std::max(len, 1e-6f);
            tx /= scale, tz /= scale;
            if (val[size_t(i)] < 0 && gi[0] * tx + gi[2] * tz < 0 && len > kEscapeMinReach) gi[0] = tx, gi[1] = 0, gi[2] = tz;
            op[bf * N + i] = scalar_t(val[size_t(i)]) - scalar_t(S.radius[size_t(i)]);
          }
        }
      });
    });
    if (outside) *outside = off;
    ctx->save_for_backward({field_grad});
    ctx->saved_data["shape"] = j.sizes().vec();
    return out;
  }

  static variable_list backward(AutogradContext* ctx, variable_list grads) {
    const torch::Tensor field_grad = ctx->get_saved_variables()[0];
    const torch::Tensor up = grads[0].contiguous();
    const CapsuleSamples& S = capsule_samples();
    const int64_t N = int64_t(S.t.size()), frames = field_grad.size(0);
    torch::Tensor dj = torch::zeros(ctx->saved_data["shape"].toIntVector(), up.options());
    AT_DISPATCH_FLOATING_TYPES(up.scalar_type(), "capsule_clearance_backward", [&] {
      const scalar_t* u = up.data_ptr<scalar_t>();
      const float* g = field_grad.data_ptr<float>();
      scalar_t* d = dj.data_ptr<scalar_t>();
      at::parallel_for(0, frames, 16, [&](int64_t begin, int64_t end) {
        for (int64_t bf = begin; bf < end; ++bf)
          for (int64_t i = 0; i < N; ++i) {
            const float w = float(u[bf * N + i]);
            const scalar_t t = scalar_t(S.t[size_t(i)]);
            scalar_t *da = d + bf * 66 + 3 * S.a[size_t(i)], *db = d + bf * 66 + 3 * S.b[size_t(i)];
            for (int c = 0; c < 3; ++c) {
              const scalar_t gc = scalar_t(g[(bf * N + i) * 3 + c] * w);
              da[c] += gc - gc * t;
              db[c] += gc * t;
            }
          }
      });
    });
    return {dj, torch::Tensor(), torch::Tensor()};
  }
};

}  // namespace

std::pair<torch::Tensor, torch::Tensor> capsule_points(const torch::Tensor& joints) {
  const CapsuleSamples& S = capsule_samples();
  torch::Tensor ia = torch::tensor(S.a), ib = torch::tensor(S.b), tt = torch::tensor(S.t).view({1, 1, -1, 1});
  torch::Tensor pa = joints.index_select(2, ia), pb = joints.index_select(2, ib);
  return {pa + (pb - pa) * tt, torch::tensor(S.radius)};
}

torch::Tensor capsule_clearance(const scene::SignedDistanceGrid& grid, const torch::Tensor& joints, int64_t* outside_count,
                                CapsuleClearanceBackend backend) {
  if (backend == CapsuleClearanceBackend::kFused) return CapsuleClearanceFn::apply(joints, &grid, outside_count);
  auto [points, radius] = capsule_points(joints);
  return sdf_lookup_escaping_toward(grid, points, joints.narrow(2, 0, 1), outside_count) - radius;
}

}  // namespace maskctl::goals
