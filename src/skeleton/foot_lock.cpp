#include "maskctl/skeleton/foot_lock.hpp"

#include <algorithm>
#include <cmath>

#include "maskctl/core/error.hpp"
#include "maskctl/core/gaussian_filter.hpp"
#include "maskctl/skeleton/joint_position.hpp"
#include "maskctl/skeleton/smpl22.hpp"

namespace maskctl {
namespace sj = smpl22;

namespace {

struct Leg {
  int toe, ankle, knee, hip;
};

// The knee of a two-bone leg from `hip` to `ankle` with bones as long as hip-to-`knee0` and
// `knee0`-to-`ankle0`, bent toward the side `knee0` bends to. Where the ankle is out of reach the
// leg points straight at it; where the old leg was straight (no bend direction) the knee keeps its
// half-offset place.
Eigen::Vector3d two_bone_knee(const Eigen::Vector3d& hip, const Eigen::Vector3d& knee0, const Eigen::Vector3d& ankle0,
                              const Eigen::Vector3d& ankle) {
  const double l1 = (knee0 - hip).norm(), l2 = (ankle0 - knee0).norm();
  const Eigen::Vector3d to = ankle - hip;
  const double d = to.norm();
  Eigen::Vector3d half = knee0 + 0.5 * (ankle - ankle0);  // not const: returned by move
  if (d < 1e-6 || l1 < 1e-6 || l2 < 1e-6) return half;
  const Eigen::Vector3d u = to / d;
  Eigen::Vector3d v = (knee0 - hip) - (knee0 - hip).dot(u) * u;
  if (v.norm() < 1e-6 * l1) return half;
  v.normalize();
  const double dc = std::clamp(d, std::abs(l1 - l2), l1 + l2);
  const double a = (l1 * l1 - l2 * l2 + dc * dc) / (2 * dc);
  return hip + a * u + std::sqrt(std::max(0.0, l1 * l1 - a * a)) * v;
}

}  // namespace

std::string FootLockOptions::Validate() const {
  if (!(contact_height > 0 && std::isfinite(contact_height))) return "foot lock: contact height must be a positive number of metres";
  if (!(contact_speed > 0 && std::isfinite(contact_speed))) return "foot lock: contact speed must be a positive number of m/s";
  if (min_frames < 1 || min_frames > 1000) return "foot lock: min frames must be in 1..1000";
  if (!(max_shift > 0 && std::isfinite(max_shift))) return "foot lock: max shift must be a positive number of metres";
  if (ramp_frames < 0 || ramp_frames > 1000) return "foot lock: ramp frames must be in 0..1000";
  if (!(weight >= 1 && std::isfinite(weight))) return "foot lock: weight must be >= 1";
  if (!(smoothing >= 0 && smoothing <= 100)) return "foot lock: smoothing must be in 0..100 frames";
  return "";
}

FootLockResult lock_feet(const JointPositions& joints, const FootLockOptions& o, const std::vector<float>& weights) {
  if (auto why = o.Validate(); !why.empty()) throw Error(why);
  if (joints.joints != sj::kJoints) throw Error("foot lock: 22 joints expected, got " + std::to_string(joints.joints));
  const int T = joints.frames;
  if (!weights.empty() && weights.size() != size_t(T) * sj::kJoints) throw Error("foot lock: weights must hold frames x 22 values");
  FootLockResult r;
  r.targets = joints;
  r.weights = weights.empty() ? std::vector<float>(size_t(T) * sj::kJoints, 1.f) : weights;
  if (!o.enabled || T < 2) return r;
  const float fps = joints.fps > 0 ? joints.fps : kMotionFps;
  auto w = [&](int t, int j) -> float& { return r.weights[size_t(t) * sj::kJoints + size_t(j)]; };
  for (const Leg leg : {Leg{sj::kLeftFoot, sj::kLeftAnkle, sj::kLeftKnee, sj::kLeftHip}, Leg{sj::kRightFoot, sj::kRightAnkle, sj::kRightKnee, sj::kRightHip}}) {
    std::vector<uint8_t> contact(static_cast<size_t>(T), 0);
    for (int t = 0; t < T; ++t) {
      const int a = std::max(0, t - 1), b = std::min(T - 1, t + 1);
      const double speed = std::hypot(joints.at(b, leg.toe)[0] - joints.at(a, leg.toe)[0], joints.at(b, leg.toe)[2] - joints.at(a, leg.toe)[2]) *
                           fps / double(b - a);
      const bool pinned = w(t, leg.toe) > 1 || w(t, leg.ankle) > 1 || w(t, leg.knee) > 1;
      contact[size_t(t)] = !pinned && joints.at(t, leg.toe)[1] < o.contact_height && speed < o.contact_speed;
    }
    // Each contact of min_frames or more holds the foot at its mean horizontal position; one
    // that slides further than max_shift from it is left alone (no lock can be small there).
    struct Contact {
      int begin, end;  // [begin, end)
      double x, z;
    };
    auto toe = [&](int t, int c) { return double(joints.at(t, leg.toe)[c]); };
    std::vector<Contact> held;
    for (int t = 0; t < T;) {
      if (!contact[size_t(t)]) {
        ++t;
        continue;
      }
      int e = t;
      while (e < T && contact[size_t(e)]) ++e;
      double x = 0, z = 0, worst = 0;
      for (int u = t; u < e; ++u) x += toe(u, 0), z += toe(u, 2);
      x /= double(e - t), z /= double(e - t);
      for (int u = t; u < e; ++u) worst = std::max(worst, std::hypot(toe(u, 0) - x, toe(u, 2) - z));
      if (e - t >= o.min_frames && worst <= o.max_shift) {
        held.push_back({t, e, x, z});
        r.contacts += 1;
        r.locked_frames += e - t;
        r.max_shift_m = std::max(r.max_shift_m, worst);
      }
      t = e;
    }
    // The offset: anchor - foot inside a contact; between contacts it passes from one's exit
    // offset to the next one's entry offset along a smoothstep (zero slope at both ends, so the
    // foot leaves and enters at its own speed), through zero when they are more than
    // 2 ramp_frames apart.
    std::vector<double> dx(static_cast<size_t>(T), 0.0), dz(static_cast<size_t>(T), 0.0);
    std::vector<uint8_t> lock(static_cast<size_t>(T), 0);
    auto ease = [](double f) { return f * f * (3 - 2 * f); };
    // From a contact's edge frame outward (step +1 after it, -1 before it): the edge's offset
    // eased to zero over ramp_frames.
    auto fade = [&](int edge, int step, double ox, double oz) {
      for (int k = 1; k <= o.ramp_frames; ++k) {
        const int t = edge + step * k;
        if (t < 0 || t >= T) return;
        const double f = 1 - ease(double(k) / double(o.ramp_frames + 1));
        dx[size_t(t)] = f * ox, dz[size_t(t)] = f * oz;
      }
    };
    for (size_t i = 0; i < held.size(); ++i) {
      const Contact& h = held[i];
      for (int t = h.begin; t < h.end; ++t) dx[size_t(t)] = h.x - toe(t, 0), dz[size_t(t)] = h.z - toe(t, 2), lock[size_t(t)] = 1;
      const double ex = h.x - toe(h.end - 1, 0), ez = h.z - toe(h.end - 1, 2);
      const int next = i + 1 < held.size() ? held[i + 1].begin : T + 2 * o.ramp_frames + 2;
      const int gap = next - h.end;  // frames strictly between
      if (gap <= 2 * o.ramp_frames) {
        const Contact& n = held[i + 1];
        const double nx = n.x - toe(n.begin, 0), nz = n.z - toe(n.begin, 2);
        for (int t = h.end; t < next; ++t) {
          const double f = ease(double(t - h.end + 1) / double(gap + 1));
          dx[size_t(t)] = (1 - f) * ex + f * nx, dz[size_t(t)] = (1 - f) * ez + f * nz;
        }
      } else {
        fade(h.end - 1, +1, ex, ez);
      }
      const int prev = i > 0 ? held[i - 1].end : -2 * o.ramp_frames - 2;
      if (h.begin - prev > 2 * o.ramp_frames) fade(h.begin, -1, h.x - toe(h.begin, 0), h.z - toe(h.begin, 2));
    }
    // A contact stops the foot in one frame (its velocity jumps from the network's to zero); a
    // Gaussian over the offset spreads that stop over a few frames, so the lock adds no
    // acceleration spike of its own (the plausibility rule reads the largest one).
    const int radius = int(std::ceil(3 * o.smoothing));
    dx = gaussian_filter(dx, o.smoothing, radius, 0.0), dz = gaussian_filter(dz, o.smoothing, radius, 0.0);
    for (int t = 0; t < T; ++t) {
      if (dx[size_t(t)] == 0 && dz[size_t(t)] == 0) continue;
      // The IK knee is solved below from the moved ankle; only the half-shift knee moves here.
      const double knee_share = o.knee == KneeEdit::kHalfShift ? 0.5 : 0.0;
      for (const auto& [j, share] : {std::pair{leg.toe, 1.0}, std::pair{leg.ankle, 1.0}, std::pair{leg.knee, knee_share}}) {
        float* p = r.targets.at(t, j);
        p[0] = float(p[0] + share * dx[size_t(t)]);
        p[2] = float(p[2] + share * dz[size_t(t)]);
      }
      if (o.knee == KneeEdit::kTwoBoneIk) {
        const Eigen::Vector3d k = two_bone_knee(joint_position(joints, t, leg.hip), joint_position(joints, t, leg.knee),
                                                joint_position(joints, t, leg.ankle), joint_position(r.targets, t, leg.ankle));
        for (int c = 0; c < 3; ++c) r.targets.at(t, leg.knee)[c] = float(k[c]);
      }
      if (lock[size_t(t)]) w(t, leg.toe) *= o.weight, w(t, leg.ankle) *= o.weight;
    }
  }
  return r;
}

}  // namespace maskctl
