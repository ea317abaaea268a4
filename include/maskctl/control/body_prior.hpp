#pragma once
// Body priors for controlled generation: losses that keep a goal from being met by deforming the
// skeleton. Each is a regulariser objective (it adds its loss and is reported, but does not decide
// whether the goals are met) and most hold the motion to the unconstrained one of the same prompt
// and seed: the base model's own bone-length wobble is allowed, nothing beyond it. Accelerations
// are held to the data's bound instead, the one `eval hsi` judges by.
#include "maskctl/control/objective.hpp"
#include "maskctl/features/bone_lengths.hpp"
#include "maskctl/goals/physical_limits.hpp"

namespace maskctl::control {

using features::bone_lengths;

// Which implementation computes a prior's loss. kFused: the whole loss, from the joints to the mean
// + max of its hinge, as one autograd node with a plain C++ forward and backward
// (control/body_prior_fused.cpp); the default, since controlled generation runs the priors at every
// decoder pass, and as libtorch graphs the bone-length, acceleration, skating and rigidity priors
// were 15-25 small ops each way, 0.22-0.27 ms a pass apiece. kLibtorch: those graphs, the
// reference the fused kernels are held to (tests/test_body_prior.cpp, BodyPriorFused.*).
enum class BodyPriorBackend { kFused, kLibtorch };

// Largest relative change of any bone from its own (lower) median over frames, per sample [B]
// (0.05 = 5%); eval::max_bone_length_change is the same on plain data.
torch::Tensor bone_length_change(const torch::Tensor& joints);

// Every bone keeps within max(tolerance, the change it had at the start within 2 frames of the
// same frame) of its starting median length; the excess pays mean + max. Error: bone_length_change of the current joints.
// `reference` [B, T, 22, 3] (optional): hold to that motion instead of the starting one (the
// unconstrained motion of the same prompt and seed, what the benchmark judges plausibility by).
JointObjective bone_length_prior(double tolerance = 0.02, const torch::Tensor& reference = {},
                                 BodyPriorBackend backend = BodyPriorBackend::kFused);

// Joint accelerations |j[t+1] - 2 j[t] + j[t-1]| (m/frame^2 at 20 fps) above `limit` pay mean +
// max of the excess; met within 1e-4 of it. They are taken on the joints re-boned to their median
// lengths (control/rigid_bones.hpp), the body the skeleton fit writes: on the raw joints a
// stretching forearm hid its wrist's swing, and the fit then added up to 0.04 m/frame^2 to it.
// The bound is the data's alone, not the unconstrained motion's where that is higher, since the
// benchmark judges by it (val, bench/results/hsi_acceleration_val.md). Error: the largest.
// Its output is judged on the fitted joints too (JointObjective::judges_plausibility).
JointObjective acceleration_prior(double limit, BodyPriorBackend backend = BodyPriorBackend::kFused);

// The pelvis's vertical speed |y[t+1] - y[t]| (m/frame) above `limit` pays mean + max of the
// excess; met within 1e-4 of it; error: the largest. A goal that wants the head low (HSI-2) was
// met by a half-metre squat-and-rise within 8 frames, which kept every joint's acceleration under
// the data's bound; the benchmark rejects it by this speed (evaluation/hsi_benchmark.hpp), so the
// optimiser is held to the same bound and its report calls such a body implausible. The pelvis is
// the root of the re-boned view, so raw and rigid agree.
JointObjective pelvis_vertical_speed_prior(double limit);

// The lowest foot joint (ankles, toes) of each frame stays within `slack` metres of the
// reference motion's (the unconstrained one) or lower: a goal that can be met by lifting the feet
// (foot_skating: slow the foot or lift it) does not make the body hover. Error: the largest rise
// above that, m. Heights are y (a flat floor).
JointObjective ground_prior(const torch::Tensor& reference, double slack = 0.01);

// Every foot joint (ankles, toes) of every frame stays within `band` metres of its height in the
// reference motion, up or down. Where the joints themselves move against a skating prior (the
// joint refinement of ControlledGenerator), it keeps the feet from rising above the contact height
// to stop counting as planted instead of stopping their slide. Loss and error in metres (the
// largest excess); met at no excess.
JointObjective foot_height_prior(const torch::Tensor& reference, double band = 0.005);

// Feet do not skate more than in the reference motion (the unconstrained one): per step and foot
// (ankles and feet), goals::physical::foot_skating_violation (a point below kContactHeight sliding
// faster than kSkateSpeed; > 0 skates) may not exceed the reference's at the same step. A goal
// that moves the pelvis (a route, an arrival) is then met by stepping, not by sliding the planted
// foot. Loss in metres per frame (the violation / fps); error: the largest excess, m/s. Heights
// are y (a flat floor). Without a reference every skating step pays (no allowance): a walk slowed
// to a route's pace is out of step with the unconstrained one, so its allowance lands on random
// frames (bench/results/hsi_skating_val.md).
JointObjective skating_prior(const torch::Tensor& reference = {}, BodyPriorBackend backend = BodyPriorBackend::kFused);

// Limbs sink into each other no deeper than in the reference motion (the unconstrained one) at the
// same frame, plus `slack` metres: goals::physical::self_penetration per capsule pair. A goal that
// narrows the body (a corridor, an obstacle past the hands) is then met by tucking the arms in,
// not through the torso. Loss and error in metres (the largest excess).
JointObjective self_collision_prior(const torch::Tensor& reference, double slack = 0.01);

// The raw joints keep as close to a rigid body as the reference motion's (the unconstrained one)
// do: the distance of each joint from the same joints re-boned to their median lengths
// (control/rigid_bones.hpp: directions kept, from the pelvis out) may not exceed the reference's
// largest at that joint, plus `slack` metres. The skeleton fit follows a rigid body, so this is the
// residual `eval hsi` judges bodies by, in a form gradients reach; the bone-length prior holds each
// bone alone, and a chain of bones each within it can still carry a wrist 5 cm away. Loss and error
// in metres (the largest excess).
JointObjective rigidity_prior(const torch::Tensor& reference, double slack = 0.0,
                              BodyPriorBackend backend = BodyPriorBackend::kFused);

// Each joint's distance from its rigid re-boning, [B, T, 22] (metres).
torch::Tensor rigid_body_residual(const torch::Tensor& joints);

// The data's 99.9th percentile of joint acceleration, m/frame^2 (goals/physical_limits.hpp).
inline constexpr double kDataAcceleration999 = goals::physical::kDataAccelerationPerFrame999;

// How far (m) a controlled motion's skeleton-fit residual may exceed the unconstrained motion's of
// the same prompt and seed before its body counts as bent (what `eval hsi` judges, fit_slack).
inline constexpr double kFitResidualSlack = 0.01;

}  // namespace maskctl::control
