#include "maskctl/control/body_prior.hpp"

#include <functional>
#include <memory>

#include "body_prior_fused.hpp"
#include "maskctl/control/rigid_bones.hpp"
#include "maskctl/goals/physical.hpp"
#include "maskctl/skeleton/smpl22.hpp"

namespace maskctl::control {

namespace {

torch::Tensor hinge_mean_max(const torch::Tensor& excess, torch::Tensor* largest = nullptr) {
  torch::Tensor v = torch::relu(excess).reshape({excess.size(0), -1});
  torch::Tensor worst = v.amax(1);
  if (largest) *largest = worst.detach();  // the largest excess, for reports: no second pass over it
  return v.mean(1) + worst;
}

torch::Tensor median_over_frames(const torch::Tensor& len) {
  return std::get<0>(len.median(1, true)).clamp_min(1e-4);  // [B, 1, 21]
}

torch::Tensor accelerations(const torch::Tensor& j) {
  const int64_t T = j.size(1);
  torch::Tensor a = j.narrow(1, 2, T - 2) - 2 * j.narrow(1, 1, T - 2) + j.narrow(1, 0, T - 2);
  return torch::sqrt((a * a).sum(-1) + 1e-12);  // [B, T-2, 22]
}

// `t` [B, T, ...] cut or extended to n entries along dim 1, the last one repeated: a reference
// motion comes in whole tokens (4 frames), so it may be up to 3 frames shorter than the request.
torch::Tensor to_frames(const torch::Tensor& t, int64_t n) {
  if (t.size(1) >= n) return t.narrow(1, 0, n);
  auto sizes = t.sizes().vec();
  sizes[1] = n - t.size(1);
  return torch::cat({t, t.narrow(1, t.size(1) - 1, 1).expand(sizes)}, 1);
}

// The ankles and feet, the joints the ground and skating priors hold.
torch::Tensor foot_joints() {
  return torch::tensor(std::vector<int64_t>{smpl22::kLeftAnkle, smpl22::kRightAnkle, smpl22::kLeftFoot, smpl22::kRightFoot});
}

ObjectiveValue trivially_met(const torch::Tensor& j) {
  ObjectiveValue v;
  v.loss = torch::zeros({j.size(0)});
  v.error = v.worst = v.loss.detach();
  v.met = torch::ones({j.size(0)}, torch::kBool);
  return v;
}

// The largest relative change of any bone from its median over frames: len [B, T, 21] -> [B].
torch::Tensor length_change_of(const torch::Tensor& len) {
  return (len / median_over_frames(len) - 1).abs().reshape({len.size(0), -1}).amax(1);
}

}  // namespace

torch::Tensor bone_length_change(const torch::Tensor& joints) {
  torch::NoGradGuard ng;
  return length_change_of(bone_lengths(joints));
}

JointObjective bone_length_prior(double tolerance, const torch::Tensor& reference, BodyPriorBackend backend) {
  struct Start {
    torch::Tensor median;   // [B, 1, 21]
    torch::Tensor allowed;  // [B, T, 21]
  };
  auto start = std::make_shared<Start>();
  JointObjective o;
  o.name = "body: bone lengths";
  o.regulariser = true;
  o.body = true;
  o.repairs_body = true;
  // A bone may change as much as the start changed it near the same frame (+-kWindow frames, for
  // timing that shifts a little), not everywhere: the decoder's wobble at one frame (often the
  // last) would otherwise license a bent bone on every frame, which the skeleton fit then cannot
  // follow (bench/results/hsi.md: the fit residual is what the benchmark judges).
  constexpr int64_t kWindow = 2;
  auto hold_to = [start, tolerance](const torch::Tensor& j) {
    torch::Tensor len = bone_lengths(j.detach());
    start->median = median_over_frames(len);
    torch::Tensor change = (len / start->median - 1).abs().transpose(1, 2);  // [B, 21, T]
    torch::Tensor near = torch::max_pool1d(change, {2 * kWindow + 1}, {1}, {kWindow});
    start->allowed = near.transpose(1, 2).clamp_min(tolerance).contiguous();
  };
  if (reference.defined()) hold_to(reference);
  else o.begin = hold_to;
  o.evaluate = [start, tolerance, backend](const torch::Tensor& j) {
    const bool begun = start->median.defined() && start->median.size(0) == j.size(0);
    ObjectiveValue v;
    if (backend == BodyPriorBackend::kFused && j.device().is_cpu()) {
      torch::Tensor ref = start->median, allowed;
      if (begun) {
        allowed = to_frames(start->allowed, j.size(1));
      } else {
        torch::NoGradGuard ng;
        ref = median_over_frames(bone_lengths(j.detach()));
        allowed = torch::full({j.size(0), j.size(1), smpl22::kJoints - 1}, tolerance, j.options());
      }
      const detail::FusedPrior f = detail::bone_hinge_fused(j, ref, allowed);
      v.loss = f.loss;
      v.error = v.worst = f.extra;
      v.met = f.largest <= 0.005;
      return v;
    }
    torch::Tensor len = bone_lengths(j);
    torch::Tensor ref = begun ? start->median : median_over_frames(len.detach());
    torch::Tensor allowed = begun ? to_frames(start->allowed, j.size(1)) : torch::full({1}, tolerance);
    const torch::Tensor excess = (len / ref - 1).abs() - allowed;
    v.loss = hinge_mean_max(excess);
    torch::NoGradGuard ng;  // what is reported and compared reuses the lengths and excess computed above
    v.error = length_change_of(len.detach());
    v.worst = v.error;
    v.met = excess.detach().reshape({j.size(0), -1}).amax(1) <= 0.005;  // half the benchmark's 1% slack
    return v;
  };
  return o;
}

JointObjective ground_prior(const torch::Tensor& reference, double slack) {
  const torch::Tensor feet = foot_joints();
  auto lowest = [feet](const torch::Tensor& j) { return std::get<0>(j.index_select(2, feet).select(-1, 1).min(2)); };  // [B, T]
  const torch::Tensor bound = lowest(reference.detach()) + slack;
  JointObjective o;
  o.name = "body: feet on the ground";
  o.regulariser = true;
  o.body = true;
  o.evaluate = [lowest, bound](const torch::Tensor& j) {
    torch::Tensor rise = lowest(j) - to_frames(bound, j.size(1));
    ObjectiveValue v;
    v.loss = hinge_mean_max(rise, &v.error);
    torch::NoGradGuard ng;
    v.worst = v.error;
    v.met = v.error <= 1e-4;
    return v;
  };
  return o;
}

JointObjective foot_height_prior(const torch::Tensor& reference, double band) {
  const torch::Tensor feet = foot_joints();
  const torch::Tensor heights = reference.detach().index_select(2, feet).select(-1, 1);
  JointObjective o;
  o.name = "body: feet at their heights";
  o.regulariser = true;
  o.body = true;
  o.evaluate = [feet, heights, band](const torch::Tensor& j) {
    const torch::Tensor excess = (j.index_select(2, feet).select(-1, 1) - to_frames(heights, j.size(1))).abs() - band;
    ObjectiveValue v;
    v.loss = hinge_mean_max(excess, &v.error);
    torch::NoGradGuard ng;
    v.worst = v.error;
    v.met = v.error <= 0;
    return v;
  };
  return o;
}

namespace {

// A prior held to the reference motion: `excess` [B, ...] > 0 where the motion goes beyond what
// the reference allows. Loss: mean + max of the excess, / loss_divisor; error: the largest excess;
// met within 1 mm (or 1 mm/s).
ObjectiveValue excess_beyond_reference(const torch::Tensor& excess, double loss_divisor) {
  ObjectiveValue v;
  v.loss = hinge_mean_max(excess, &v.error) / loss_divisor;
  torch::NoGradGuard ng;
  v.worst = v.error;
  v.met = v.error <= 1e-3;
  return v;
}

// The same from a fused kernel's loss and largest excess.
ObjectiveValue fused_excess_beyond_reference(const detail::FusedPrior& f) {
  ObjectiveValue v;
  v.loss = f.loss;
  v.error = v.worst = f.largest;
  v.met = v.error <= 1e-3;
  return v;
}

}  // namespace

JointObjective skating_prior(const torch::Tensor& reference, BodyPriorBackend backend) {
  namespace ph = goals::physical;
  const torch::Tensor feet = foot_joints();
  auto violation = [feet](const torch::Tensor& j) {
    torch::Tensor p = j.index_select(2, feet);
    return ph::foot_skating_violation(p, p.select(-1, 1), ph::kSkateSpeed, ph::kContactHeight);  // [B, T-1, 4]
  };
  const torch::Tensor allowed = reference.defined() ? torch::relu(violation(reference.detach())) : torch::Tensor();
  JointObjective o;
  o.name = "body: feet that do not skate";
  o.regulariser = true;
  o.body = true;
  o.evaluate = [violation, allowed, backend](const torch::Tensor& j) {
    if (j.size(1) < 2) return trivially_met(j);
    if (backend == BodyPriorBackend::kFused && j.device().is_cpu())
      return fused_excess_beyond_reference(
          detail::skating_hinge_fused(j, allowed.defined() ? to_frames(allowed, j.size(1) - 1) : torch::Tensor(), ph::kSkateSpeed,
                                      ph::kContactHeight, kMotionFps, kMotionFps));
    return excess_beyond_reference(allowed.defined() ? violation(j) - to_frames(allowed, j.size(1) - 1) : violation(j), kMotionFps);
  };
  return o;
}

JointObjective self_collision_prior(const torch::Tensor& reference, double slack) {
  namespace ph = goals::physical;
  // Per frame and capsule pair, the reference's own depth (a hand resting on a hip) is allowed.
  const torch::Tensor allowed = torch::relu(ph::self_penetration(reference.detach())) + slack;
  JointObjective o;
  o.name = "body: no self-collision";
  o.regulariser = true;
  o.body = true;
  o.evaluate = [allowed](const torch::Tensor& j) {
    return excess_beyond_reference(ph::self_penetration(j) - to_frames(allowed, j.size(1)), 1.0);
  };
  return o;
}

namespace {

torch::Tensor distance_to_rigid(const torch::Tensor& joints, const torch::Tensor& rigid) {
  const torch::Tensor d = joints - rigid;
  return torch::sqrt((d * d).sum(-1) + 1e-12);
}

// JointObjective::evaluate for a prior that has evaluate_rigid: the view built from the joints.
std::function<ObjectiveValue(const torch::Tensor&)> on_own_rigid_view(
    std::function<ObjectiveValue(const torch::Tensor&, const torch::Tensor&)> evaluate_rigid) {
  return [evaluate_rigid = std::move(evaluate_rigid)](const torch::Tensor& j) { return evaluate_rigid(j, rigid_view(j)); };
}

}  // namespace

torch::Tensor rigid_body_residual(const torch::Tensor& joints) {
  return distance_to_rigid(joints, rigid_view(joints));
}

JointObjective rigidity_prior(const torch::Tensor& reference, double slack, BodyPriorBackend backend) {
  const torch::Tensor allowed = std::get<0>(rigid_body_residual(reference.detach()).max(1, true)) + slack;  // [B, 1, 22]
  JointObjective o;
  o.name = "body: rigidity";
  o.regulariser = true;
  o.body = true;
  o.repairs_body = true;
  o.evaluate_rigid = [allowed, backend](const torch::Tensor& j, const torch::Tensor& rigid) {
    if (backend == BodyPriorBackend::kFused && j.device().is_cpu()) return fused_excess_beyond_reference(detail::rigidity_hinge_fused(j, rigid, allowed));
    return excess_beyond_reference(distance_to_rigid(j, rigid) - allowed, 1.0);
  };
  o.evaluate = on_own_rigid_view(o.evaluate_rigid);
  return o;
}

JointObjective acceleration_prior(double limit, BodyPriorBackend backend) {
  JointObjective o;
  o.name = "body: acceleration";
  o.regulariser = true;
  o.body = true;
  o.repairs_body = true;
  o.judges_plausibility = true;
  o.evaluate_rigid = [limit, backend](const torch::Tensor& j, const torch::Tensor& rigid) {
    if (j.size(1) < 3) return trivially_met(j);
    if (backend == BodyPriorBackend::kFused && j.device().is_cpu()) {
      const detail::FusedPrior f = detail::acceleration_hinge_fused(rigid, limit);
      ObjectiveValue v;
      v.loss = f.loss;
      v.error = v.worst = f.extra;
      v.met = v.error <= limit + 1e-4;
      return v;
    }
    torch::Tensor mag = accelerations(rigid);
    ObjectiveValue v;
    v.loss = hinge_mean_max(mag - limit);
    torch::NoGradGuard ng;
    v.error = mag.reshape({j.size(0), -1}).amax(1);
    v.worst = v.error;
    v.met = v.error <= limit + 1e-4;
    return v;
  };
  o.evaluate = on_own_rigid_view(o.evaluate_rigid);
  return o;
}

JointObjective pelvis_vertical_speed_prior(double limit) {
  JointObjective o;
  o.name = "body: pelvis vertical speed";
  o.regulariser = true;
  o.body = true;
  o.repairs_body = true;
  o.judges_plausibility = true;
  o.evaluate = [limit](const torch::Tensor& j) {
    if (j.size(1) < 2) return trivially_met(j);
    const torch::Tensor y = j.select(2, smpl22::kPelvis).select(-1, 1);  // [B, T]
    const torch::Tensor speed = (y.slice(1, 1) - y.slice(1, 0, -1)).abs();
    ObjectiveValue v;
    v.loss = hinge_mean_max(speed - limit);
    torch::NoGradGuard ng;
    v.error = speed.amax(1);
    v.worst = v.error;
    v.met = v.error <= limit + 1e-4;
    return v;
  };
  return o;
}

}  // namespace maskctl::control
