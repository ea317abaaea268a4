#include "body_prior_fused.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "maskctl/core/error.hpp"
#include "maskctl/skeleton/smpl22.hpp"

namespace maskctl::control::detail {

// A named namespace: in the unity build this file shares a translation unit with
// rigid_bones_fused.cpp, whose anonymous namespace has names of its own (kJ, kEps).
namespace prior_kernels {

using torch::autograd::AutogradContext;
using torch::autograd::variable_list;

constexpr int kJ = smpl22::kJoints;
constexpr double kEps = 1e-12;  // the reference's epsilon under each square root
constexpr int kFeet[4] = {smpl22::kLeftAnkle, smpl22::kRightAnkle, smpl22::kLeftFoot, smpl22::kRightFoot};

// mean + max of relu(e) over one sample's entries (hinge_mean_max in body_prior.cpp) and where
// the max is. The reference's amax shares its gradient among ties; a tie at a positive excess
// does not happen on real motions, so the first one takes it here.
struct Hinge {
  double loss = 0, largest = 0;
  size_t at = 0;
};

template <class S>
Hinge hinge_of(const std::vector<S>& e) {
  Hinge h;
  double sum = 0;
  for (size_t i = 0; i < e.size(); ++i) {
    const double v = e[i] > 0 ? double(e[i]) : 0.0;
    sum += v;
    if (v > h.largest) h.largest = v, h.at = i;
  }
  h.loss = e.empty() ? 0.0 : sum / double(e.size()) + h.largest;
  return h;
}

// d(g * loss) / d(e[i]): relu's gradient is 0 where e <= 0, so an all-met sample passes nothing on.
template <class S>
void hinge_weights(const std::vector<S>& e, const Hinge& h, double g, std::vector<S>& w) {
  w.resize(e.size());
  const double mean = e.empty() ? 0.0 : g / double(e.size());
  for (size_t i = 0; i < e.size(); ++i) w[i] = e[i] > 0 ? S(mean + (i == h.at ? g : 0.0)) : S(0);
}

// A per-sample tensor [B or 1, ...]: the offset of sample b's row of `per` values.
int64_t row(const torch::Tensor& t, int64_t b, int64_t per) { return t.size(0) == 1 ? 0 : b * per; }

variable_list outputs(const torch::Tensor& like, int64_t B) {
  return {torch::empty({B}, like.options()), torch::empty({B}, like.options()), torch::empty({B}, like.options())};
}

// ---- accelerations of the rigid view ----
template <class S>
void acceleration_excess(const S* r, int64_t T, double limit, std::vector<S>& e, double* largest_acc) {
  e.resize(size_t((T - 2) * kJ));
  double top = 0;
  for (int64_t t = 0; t + 2 < T; ++t)
    for (int k = 0; k < kJ; ++k) {
      const S *p0 = r + (t * kJ + k) * 3, *p1 = p0 + 3 * kJ, *p2 = p1 + 3 * kJ;
      S s = 0;
      for (int c = 0; c < 3; ++c) {
        const S a = p2[c] - 2 * p1[c] + p0[c];
        s += a * a;
      }
      const S m = std::sqrt(s + S(kEps));
      top = std::max(top, double(m));
      e[size_t(t * kJ + k)] = m - S(limit);
    }
  if (largest_acc) *largest_acc = top;
}

struct AccelerationHinge : torch::autograd::Function<AccelerationHinge> {
  static variable_list forward(AutogradContext* ctx, const torch::Tensor& rigid, double limit) {
    const torch::Tensor r = rigid.contiguous();
    const int64_t B = r.size(0), T = r.size(1);
    variable_list out = outputs(r, B);
    AT_DISPATCH_FLOATING_TYPES(r.scalar_type(), "acceleration_hinge_fused", [&] {
      std::vector<scalar_t> e;
      for (int64_t b = 0; b < B; ++b) {
        double top = 0;
        acceleration_excess(r.data_ptr<scalar_t>() + b * T * kJ * 3, T, limit, e, &top);
        const Hinge h = hinge_of(e);
        out[0].data_ptr<scalar_t>()[b] = scalar_t(h.loss), out[1].data_ptr<scalar_t>()[b] = scalar_t(h.largest);
        out[2].data_ptr<scalar_t>()[b] = scalar_t(top);
      }
    });
    ctx->save_for_backward({r});
    ctx->saved_data["limit"] = limit;
    ctx->mark_non_differentiable({out[1], out[2]});
    return out;
  }

  static variable_list backward(AutogradContext* ctx, variable_list grads) {
    const torch::Tensor r = ctx->get_saved_variables()[0];
    const double limit = ctx->saved_data["limit"].toDouble();
    if (!grads[0].defined()) return {torch::Tensor(), torch::Tensor()};
    const torch::Tensor g = grads[0].to(torch::kDouble).contiguous();
    torch::Tensor gr = torch::zeros_like(r);
    const int64_t B = r.size(0), T = r.size(1);
    AT_DISPATCH_FLOATING_TYPES(r.scalar_type(), "acceleration_hinge_fused_backward", [&] {
      std::vector<scalar_t> e, w;
      for (int64_t b = 0; b < B; ++b) {
        const scalar_t* rb = r.data_ptr<scalar_t>() + b * T * kJ * 3;
        scalar_t* gb = gr.data_ptr<scalar_t>() + b * T * kJ * 3;
        acceleration_excess(rb, T, limit, e, nullptr);
        hinge_weights(e, hinge_of(e), g.data_ptr<double>()[b], w);
        for (int64_t t = 0; t + 2 < T; ++t)
          for (int k = 0; k < kJ; ++k) {
            const scalar_t wi = w[size_t(t * kJ + k)];
            if (wi == 0) continue;
            const scalar_t *p0 = rb + (t * kJ + k) * 3, *p1 = p0 + 3 * kJ, *p2 = p1 + 3 * kJ;
            scalar_t a[3], s = 0;
            for (int c = 0; c < 3; ++c) a[c] = p2[c] - 2 * p1[c] + p0[c], s += a[c] * a[c];
            const scalar_t m = std::sqrt(s + scalar_t(kEps));
            scalar_t *g0 = gb + (t * kJ + k) * 3, *g1 = g0 + 3 * kJ, *g2 = g1 + 3 * kJ;
            for (int c = 0; c < 3; ++c) {
              const scalar_t d = wi * a[c] / m;
              g0[c] += d, g1[c] -= 2 * d, g2[c] += d;
            }
          }
      }
    });
    return {gr, torch::Tensor()};
  }
};

// ---- distance of each joint to the rigid view ----
template <class S>
void rigidity_excess(const S* j, const S* r, const S* allowed, int64_t T, std::vector<S>& e) {
  e.resize(size_t(T * kJ));
  for (int64_t t = 0; t < T; ++t)
    for (int k = 0; k < kJ; ++k) {
      const S *a = j + (t * kJ + k) * 3, *b = r + (t * kJ + k) * 3;
      S s = 0;
      for (int c = 0; c < 3; ++c) s += (a[c] - b[c]) * (a[c] - b[c]);
      e[size_t(t * kJ + k)] = std::sqrt(s + S(kEps)) - allowed[k];
    }
}

struct RigidityHinge : torch::autograd::Function<RigidityHinge> {
  static variable_list forward(AutogradContext* ctx, const torch::Tensor& joints, const torch::Tensor& rigid, const torch::Tensor& allowed) {
    const torch::Tensor j = joints.contiguous(), r = rigid.to(j.scalar_type()).contiguous(), al = allowed.to(j.scalar_type()).contiguous();
    const int64_t B = j.size(0), T = j.size(1);
    variable_list out = outputs(j, B);
    AT_DISPATCH_FLOATING_TYPES(j.scalar_type(), "rigidity_hinge_fused", [&] {
      std::vector<scalar_t> e;
      for (int64_t b = 0; b < B; ++b) {
        rigidity_excess(j.data_ptr<scalar_t>() + b * T * kJ * 3, r.data_ptr<scalar_t>() + b * T * kJ * 3, al.data_ptr<scalar_t>() + row(al, b, kJ), T, e);
        const Hinge h = hinge_of(e);
        out[0].data_ptr<scalar_t>()[b] = scalar_t(h.loss), out[1].data_ptr<scalar_t>()[b] = scalar_t(h.largest);
      }
    });
    out[2] = out[1];
    ctx->save_for_backward({j, r, al});
    ctx->mark_non_differentiable({out[1], out[2]});
    return out;
  }

  static variable_list backward(AutogradContext* ctx, variable_list grads) {
    const auto saved = ctx->get_saved_variables();
    const torch::Tensor &j = saved[0], &r = saved[1], &al = saved[2];
    if (!grads[0].defined()) return {torch::Tensor(), torch::Tensor(), torch::Tensor()};
    const torch::Tensor g = grads[0].to(torch::kDouble).contiguous();
    torch::Tensor gj = torch::zeros_like(j), gr = torch::zeros_like(r);
    const int64_t B = j.size(0), T = j.size(1);
    AT_DISPATCH_FLOATING_TYPES(j.scalar_type(), "rigidity_hinge_fused_backward", [&] {
      std::vector<scalar_t> e, w;
      for (int64_t b = 0; b < B; ++b) {
        const scalar_t *jb = j.data_ptr<scalar_t>() + b * T * kJ * 3, *rb = r.data_ptr<scalar_t>() + b * T * kJ * 3;
        rigidity_excess(jb, rb, al.data_ptr<scalar_t>() + row(al, b, kJ), T, e);
        hinge_weights(e, hinge_of(e), g.data_ptr<double>()[b], w);
        scalar_t *gjb = gj.data_ptr<scalar_t>() + b * T * kJ * 3, *grb = gr.data_ptr<scalar_t>() + b * T * kJ * 3;
        for (int64_t i = 0; i < T * kJ; ++i) {
          if (w[size_t(i)] == 0) continue;
          scalar_t d[3], s = 0;
          for (int c = 0; c < 3; ++c) d[c] = jb[3 * i + c] - rb[3 * i + c], s += d[c] * d[c];
          const scalar_t f = w[size_t(i)] / std::sqrt(s + scalar_t(kEps));
          for (int c = 0; c < 3; ++c) gjb[3 * i + c] += f * d[c], grb[3 * i + c] -= f * d[c];
        }
      }
    });
    return {gj, gr, torch::Tensor()};
  }
};

// ---- foot skating ----
struct SkatingConstants {
  double max_speed, contact, fps;
};

// One step of one foot: the violation min(too_fast, too_low) and its parts, as
// goals::physical::foot_skating_violation computes them.
template <class S>
struct SkateStep {
  S dx, dz, horizontal, fast, low;
};

template <class S>
SkateStep<S> skate_step(const S* p0, const S* p1, const SkatingConstants& k) {
  SkateStep<S> s;
  s.dx = p1[0] - p0[0], s.dz = p1[2] - p0[2];
  s.horizontal = std::sqrt(s.dx * s.dx + s.dz * s.dz + S(kEps));
  s.fast = s.horizontal * S(k.fps) - S(k.max_speed);
  s.low = (S(k.contact) - std::max(p1[1], p0[1])) * S(k.fps);
  return s;
}

template <class S>
void skating_excess(const S* j, const S* allowed, int64_t T, const SkatingConstants& k, std::vector<S>& e) {
  e.resize(size_t((T - 1) * 4));
  for (int64_t t = 0; t + 1 < T; ++t)
    for (int f = 0; f < 4; ++f) {
      const SkateStep<S> s = skate_step(j + (t * kJ + kFeet[f]) * 3, j + ((t + 1) * kJ + kFeet[f]) * 3, k);
      e[size_t(t * 4 + f)] = std::min(s.fast, s.low) - (allowed ? allowed[t * 4 + f] : S(0));
    }
}

struct SkatingHinge : torch::autograd::Function<SkatingHinge> {
  static variable_list forward(AutogradContext* ctx, const torch::Tensor& joints, const torch::Tensor& allowed, double max_speed,
                               double contact, double fps, double divisor) {
    const torch::Tensor j = joints.contiguous(), al = allowed.to(j.scalar_type()).contiguous();
    const int64_t B = j.size(0), T = j.size(1);
    const SkatingConstants k{max_speed, contact, fps};
    variable_list out = outputs(j, B);
    AT_DISPATCH_FLOATING_TYPES(j.scalar_type(), "skating_hinge_fused", [&] {
      std::vector<scalar_t> e;
      for (int64_t b = 0; b < B; ++b) {
        skating_excess(j.data_ptr<scalar_t>() + b * T * kJ * 3, al.numel() ? al.data_ptr<scalar_t>() + row(al, b, (T - 1) * 4) : nullptr, T, k, e);
        const Hinge h = hinge_of(e);
        out[0].data_ptr<scalar_t>()[b] = scalar_t(h.loss / divisor), out[1].data_ptr<scalar_t>()[b] = scalar_t(h.largest);
      }
    });
    out[2] = out[1];
    ctx->save_for_backward({j, al});
    ctx->saved_data["max_speed"] = max_speed, ctx->saved_data["contact"] = contact, ctx->saved_data["fps"] = fps;
    ctx->saved_data["divisor"] = divisor;
    ctx->mark_non_differentiable({out[1], out[2]});
    return out;
  }

  static variable_list backward(AutogradContext* ctx, variable_list grads) {
    const auto saved = ctx->get_saved_variables();
    const torch::Tensor &j = saved[0], &al = saved[1];
    const variable_list none(6);
    if (!grads[0].defined()) return none;
    const SkatingConstants k{ctx->saved_data["max_speed"].toDouble(), ctx->saved_data["contact"].toDouble(), ctx->saved_data["fps"].toDouble()};
    const double divisor = ctx->saved_data["divisor"].toDouble();
    const torch::Tensor g = grads[0].to(torch::kDouble).contiguous();
    torch::Tensor gj = torch::zeros_like(j);
    const int64_t B = j.size(0), T = j.size(1);
    AT_DISPATCH_FLOATING_TYPES(j.scalar_type(), "skating_hinge_fused_backward", [&] {
      std::vector<scalar_t> e, w;
      for (int64_t b = 0; b < B; ++b) {
        const scalar_t* jb = j.data_ptr<scalar_t>() + b * T * kJ * 3;
        skating_excess(jb, al.numel() ? al.data_ptr<scalar_t>() + row(al, b, (T - 1) * 4) : nullptr, T, k, e);
        hinge_weights(e, hinge_of(e), g.data_ptr<double>()[b] / divisor, w);
        scalar_t* gb = gj.data_ptr<scalar_t>() + b * T * kJ * 3;
        for (int64_t t = 0; t + 1 < T; ++t)
          for (int f = 0; f < 4; ++f) {
            const scalar_t wi = w[size_t(t * 4 + f)];
            if (wi == 0) continue;
            const int64_t i0 = (t * kJ + kFeet[f]) * 3, i1 = ((t + 1) * kJ + kFeet[f]) * 3;
            const SkateStep<scalar_t> s = skate_step(jb + i0, jb + i1, k);
            // torch::minimum and torch::maximum split a tie's gradient in halves.
            const scalar_t to_fast = s.fast < s.low ? 1 : s.fast > s.low ? 0 : scalar_t(0.5);
            const scalar_t gf = wi * to_fast * scalar_t(k.fps) / s.horizontal;
            gb[i1] += gf * s.dx, gb[i0] -= gf * s.dx, gb[i1 + 2] += gf * s.dz, gb[i0 + 2] -= gf * s.dz;
            const scalar_t gl = -wi * (1 - to_fast) * scalar_t(k.fps);
            const scalar_t h1 = jb[i1 + 1], h0 = jb[i0 + 1];
            const scalar_t to_1 = h1 > h0 ? 1 : h1 < h0 ? 0 : scalar_t(0.5);
            gb[i1 + 1] += gl * to_1, gb[i0 + 1] += gl * (1 - to_1);
          }
      }
    });
    variable_list g_out = none;
    g_out[0] = gj;
    return g_out;
  }
};

// ---- bone lengths ----
template <class S>
void bone_lengths_of(const S* j, int64_t T, std::vector<S>& len) {
  len.resize(size_t(T * (kJ - 1)));
  for (int64_t t = 0; t < T; ++t)
    for (int k = 1; k < kJ; ++k) {
      const S *a = j + (t * kJ + k) * 3, *p = j + (t * kJ + smpl22::kParents[size_t(k)]) * 3;
      S s = 0;
      for (int c = 0; c < 3; ++c) s += (a[c] - p[c]) * (a[c] - p[c]);
      len[size_t(t * (kJ - 1) + k - 1)] = std::sqrt(s + S(kEps));
    }
}

template <class S>
void bone_excess(const std::vector<S>& len, const S* ref, const S* allowed, int64_t T, std::vector<S>& e) {
  e.resize(len.size());
  for (int64_t t = 0; t < T; ++t)
    for (int k = 0; k < kJ - 1; ++k) {
      const size_t i = size_t(t * (kJ - 1) + k);
      e[i] = std::abs(len[i] / ref[k] - 1) - allowed[i];
    }
}

// The largest |len / median - 1|, the median each bone's lower one over frames (torch::median's),
// at least 1e-4 m (median_over_frames in body_prior.cpp).
template <class S>
double largest_change(const std::vector<S>& len, int64_t T) {
  double top = 0;
  std::vector<S> column(static_cast<size_t>(T));
  for (int k = 0; k < kJ - 1; ++k) {
    for (int64_t t = 0; t < T; ++t) column[size_t(t)] = len[size_t(t * (kJ - 1) + k)];
    auto mid = column.begin() + (T - 1) / 2;
    std::nth_element(column.begin(), mid, column.end());
    const S median = std::max(*mid, S(1e-4));
    for (int64_t t = 0; t < T; ++t) top = std::max(top, double(std::abs(len[size_t(t * (kJ - 1) + k)] / median - 1)));
  }
  return top;
}

struct BoneHinge : torch::autograd::Function<BoneHinge> {
  static variable_list forward(AutogradContext* ctx, const torch::Tensor& joints, const torch::Tensor& reference, const torch::Tensor& allowed) {
    const torch::Tensor j = joints.contiguous(), ref = reference.to(j.scalar_type()).contiguous(), al = allowed.to(j.scalar_type()).contiguous();
    const int64_t B = j.size(0), T = j.size(1);
    variable_list out = outputs(j, B);
    AT_DISPATCH_FLOATING_TYPES(j.scalar_type(), "bone_hinge_fused", [&] {
      std::vector<scalar_t> len, e;
      for (int64_t b = 0; b < B; ++b) {
        bone_lengths_of(j.data_ptr<scalar_t>() + b * T * kJ * 3, T, len);
        bone_excess(len, ref.data_ptr<scalar_t>() + row(ref, b, kJ - 1), al.data_ptr<scalar_t>() + row(al, b, T * (kJ - 1)), T, e);
        const Hinge h = hinge_of(e);
        out[0].data_ptr<scalar_t>()[b] = scalar_t(h.loss), out[1].data_ptr<scalar_t>()[b] = scalar_t(h.largest);
        out[2].data_ptr<scalar_t>()[b] = scalar_t(largest_change(len, T));
      }
    });
    ctx->save_for_backward({j, ref, al});
    ctx->mark_non_differentiable({out[1], out[2]});
    return out;
  }

  static variable_list backward(AutogradContext* ctx, variable_list grads) {
    const auto saved = ctx->get_saved_variables();
    const torch::Tensor &j = saved[0], &ref = saved[1], &al = saved[2];
    if (!grads[0].defined()) return {torch::Tensor(), torch::Tensor(), torch::Tensor()};
    const torch::Tensor g = grads[0].to(torch::kDouble).contiguous();
    torch::Tensor gj = torch::zeros_like(j);
    const int64_t B = j.size(0), T = j.size(1);
    AT_DISPATCH_FLOATING_TYPES(j.scalar_type(), "bone_hinge_fused_backward", [&] {
      std::vector<scalar_t> len, e, w;
      for (int64_t b = 0; b < B; ++b) {
        const scalar_t *jb = j.data_ptr<scalar_t>() + b * T * kJ * 3, *rb = ref.data_ptr<scalar_t>() + row(ref, b, kJ - 1);
        bone_lengths_of(jb, T, len);
        bone_excess(len, rb, al.data_ptr<scalar_t>() + row(al, b, T * (kJ - 1)), T, e);
        hinge_weights(e, hinge_of(e), g.data_ptr<double>()[b], w);
        scalar_t* gb = gj.data_ptr<scalar_t>() + b * T * kJ * 3;
        for (int64_t t = 0; t < T; ++t)
          for (int k = 1; k < kJ; ++k) {
            const size_t i = size_t(t * (kJ - 1) + k - 1);
            if (w[i] == 0) continue;
            const scalar_t ratio = len[i] / rb[k - 1] - 1;
            const scalar_t sign = ratio > 0 ? 1 : ratio < 0 ? -1 : 0;  // abs's gradient, 0 at 0 as torch's
            const scalar_t f = w[i] * sign / rb[k - 1] / len[i];
            const int64_t a = (t * kJ + k) * 3, p = (t * kJ + smpl22::kParents[size_t(k)]) * 3;
            for (int c = 0; c < 3; ++c) {
              const scalar_t d = f * (jb[a + c] - jb[p + c]);
              gb[a + c] += d, gb[p + c] -= d;
            }
          }
      }
    });
    return {gj, torch::Tensor(), torch::Tensor()};
  }
};

FusedPrior fused_of(const variable_list& v) { return {v[0], v[1], v[2]}; }

}  // namespace prior_kernels

namespace pk = prior_kernels;

FusedPrior acceleration_hinge_fused(const torch::Tensor& rigid, double limit) {
  if (!(rigid.dim() == 4 && rigid.size(2) == pk::kJ && rigid.size(3) == 3 && rigid.size(1) >= 3)) throw Error("acceleration_hinge_fused: [B, T >= 3, 22, 3] expected");
  return pk::fused_of(pk::AccelerationHinge::apply(rigid, limit));
}

FusedPrior rigidity_hinge_fused(const torch::Tensor& joints, const torch::Tensor& rigid, const torch::Tensor& allowed) {
  if (!(joints.dim() == 4 && joints.size(2) == pk::kJ && joints.sizes() == rigid.sizes())) throw Error("rigidity_hinge_fused: joints and rigid [B, T, 22, 3] expected");
  if (!(allowed.numel() == pk::kJ || allowed.numel() == joints.size(0) * pk::kJ)) throw Error("rigidity_hinge_fused: allowed [B or 1, 1, 22] expected");
  return pk::fused_of(pk::RigidityHinge::apply(joints, rigid, allowed.detach()));
}

FusedPrior skating_hinge_fused(const torch::Tensor& joints, const torch::Tensor& allowed, double max_speed, double contact_height,
                               double fps, double divisor) {
  if (!(joints.dim() == 4 && joints.size(2) == pk::kJ && joints.size(1) >= 2)) throw Error("skating_hinge_fused: [B, T >= 2, 22, 3] expected");
  const int64_t per = (joints.size(1) - 1) * 4;
  const torch::Tensor al = allowed.defined() ? allowed.detach() : torch::empty({0}, joints.options());
  if (!(al.numel() == 0 || al.numel() == per || al.numel() == joints.size(0) * per)) throw Error("skating_hinge_fused: allowed [B or 1, T - 1, 4] expected");
  return pk::fused_of(pk::SkatingHinge::apply(joints, al, max_speed, contact_height, fps, divisor));
}

FusedPrior bone_hinge_fused(const torch::Tensor& joints, const torch::Tensor& reference, const torch::Tensor& allowed) {
  if (!(joints.dim() == 4 && joints.size(2) == pk::kJ)) throw Error("bone_hinge_fused: [B, T, 22, 3] expected");
  const int64_t B = joints.size(0), per = joints.size(1) * (pk::kJ - 1);
  if (!(reference.numel() == pk::kJ - 1 || reference.numel() == B * (pk::kJ - 1))) throw Error("bone_hinge_fused: reference [B or 1, 1, 21] expected");
  if (!(allowed.numel() == per || allowed.numel() == B * per)) throw Error("bone_hinge_fused: allowed [B or 1, T, 21] expected");
  return pk::fused_of(pk::BoneHinge::apply(joints, reference.detach(), allowed.detach()));
}

}  // namespace maskctl::control::detail
