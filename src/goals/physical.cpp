#include "maskctl/goals/physical.hpp"

#include "maskctl/core/error.hpp"
#include "maskctl/skeleton/self_collision.hpp"
#include "physical_fused.hpp"

namespace maskctl::goals::physical {

namespace {

torch::Tensor dot3(const torch::Tensor& a, const torch::Tensor& b) { return (a * b).sum(-1); }

torch::Tensor length3(const torch::Tensor& v) { return torch::sqrt(dot3(v, v) + 1e-12); }

}  // namespace

torch::Tensor segment_distance(const torch::Tensor& p1, const torch::Tensor& q1, const torch::Tensor& p2, const torch::Tensor& q2) {
  // Bones have length, so the degenerate branches of skeleton::segment_distance are guarded by
  // clamping the denominators instead; parallel segments fall back to s = 0 as there.
  const torch::Tensor d1 = q1 - p1, d2 = q2 - p2, r = p1 - p2;
  const torch::Tensor a = dot3(d1, d1).clamp_min(1e-12), e = dot3(d2, d2).clamp_min(1e-12), f = dot3(d2, r), c = dot3(d1, r), b = dot3(d1, d2);
  const torch::Tensor denom = a * e - b * b;
  torch::Tensor s = torch::where(denom > 1e-12, ((b * f - c * e) / denom.clamp_min(1e-12)).clamp(0, 1), torch::zeros_like(denom));
  const torch::Tensor t0 = (b * s + f) / e;
  s = torch::where(t0 < 0, (-c / a).clamp(0, 1), torch::where(t0 > 1, ((b - c) / a).clamp(0, 1), s));
  const torch::Tensor t = t0.clamp(0, 1);
  return length3((p1 + s.unsqueeze(-1) * d1) - (p2 + t.unsqueeze(-1) * d2));
}

const CapsulePairs& capsule_pairs() {
  static const CapsulePairs pairs = [] {
    const auto& caps = skeleton::self_collision_capsules();
    CapsulePairs p;
    for (const auto& [i, k] : skeleton::self_collision_pairs()) {
      const auto &ca = caps[size_t(i)], &cb = caps[size_t(k)];
      p.a0.push_back(ca.from), p.a1.push_back(ca.to), p.b0.push_back(cb.from), p.b1.push_back(cb.to);
      p.radius.push_back(ca.radius + cb.radius);
    }
    return p;
  }();
  return pairs;
}

torch::Tensor self_penetration(const torch::Tensor& joints, double margin, SelfPenetrationBackend backend) {
  if (joints.dim() != 4 || joints.size(2) != 22 || joints.size(3) != 3) throw Error("self penetration: joints [B, F, 22, 3] expected");
  if (backend == SelfPenetrationBackend::kFused && joints.device().is_cpu()) return detail::self_penetration_fused(joints, margin);
  // The pairs' joint indices and radii as tensors, built once: this runs at every optimiser step.
  struct Pairs {
    torch::Tensor a0, a1, b0, b1, radius;
  };
  static const Pairs pairs = [] {
    const CapsulePairs& p = capsule_pairs();
    return Pairs{torch::tensor(p.a0), torch::tensor(p.a1), torch::tensor(p.b0), torch::tensor(p.b1),
                 torch::tensor(std::vector<float>(p.radius.begin(), p.radius.end()))};
  }();
  auto pick = [&](const torch::Tensor& idx) { return joints.index_select(2, idx); };
  return (pairs.radius + margin) - segment_distance(pick(pairs.a0), pick(pairs.a1), pick(pairs.b0), pick(pairs.b1));
}

torch::Tensor consecutive_steps(const std::vector<int>& frames) {
  std::vector<uint8_t> m;
  for (size_t i = 0; i + 1 < frames.size(); ++i) m.push_back(frames[i + 1] == frames[i] + 1);
  return torch::tensor(std::vector<int64_t>(m.begin(), m.end())).to(torch::kBool);
}

torch::Tensor foot_skating_violation(const torch::Tensor& points, const torch::Tensor& height, double max_speed, double contact_height,
                                     double fps) {
  const int64_t F = points.size(1);
  torch::Tensor step = points.narrow(1, 1, F - 1) - points.narrow(1, 0, F - 1);
  torch::Tensor horizontal = torch::stack({step.select(-1, 0), step.select(-1, 2)}, -1);
  torch::Tensor too_fast = length3(horizontal) * fps - max_speed;
  // A step is fine when the foot is slow enough OR off the floor: the violation of an "or" is the
  // smaller of the two, so the optimiser may also lift a low swinging foot. The height shortfall
  // (m) counts per frame, x fps, like a speed.
  torch::Tensor too_low = (contact_height - torch::maximum(height.narrow(1, 1, F - 1), height.narrow(1, 0, F - 1))) * fps;
  return torch::minimum(too_fast, too_low);
}

torch::Tensor speed_violation(const torch::Tensor& points, double max_speed, double fps) {
  const int64_t F = points.size(1);
  return length3(points.narrow(1, 1, F - 1) - points.narrow(1, 0, F - 1)) * fps - max_speed;
}

torch::Tensor acceleration_violation(const torch::Tensor& points, double max_acceleration, double fps) {
  const int64_t F = points.size(1);
  torch::Tensor a = points.narrow(1, 2, F - 2) - 2 * points.narrow(1, 1, F - 2) + points.narrow(1, 0, F - 2);
  return length3(a) * fps * fps - max_acceleration;
}

}  // namespace maskctl::goals::physical
