#include "maskctl/skeleton/skeleton_fit.hpp"

#include "maskctl/skeleton/joint_position.hpp"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <chrono>
#include <cmath>
#include <tuple>

#include "maskctl/core/parallel_for.hpp"
#include "maskctl/core/error.hpp"

namespace maskctl {
using Eigen::Quaterniond;
using Eigen::Vector3d;
namespace sj = smpl22;

namespace {

// The 17 joints with a rotation, in the order of their parameter blocks (after the root's).
struct RotatingJoints {
  std::array<int, sj::kJoints> slot{};  // joint -> 0..16, or -1
  std::vector<int> joints;
  RotatingJoints() {
    for (int j = 0; j < sj::kJoints; ++j) {
      slot[size_t(j)] = has_rotation(j) ? int(joints.size()) : -1;
      if (has_rotation(j)) joints.push_back(j);
    }
  }
};
const RotatingJoints& rotating() {
  static const RotatingJoints r;
  return r;
}
constexpr int kRotating = 17;
// How far past straight a hinge may bend the wrong way before the prior pushes back (as the
// forward component of the unit bone direction).
constexpr double kHyperextension = 0.1;

// q0 (w,x,y,z) times exp(delta): the rotation the solver sees, an increment on the swing pose.
template <class T> void increment(const double* q0, const T* delta, T* q) {
  T dq[4];
  ceres::AngleAxisToQuaternion(delta, dq);
  const T a[4] = {T(q0[0]), T(q0[1]), T(q0[2]), T(q0[3])};
  ceres::QuaternionProduct(a, dq, q);
}

// The inverse of increment: delta = log(q0^-1 q), the shorter way round, whose increment on q0 is q.
void increment_to(const double* q0, const double* q, double* delta) {
  const double q0inv[4] = {q0[0], -q0[1], -q0[2], -q0[3]};
  double d[4];
  ceres::QuaternionProduct(q0inv, q, d);
  if (d[0] < 0)
    for (double& c : d) c = -c;
  ceres::QuaternionToAngleAxis(d, delta);
}

template <class T> T dot3(const T* a, const double* b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

struct FrameTarget {
  std::array<double, sj::kJoints * 3> xyz;
  std::array<double, sj::kJoints> weight;
  std::array<std::array<double, 4>, kRotating> q0;  // swing pose, w >= 0
};

// A path from the pelvis to the end of one kinematic chain. Its cost sees the root and the
// rotations along the path only, so the normal equations stay sparse (an arm never meets a leg)
// and the automatic derivatives carry 15-24 numbers instead of a whole frame's 54.
struct ChainPath {
  std::vector<int> rotating;   // joints whose rotations the chain's positions depend on, pelvis first
  std::vector<int> positions;  // joints whose position error this chain carries (each joint once)
};
const std::array<ChainPath, 5>& chain_paths() {
  static const std::array<ChainPath, 5> paths = {{
      {{0, 1, 4, 7}, {1, 4, 7, 10}},
      {{0, 2, 5, 8}, {2, 5, 8, 11}},
      {{0, 3, 6, 9, 12}, {3, 6, 9, 12, 15}},
      {{0, 3, 6, 9, 13, 16, 18}, {13, 16, 18, 20}},
      {{0, 3, 6, 9, 14, 17, 19}, {14, 17, 19, 21}},
  }};
  return paths;
}

// Position error of one chain's joints. Parameter blocks: root (3), then the increments of
// `path.rotating` (3 each).
struct ChainCost {
  const FrameTarget* target;
  const BodyProportions* body;
  const ChainPath* path;

  template <class... A> bool operator()(A... args) const {
    using Out = std::tuple_element_t<sizeof...(A) - 1, std::tuple<A...>>;
    using T = std::remove_pointer_t<Out>;
    const T* in[] = {args...};
    return evaluate<T>(in, std::get<sizeof...(A) - 1>(std::forward_as_tuple(args...)));
  }

  template <class T> bool evaluate(const T* const* in, T* r) const {
    const auto& rot = rotating();
    std::array<std::array<T, 4>, sj::kJoints> global;
    std::array<std::array<T, 3>, sj::kJoints> p;
    for (int c = 0; c < 3; ++c) p[0][size_t(c)] = in[0][c];
    // Walk the path: each joint's position from its parent's, then its own global rotation.
    int k = 0;
    for (size_t i = 0; i < path->rotating.size() + 1; ++i) {
      const bool last = i == path->rotating.size();
      const int j = last ? path->positions.back() : path->rotating[i];
      const int par = sj::kParents[size_t(j)];
      if (par >= 0) {
        const Vector3d& o = body->offsets[size_t(j)];
        const T off[3] = {T(o.x()), T(o.y()), T(o.z())};
        T d[3];
        ceres::UnitQuaternionRotatePoint(global[size_t(par)].data(), off, d);
        for (int c = 0; c < 3; ++c) p[size_t(j)][size_t(c)] = p[size_t(par)][size_t(c)] + d[c];
      }
      if (last) break;
      std::array<T, 4> local;
      increment(target->q0[size_t(rot.slot[size_t(j)])].data(), in[1 + i], local.data());
      if (par < 0) global[0] = local;
      else ceres::QuaternionProduct(global[size_t(par)].data(), local.data(), global[size_t(j)].data());
    }
    for (int j : path->positions)
      for (int c = 0; c < 3; ++c) r[k++] = T(target->weight[size_t(j)]) * (p[size_t(j)][size_t(c)] - T(target->xyz[size_t(j * 3 + c)]));
    return true;
  }
};

template <size_t> constexpr int kThree = 3;
template <size_t... I>
ceres::CostFunction* chain_cost(ChainCost* f, std::index_sequence<I...>) {
  return new ceres::AutoDiffCostFunction<ChainCost, ceres::DYNAMIC, 3, kThree<I>...>(f, int(3 * f->path->positions.size()));
}
ceres::CostFunction* chain_cost(ChainCost* f) {
  switch (f->path->rotating.size()) {
    case 4: return chain_cost(f, std::make_index_sequence<4>{});
    case 5: return chain_cost(f, std::make_index_sequence<5>{});
    case 7: return chain_cost(f, std::make_index_sequence<7>{});
    default: throw Error("skeleton fit: unexpected chain length");
  }
}

// ChainCost with its Jacobian written out, what the fit uses by default: automatic
// differentiation carries a 15-24 wide jet through every quaternion product of the chain, which
// was half of the fit's time. Raising joint k's increment by e turns everything below k about
// p_k by the world axis w = G_k Jr(delta_k) e (G_k: k's global rotation, Jr: the right Jacobian
// of SO(3)'s exponential at delta_k), so dp_j / de = -[p_j - p_k]x G_k Jr(delta_k) for each
// ancestor k of j; dp_j / droot = I. Test: SkeletonFit.AnalyticChainJacobiansMatchAutomatic.
class AnalyticChainCost : public ceres::CostFunction {
 public:
  explicit AnalyticChainCost(ChainCost c) : c_(c) {
    set_num_residuals(int(3 * c_.path->positions.size()));
    mutable_parameter_block_sizes()->assign(1 + c_.path->rotating.size(), 3);
  }
  bool Evaluate(double const* const* in, double* r, double** jac) const override {
    const auto& rot = rotating();
    const ChainPath& path = *c_.path;
    const size_t n = path.rotating.size();
    // Along the path: positions p[i] of path.rotating[i] (i < n) and of the last joint (i = n),
    // global rotations G[i] and the right Jacobians of the increments.
    std::array<Vector3d, 8> p;
    std::array<Eigen::Matrix3d, 7> G, GJr;
    p[0] = Vector3d(in[0][0], in[0][1], in[0][2]);
    for (size_t i = 0; i <= n; ++i) {
      const int j = i == n ? path.positions.back() : path.rotating[i];
      if (i > 0) p[i] = p[i - 1] + G[i - 1] * c_.body->offsets[size_t(j)];
      if (i == n) break;
      const double* d = in[1 + i];
      const Vector3d delta(d[0], d[1], d[2]);
      const double* q0 = c_.target->q0[size_t(rot.slot[size_t(j)])].data();
      const double angle = delta.norm();
      const Eigen::Matrix3d local = Quaterniond(q0[0], q0[1], q0[2], q0[3]).toRotationMatrix() *
                                    (angle > 0 ? Eigen::AngleAxisd(angle, delta / angle).toRotationMatrix() : Eigen::Matrix3d::Identity());
      G[i] = i == 0 ? local : Eigen::Matrix3d(G[i - 1] * local);
      GJr[i] = G[i] * right_jacobian(delta);
    }
    // Each residual joint sits at one index of the path: the rotating joints at theirs, the last at n.
    const size_t first = n + 1 - path.positions.size();
    for (size_t m = 0; m < path.positions.size(); ++m) {
      const size_t i = first + m;
      const int j = path.positions[m];
      const double w = c_.target->weight[size_t(j)];
      for (int a = 0; a < 3; ++a) r[3 * m + size_t(a)] = w * (p[i][a] - c_.target->xyz[size_t(j * 3 + a)]);
      if (!jac) continue;
      if (jac[0]) {
        for (int a = 0; a < 3; ++a)
          for (int b = 0; b < 3; ++b) jac[0][(3 * m + size_t(a)) * 3 + size_t(b)] = a == b ? w : 0.0;
      }
      for (size_t k = 0; k < n; ++k) {
        if (!jac[1 + k]) continue;
        Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> J(jac[1 + k] + 9 * m);
        if (k >= i) J.setZero();  // k's rotation moves only what lies below it
        else J = -w * skew(p[i] - p[k]) * GJr[k];
      }
    }
    return true;
  }

 private:
  static Eigen::Matrix3d skew(const Vector3d& v) {
    Eigen::Matrix3d s;
    s << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
    return s;
  }
  // Exp(d + e) = Exp(d) Exp(Jr(d) e) to first order.
  static Eigen::Matrix3d right_jacobian(const Vector3d& d) {
    const double t = d.norm();
    const Eigen::Matrix3d K = skew(d);
    if (t < 1e-6) return Eigen::Matrix3d::Identity() - 0.5 * K + K * K / 6.0;
    return Eigen::Matrix3d::Identity() - (1 - std::cos(t)) / (t * t) * K + (t - std::sin(t)) / (t * t * t) * K * K;
  }
  ChainCost c_;
};

// The pelvis position is the root parameter itself.
struct RootCost {
  const FrameTarget* target;
  template <class T> bool operator()(const T* x, T* r) const {
    for (int c = 0; c < 3; ++c) r[c] = T(target->weight[0]) * (x[c] - T(target->xyz[size_t(c)]));
    return true;
  }
};

// Per joint: twist, the vector part of its local rotation along the bone it turns (zero for a
// swing); for hinges, that the bone's direction in the parent's frame has no sideways (x) part
// and that knees bend back (-z), elbows forward (+z); and smoothness, the rotation's distance to
// `smooth_to` (the mean of its neighbours' in the first pass) as the relative rotation's vector
// part, half the angle and wrap-free.
struct JointCost {
  enum Kind { kNoBone, kTwist, kKnee, kElbow };
  const double* q0;
  Vector3d bone;  // unit direction of the child's offset (kNoBone: unused)
  Kind kind;
  double twist, hinge, smoothness;
  std::array<double, 4> smooth_to;  // (w,x,y,z); smoothness 0 when there is none yet
  // Only the residuals that apply: twist 1, hinge 2, smoothness 3 (dense solves pay for each row).
  int residuals() const { return (kind != kNoBone ? 1 : 0) + (kind == kKnee || kind == kElbow ? 2 : 0) + (smoothness > 0 ? 3 : 0); }
  template <class T> bool operator()(const T* delta, T* r) const {
    T q[4];
    increment(q0, delta, q);
    const T sign = q[0] < T(0) ? T(-1) : T(1);
    if (kind != kNoBone) *r++ = T(twist) * sign * dot3(q + 1, bone.data());
    if (kind == kKnee || kind == kElbow) {
      const T u[3] = {T(bone.x()), T(bone.y()), T(bone.z())};
      T d[3];
      ceres::UnitQuaternionRotatePoint(q, u, d);
      *r++ = T(hinge) * d[0];
      const T wrong = kind == kKnee ? d[2] - T(kHyperextension) : -d[2] - T(kHyperextension);
      *r++ = wrong > T(0) ? T(hinge) * wrong : T(0);
    }
    if (smoothness > 0) {
      const T inv[4] = {q[0], -q[1], -q[2], -q[3]};
      const T to[4] = {T(smooth_to[0]), T(smooth_to[1]), T(smooth_to[2]), T(smooth_to[3])};
      T rel[4];
      ceres::QuaternionProduct(inv, to, rel);
      const T s = rel[0] < T(0) ? T(-2 * smoothness) : T(2 * smoothness);
      for (int c = 0; c < 3; ++c) r[c] = s * rel[c + 1];
    }
    return true;
  }
};

using FrameParameters = std::array<double, 3 + 3 * kRotating>;  // root, then the 17 increments

struct FrameSolve {
  int iterations = 0;
  double cost = 0;  // the objective where the solver stopped
};

// Solves one frame's small dense problem in place. `smooth_to` holds a target rotation per
// rotating joint, or is null (no smoothness).
FrameSolve solve_frame(const FrameTarget& f, const BodyProportions& body, const SkeletonFitOptions& o,
                       const std::array<std::array<double, 4>, kRotating>* smooth_to, FrameParameters& x) {
  const auto& rot = rotating();
  auto block = [&](int joint) { return x.data() + 3 + 3 * rot.slot[size_t(joint)]; };
  ceres::Problem::Options po;
  po.disable_all_safety_checks = true;
  ceres::Problem problem(po);
  problem.AddResidualBlock(new ceres::AutoDiffCostFunction<RootCost, 3, 3>(new RootCost{&f}), nullptr, x.data());
  std::vector<double*> blocks;
  for (const ChainPath& path : chain_paths()) {
    blocks.assign(1, x.data());
    for (int j : path.rotating) blocks.push_back(block(j));
    const ChainCost chain{&f, &body, &path};
    problem.AddResidualBlock(o.derivatives == FitDerivatives::kAnalytic ? new AnalyticChainCost(chain) : chain_cost(new ChainCost(chain)),
                             nullptr, blocks);
  }
  for (int j : rot.joints) {
    const int s = rot.slot[size_t(j)], child = single_child(j);
    const auto kind = child < 0                                              ? JointCost::kNoBone
                      : j == sj::kLeftKnee || j == sj::kRightKnee            ? JointCost::kKnee
                      : j == sj::kLeftElbow || j == sj::kRightElbow          ? JointCost::kElbow
                                                                             : JointCost::kTwist;
    auto* c = new JointCost{f.q0[size_t(s)].data(), child < 0 ? Vector3d::Zero() : Vector3d(body.offsets[size_t(child)].normalized()),
                            kind, o.twist, o.hinge, smooth_to ? o.smoothness : 0.0,
                            smooth_to ? (*smooth_to)[size_t(s)] : std::array<double, 4>{1, 0, 0, 0}};
    if (c->residuals() == 0) {
      delete c;
      continue;
    }
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<JointCost, ceres::DYNAMIC, 3>(c, c->residuals()), nullptr, block(j));
  }
  ceres::Solver::Options so;
  // The chains meet only at the root and the spine, so the normal equations are sparse: Eigen's
  // sparse Cholesky solved the 196-frame fit in 47 ms against 56 dense (2 threads, idle;
  // bench/results/skeleton.md), with the same residuals.
  so.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  so.sparse_linear_algebra_library_type = ceres::EIGEN_SPARSE;
  so.max_num_iterations = o.max_iterations;
  so.num_threads = 1;
  // 1e-5 relative: a tenth of a millimetre on centimetre residuals; tighter only adds iterations.
  so.function_tolerance = 1e-5;
  so.parameter_tolerance = 1e-8;
  so.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  return {int(summary.iterations.size()), summary.final_cost};
}

// The fitted local rotation of rotating joint `s` at a frame.
Quaterniond fitted_rotation(const FrameTarget& f, const FrameParameters& x, int s) {
  double q[4];
  increment(f.q0[size_t(s)].data(), x.data() + 3 + 3 * s, q);
  return Quaterniond(q[0], q[1], q[2], q[3]).normalized();
}

bool finite_motion(const JointPositions& p) {
  for (float v : p.xyz)
    if (!std::isfinite(v)) return false;
  return true;
}

}  // namespace

std::string SkeletonFitOptions::Validate(const JointPositions& joints) const {
  if (joints.joints != sj::kJoints) return "skeleton fit: 22 joints expected, got " + std::to_string(joints.joints);
  if (joints.frames < 1) return "skeleton fit: the motion has no frames";
  if (joints.xyz.size() != size_t(joints.frames) * sj::kJoints * 3) return "skeleton fit: joint array size does not match frames x 22 x 3";
  if (!finite_motion(joints)) return "skeleton fit: the motion holds a non-finite value";
  if (!(smoothness >= 0) || !(twist >= 0) || !(hinge >= 0)) return "skeleton fit: prior weights must be >= 0";
  if (max_iterations < 0) return "skeleton fit: max_iterations must be >= 0";
  if (!(focus_above >= 0) || !std::isfinite(focus_above)) return "skeleton fit: focus_above must be >= 0 metres";
  if (focus_rounds < 0 || focus_rounds > 100) return "skeleton fit: focus_rounds must be in 0..100";
  if (threads < 0) return "skeleton fit: threads must be >= 0 (0: all cores)";
  if (!weights.empty()) {
    if (weights.size() != size_t(joints.frames) * sj::kJoints)
      return "skeleton fit: weights must hold frames x 22 = " + std::to_string(joints.frames * sj::kJoints) + " values, got " +
             std::to_string(weights.size());
    for (float w : weights)
      if (!(w >= 0) || !std::isfinite(w)) return "skeleton fit: weights must be finite and >= 0";
  }
  if (foot_lock.enabled)
    if (auto why = foot_lock.Validate(); !why.empty()) return "skeleton fit: " + why;
  if (bones == BoneLengths::kGiven)
    for (int j = 1; j < sj::kJoints; ++j)
      if (!(body.bone_length(j) > 1e-4) || !std::isfinite(body.bone_length(j)))
        return "skeleton fit: the given skeleton's bone '" + std::string(sj::kNames[size_t(j)]) + "' has no length";
  return "";
}

std::string SkeletonFitJob::Validate() const {
  if (!joints) return "skeleton fit: no motion given";
  return options.Validate(*joints);
}

void residual_between(const JointPositions& a, const JointPositions& b, SkeletonFitResult& into) {
  double sum = 0, worst = -1;
  for (int t = 0; t < a.frames; ++t)
    for (int j = 0; j < a.joints; ++j) {
      const float *x = a.at(t, j), *y = b.at(t, j);
      const double d = std::sqrt(double(x[0] - y[0]) * (x[0] - y[0]) + double(x[1] - y[1]) * (x[1] - y[1]) + double(x[2] - y[2]) * (x[2] - y[2]));
      sum += d;
      if (d > worst) worst = d, into.worst_frame = t, into.worst_joint = j;
    }
  into.mean_residual_m = a.frames > 0 ? sum / (double(a.frames) * a.joints) : 0.0;
  into.max_residual_m = std::max(worst, 0.0);
}

SkeletonFitResult SkeletonFitJob::Run() const {
  if (std::string e = Validate(); !e.empty()) throw Error(e);
  const auto start = std::chrono::steady_clock::now();
  // Foot locking edits the targets; the fit below is what makes a leg reach them.
  const FootLockResult locked = options.foot_lock.enabled ? lock_feet(*joints, options.foot_lock, options.weights) : FootLockResult{};
  const JointPositions& in = options.foot_lock.enabled ? locked.targets : *joints;
  const std::vector<float>& weights = options.foot_lock.enabled ? locked.weights : options.weights;
  const int T = in.frames;
  const BodyProportions body = options.bones == BoneLengths::kGiven ? options.body : estimate_proportions(*joints);  // the network's bones, not the locked targets'
  const BodyPose init = swing_pose(in, body);
  const auto& rot = rotating();

  std::vector<FrameTarget> targets(static_cast<size_t>(T));
  std::vector<FrameParameters> x(static_cast<size_t>(T));
  for (int t = 0; t < T; ++t) {
    FrameTarget& f = targets[size_t(t)];
    for (int j = 0; j < sj::kJoints; ++j) {
      for (int c = 0; c < 3; ++c) f.xyz[size_t(j * 3 + c)] = in.at(t, j)[c];
      f.weight[size_t(j)] = weights.empty() ? 1.0 : weights[size_t(t) * sj::kJoints + size_t(j)];
    }
    for (int s = 0; s < kRotating; ++s) {
      Quaterniond q = init.local[size_t(t)][size_t(rot.joints[size_t(s)])];
      if (q.w() < 0) q.coeffs() *= -1;
      f.q0[size_t(s)] = {q.w(), q.x(), q.y(), q.z()};
    }
    x[size_t(t)].fill(0.0);
    for (int c = 0; c < 3; ++c) x[size_t(t)][size_t(c)] = init.root[size_t(t)][c];
  }

  // Two Jacobi passes over independent frames (small dense problems, both cores): the first fits
  // each frame alone; the second adds smoothness toward the mean of its neighbours' first-pass
  // rotations. Coupling all frames in one sparse problem gave the same answer 10x slower.
  std::vector<int> iterations(static_cast<size_t>(T), 0);
  std::vector<std::array<std::array<double, 4>, kRotating>> smooth_to(static_cast<size_t>(T));
  bool smoothed = false;
  if (options.max_iterations > 0) {
    parallel_for(T, options.threads,
                 [&](int t) { iterations[size_t(t)] = solve_frame(targets[size_t(t)], body, options, nullptr, x[size_t(t)]).iterations; });
    if (options.smoothness > 0 && T > 1) {
      smoothed = true;
      for (int t = 0; t < T; ++t)
        for (int s = 0; s < kRotating; ++s) {
          const int a = std::max(0, t - 1), b = std::min(T - 1, t + 1);
          Quaterniond qa = fitted_rotation(targets[size_t(a)], x[size_t(a)], s), qb = fitted_rotation(targets[size_t(b)], x[size_t(b)], s);
          if (qa.dot(qb) < 0) qb.coeffs() *= -1;
          const Quaterniond m = Quaterniond(qa.coeffs() + qb.coeffs()).normalized();
          smooth_to[size_t(t)][size_t(s)] = {m.w(), m.x(), m.y(), m.z()};
        }
      // Where a frame's first answer turns a joint far from its neighbours' mean (an arm whose
      // chain swung the other way round to reach a stretched bone's target), its second solve
      // also starts from that mean, and the frame keeps whichever start ends at the lower cost.
      // Started from its own answer alone, such a frame stayed in its minimum and the fitted
      // joints jumped for one frame (a wrist at 0.134 m/frame^2 from an input at 0.083: an
      // implausible body the control loop then paid 1,800 passes to retry). Started from the mean
      // alone, other frames gave up fit for smoothness (the test split's worst residual 15 -> 20 cm).
      constexpr double kFarRadians = 0.35;  // 20 degrees
      parallel_for(T, options.threads, [&](int t) {
        const auto& mean = smooth_to[size_t(t)];
        double farthest = 0;
        for (int s = 0; s < kRotating; ++s) {
          const Quaterniond m(mean[size_t(s)][0], mean[size_t(s)][1], mean[size_t(s)][2], mean[size_t(s)][3]);
          farthest = std::max(farthest, fitted_rotation(targets[size_t(t)], x[size_t(t)], s).angularDistance(m));
        }
        FrameParameters from_mean = x[size_t(t)];  // the root as the first pass left it
        const FrameSolve own = solve_frame(targets[size_t(t)], body, options, &mean, x[size_t(t)]);
        iterations[size_t(t)] += own.iterations;
        if (farthest > kFarRadians) {
          for (int s = 0; s < kRotating; ++s)
            increment_to(targets[size_t(t)].q0[size_t(s)].data(), mean[size_t(s)].data(), from_mean.data() + 3 + 3 * s);
          const FrameSolve other = solve_frame(targets[size_t(t)], body, options, &mean, from_mean);
          iterations[size_t(t)] += other.iterations;
          if (other.cost < own.cost) x[size_t(t)] = from_mean;
        }
      });
    }
  }

  if (options.max_iterations > 0 && options.focus_above > 0 && options.focus_rounds > 0) {
    const double tau = options.focus_above;
    // The joints of frame t as the parameters `p` put them (forward kinematics of one frame).
    auto frame_joints = [&](int t, const FrameParameters& p) {
      BodyPose one;
      one.body = body;
      one.root = {Vector3d(p[0], p[1], p[2])};
      one.local = {init.local[size_t(t)]};
      for (int s = 0; s < kRotating; ++s) one.local[0][size_t(rot.joints[size_t(s)])] = fitted_rotation(targets[size_t(t)], p, s);
      return pose_joints(one);
    };
    // A joint's residual counts times its own weight (pinned and locked joints stay as close as
    // they were). One round raises the weight of each joint above tau by (weighted residual /
    // tau)^gamma; a round that does not lower the frame's largest weighted residual is undone
    // and the step halved (gamma / 2), since a full step can push the error onto the next joint
    // up the chain.
    parallel_for(T, options.threads, [&](int t) {
      const FrameTarget& base = targets[size_t(t)];
      auto weighted_worst = [&](const JointPositions& q, std::array<double, sj::kJoints>* e) {
        double worst = 0;
        for (int j = 0; j < sj::kJoints; ++j) {
          const double ej = base.weight[size_t(j)] * (joint_position(q, 0, j) - joint_position(in, t, j)).norm();
          if (e) (*e)[size_t(j)] = ej;
          worst = std::max(worst, ej);
        }
        return worst;
      };
      FrameTarget focused = base;
      std::array<double, sj::kJoints> e{};
      double worst = weighted_worst(frame_joints(t, x[size_t(t)]), &e), gamma = 1;
      for (int round = 0; round < options.focus_rounds && worst > tau; ++round) {
        FrameTarget trial_target = focused;
        for (int j = 0; j < sj::kJoints; ++j)
          if (e[size_t(j)] > tau) trial_target.weight[size_t(j)] *= std::pow(e[size_t(j)] / tau, gamma);
        FrameParameters trial = x[size_t(t)];
        iterations[size_t(t)] += solve_frame(trial_target, body, options, smoothed ? &smooth_to[size_t(t)] : nullptr, trial).iterations;
        std::array<double, sj::kJoints> trial_e{};
        const double trial_worst = weighted_worst(frame_joints(t, trial), &trial_e);
        if (trial_worst < worst) {
          x[size_t(t)] = trial, focused = trial_target, e = trial_e, worst = trial_worst;
        } else {
          gamma /= 2;
        }
      }
    });
  }

  SkeletonFitResult out;
  out.pose = init;
  for (int t = 0; t < T; ++t) {
    for (int c = 0; c < 3; ++c) out.pose.root[size_t(t)][c] = x[size_t(t)][size_t(c)];
    for (int s = 0; s < kRotating; ++s) out.pose.local[size_t(t)][size_t(rot.joints[size_t(s)])] = fitted_rotation(targets[size_t(t)], x[size_t(t)], s);
  }
  out.joints = pose_joints(out.pose);
  residual_between(out.joints, in, out);
  out.residual_bound = fit_residual_bound(in, body);
  out.foot_contacts = locked.contacts;
  out.foot_locked_frames = locked.locked_frames;
  out.foot_lock_shift_max_m = locked.max_shift_m;
  for (int it : iterations) out.iterations = std::max(out.iterations, it);
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

SkeletonFitResult fit_skeleton(const JointPositions& joints, const SkeletonFitOptions& options) {
  return SkeletonFitJob{&joints, options}.Run();
}

}  // namespace maskctl
