#include "physical_fused.hpp"

#include <algorithm>
#include <cmath>

namespace maskctl::goals::physical::detail {

namespace {

using torch::autograd::AutogradContext;
using torch::autograd::tensor_list;

constexpr double kEps = 1e-12;  // the reference's clamps and the epsilon under its square root

template <class S>
S dot(const S* a, const S* b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

// Closest points of [p1, q1] and [p2, q2] at p1 + s (q1 - p1) and p2 + t (q2 - p2), with the
// reference's branches (segment_distance in physical.cpp): its clamped denominators, and s = 0
// for parallel segments.
template <class S>
void closest_parameters(const S* p1, const S* q1, const S* p2, const S* q2, S& s, S& t) {
  S d1[3], d2[3], r[3];
  for (int c = 0; c < 3; ++c) d1[c] = q1[c] - p1[c], d2[c] = q2[c] - p2[c], r[c] = p1[c] - p2[c];
  const S a = std::max(dot(d1, d1), S(kEps)), e = std::max(dot(d2, d2), S(kEps)), f = dot(d2, r), cc = dot(d1, r), b = dot(d1, d2);
  const S denom = a * e - b * b;
  s = denom > S(kEps) ? std::clamp((b * f - cc * e) / std::max(denom, S(kEps)), S(0), S(1)) : S(0);
  const S t0 = (b * s + f) / e;
  if (t0 < 0) s = std::clamp(-cc / a, S(0), S(1));
  else if (t0 > 1) s = std::clamp((b - cc) / a, S(0), S(1));
  t = std::clamp(t0, S(0), S(1));
}

// Per frame and pair: the vector between the closest points and its length.
template <class S>
S closest_gap(const S* f, int64_t a0, int64_t a1, int64_t b0, int64_t b1, S& s, S& t, S* gap) {
  const S *p1 = f + 3 * a0, *q1 = f + 3 * a1, *p2 = f + 3 * b0, *q2 = f + 3 * b1;
  closest_parameters(p1, q1, p2, q2, s, t);
  for (int c = 0; c < 3; ++c) gap[c] = (p1[c] + s * (q1[c] - p1[c])) - (p2[c] + t * (q2[c] - p2[c]));
  return std::sqrt(dot(gap, gap) + S(kEps));
}

struct SelfPenetration : torch::autograd::Function<SelfPenetration> {
  static torch::Tensor forward(AutogradContext* ctx, const torch::Tensor& joints, double margin) {
    const torch::Tensor j = joints.contiguous();
    ctx->save_for_backward({j});
    const CapsulePairs& P = capsule_pairs();
    const int64_t B = j.size(0), F = j.size(1), N = int64_t(P.radius.size());
    torch::Tensor out = torch::empty({B, F, N}, j.options());
    AT_DISPATCH_FLOATING_TYPES(j.scalar_type(), "self_penetration_fused", [&] {
      const scalar_t* jp = j.data_ptr<scalar_t>();
      scalar_t* op = out.data_ptr<scalar_t>();
      for (int64_t bf = 0; bf < B * F; ++bf)
        for (int64_t i = 0; i < N; ++i) {
          scalar_t s, t, gap[3];
          const scalar_t d = closest_gap(jp + bf * 66, P.a0[size_t(i)], P.a1[size_t(i)], P.b0[size_t(i)], P.b1[size_t(i)], s, t, gap);
          op[bf * N + i] = scalar_t(P.radius[size_t(i)] + margin) - d;
        }
    });
    return out;
  }

  // The distance is a minimum over (s, t): where the minimiser is interior its derivatives in s
  // and t vanish, and where it sits on a bound the bound does not move, so the gradient is that of
  // |gap| at fixed s and t: -n (1 - s), -n s, +n (1 - t), +n t at p1, q1, p2, q2 (n = gap / |gap|).
  static tensor_list backward(AutogradContext* ctx, tensor_list grads) {
    const torch::Tensor j = ctx->get_saved_variables()[0];
    if (!grads[0].defined()) return {torch::Tensor(), torch::Tensor()};
    const torch::Tensor g = grads[0].to(j.scalar_type()).contiguous();
    const CapsulePairs& P = capsule_pairs();
    const int64_t B = j.size(0), F = j.size(1), N = int64_t(P.radius.size());
    torch::Tensor gj = torch::zeros_like(j);
    AT_DISPATCH_FLOATING_TYPES(j.scalar_type(), "self_penetration_fused_backward", [&] {
      const scalar_t *jp = j.data_ptr<scalar_t>(), *gp = g.data_ptr<scalar_t>();
      scalar_t* gjp = gj.data_ptr<scalar_t>();
      for (int64_t bf = 0; bf < B * F; ++bf)
        for (int64_t i = 0; i < N; ++i) {
          const scalar_t go = gp[bf * N + i];
          if (go == 0) continue;
          scalar_t s, t, gap[3];
          const scalar_t d = closest_gap(jp + bf * 66, P.a0[size_t(i)], P.a1[size_t(i)], P.b0[size_t(i)], P.b1[size_t(i)], s, t, gap);
          scalar_t* G = gjp + bf * 66;
          for (int c = 0; c < 3; ++c) {
            const scalar_t n = -go * gap[c] / d;  // d(out)/d(gap) = -gap / |gap|
            G[3 * P.a0[size_t(i)] + c] += n * (1 - s);
            G[3 * P.a1[size_t(i)] + c] += n * s;
            G[3 * P.b0[size_t(i)] + c] -= n * (1 - t);
            G[3 * P.b1[size_t(i)] + c] -= n * t;
          }
        }
    });
    return {gj, torch::Tensor()};
  }
};

}  // namespace

torch::Tensor self_penetration_fused(const torch::Tensor& joints, double margin) { return SelfPenetration::apply(joints, margin); }

}  // namespace maskctl::goals::physical::detail
