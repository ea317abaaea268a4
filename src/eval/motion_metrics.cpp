#include "maskctl/eval/motion_metrics.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "maskctl/skeleton/joint_position.hpp"
#include "maskctl/core/error.hpp"
#include "maskctl/skeleton/motion.hpp"
#include "maskctl/skeleton/smpl22.hpp"

namespace maskctl::eval {
namespace {

constexpr double kFps = kMotionFps;

// The q-quantile of non-empty `v` by nearest rank (reorders v).
double nearest_rank(std::vector<float>& v, double q) {
  const size_t rank = std::min(v.size() - 1, size_t(std::ceil(q * double(v.size()))) - (q > 0 ? 1 : 0));
  std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(rank), v.end());
  return v[rank];
}

void require_22(const JointPositions& j, const char* what) {
  if (j.joints != smpl22::kJoints) throw Error(std::string(what) + ": 22-joint motion expected");
}

}  // namespace

double foot_skating_ratio(const JointPositions& j) {
  require_22(j, "foot skating");
  if (j.frames < 2) return 0;
  const int n = j.frames - 1;
  std::vector<bool> skate(static_cast<size_t>(n), false);
  for (int foot : {smpl22::kLeftFoot, smpl22::kRightFoot}) {
    std::vector<double> v(static_cast<size_t>(n));
    for (int t = 0; t < n; ++t) {
      Eigen::Vector3d d = joint_position(j, t + 1, foot) - joint_position(j, t, foot);
      v[size_t(t)] = std::hypot(d.x(), d.z()) * kFps;
    }
    for (int t = 0; t < n; ++t) {
      double s = 0;
      int c = 0;
      for (int u = std::max(0, t - 2); u <= std::min(n - 1, t + 2); ++u) s += v[size_t(u)], ++c;
      const double smooth = s / c;
      const bool low = joint_position(j, t, foot).y() < 0.05 && joint_position(j, t + 1, foot).y() < 0.05;
      if (low && v[size_t(t)] > 0.5 && smooth > 0.5) skate[size_t(t)] = true;
    }
  }
  return double(std::count(skate.begin(), skate.end(), true)) / double(n);
}

double max_acceleration(const JointPositions& j) {
  double m = 0;
  for (int t = 1; t + 1 < j.frames; ++t)
    for (int k = 0; k < j.joints; ++k) m = std::max(m, (joint_position(j, t + 1, k) - 2 * joint_position(j, t, k) + joint_position(j, t - 1, k)).norm());
  return m;
}

double acceleration_quantile(const std::vector<JointPositions>& motions, double q) {
  if (!(q >= 0 && q <= 1)) throw Error("acceleration quantile: q must be in [0, 1]");
  std::vector<float> a;
  for (const auto& j : motions)
    for (int t = 1; t + 1 < j.frames; ++t)
      for (int k = 0; k < j.joints; ++k) a.push_back(float((joint_position(j, t + 1, k) - 2 * joint_position(j, t, k) + joint_position(j, t - 1, k)).norm()));
  if (a.empty()) throw Error("acceleration quantile: no motion of 3 frames or more");
  return nearest_rank(a, q);
}

double speed_quantile(const std::vector<JointPositions>& motions, double q) {
  if (!(q >= 0 && q <= 1)) throw Error("speed quantile: q must be in [0, 1]");
  std::vector<float> v;
  for (const auto& j : motions)
    for (int t = 0; t + 1 < j.frames; ++t)
      for (int k = 0; k < j.joints; ++k) v.push_back(float((joint_position(j, t + 1, k) - joint_position(j, t, k)).norm()));
  if (v.empty()) throw Error("speed quantile: no motion of 2 frames or more");
  return nearest_rank(v, q);
}

double max_vertical_speed(const JointPositions& j, int joint) {
  if (joint < 0 || joint >= j.joints) throw Error("vertical speed: joint " + std::to_string(joint) + " out of range");
  double worst = 0;
  for (int t = 0; t + 1 < j.frames; ++t) worst = std::max(worst, double(std::abs(j.at(t + 1, joint)[1] - j.at(t, joint)[1])));
  return worst;
}

double vertical_speed_quantile(const std::vector<JointPositions>& motions, int joint, double q) {
  if (!(q >= 0 && q <= 1)) throw Error("vertical speed quantile: q must be in [0, 1]");
  std::vector<float> v;
  for (const auto& j : motions) {
    if (joint < 0 || joint >= j.joints) throw Error("vertical speed quantile: joint " + std::to_string(joint) + " out of range");
    for (int t = 0; t + 1 < j.frames; ++t) v.push_back(std::abs(j.at(t + 1, joint)[1] - j.at(t, joint)[1]));
  }
  if (v.empty()) throw Error("vertical speed quantile: no motion of 2 frames or more");
  return nearest_rank(v, q);
}

std::vector<double> bone_length_changes(const JointPositions& j) {
  require_22(j, "bone length change");
  std::vector<double> change(size_t(j.frames) * smpl22::kJoints, 0.0), len(size_t(j.frames));
  for (int k = 1; k < smpl22::kJoints; ++k) {
    const int p = smpl22::kParents[size_t(k)];
    for (int t = 0; t < j.frames; ++t) len[size_t(t)] = (joint_position(j, t, k) - joint_position(j, t, p)).norm();
    std::vector<double> sorted = len;
    // The lower median, as torch::median (control/body_prior) takes it.
    const size_t mid = (sorted.size() - 1) / 2;
    std::nth_element(sorted.begin(), sorted.begin() + std::ptrdiff_t(mid), sorted.end());
    const double median = std::max(1e-4, sorted[mid]);
    for (int t = 0; t < j.frames; ++t) change[size_t(t) * smpl22::kJoints + size_t(k)] = len[size_t(t)] / median - 1;
  }
  return change;
}

double max_bone_length_change(const JointPositions& j) {
  double worst = 0;
  for (double c : bone_length_changes(j)) worst = std::max(worst, std::abs(c));
  return worst;
}

StepWidth step_width(const JointPositions& j) {
  require_22(j, "step width");
  StepWidth w;
  if (j.frames < 1) return w;
  for (int t = 0; t < j.frames; ++t) {
    Eigen::Vector3d left = joint_position(j, t, smpl22::kLeftHip) - joint_position(j, t, smpl22::kRightHip);
    left.y() = 0;
    if (left.norm() < 1e-9) continue;
    left.normalize();
    const double across = (joint_position(j, t, smpl22::kLeftAnkle) - joint_position(j, t, smpl22::kRightAnkle)).dot(left);
    w.mean_m += across;
    w.crossed_fraction += across < 0 ? 1 : 0;
  }
  w.mean_m /= j.frames, w.crossed_fraction /= j.frames;
  return w;
}

std::vector<double> kinetic_features(const JointPositions& j) {
  require_22(j, "kinetic features");
  std::vector<double> f(size_t(3 * j.joints), 0.0);
  if (j.frames < 3) return f;
  for (int k = 0; k < j.joints; ++k) {
    double kh = 0, kv = 0, acc = 0;
    for (int t = 0; t + 1 < j.frames; ++t) {
      Eigen::Vector3d v = (joint_position(j, t + 1, k) - joint_position(j, t, k)) * kFps;
      kh += 0.5 * (v.x() * v.x() + v.z() * v.z());
      kv += 0.5 * v.y() * v.y();
    }
    for (int t = 1; t + 1 < j.frames; ++t) acc += ((joint_position(j, t + 1, k) - 2 * joint_position(j, t, k) + joint_position(j, t - 1, k)) * kFps * kFps).norm();
    f[size_t(3 * k)] = kh / (j.frames - 1);
    f[size_t(3 * k + 1)] = kv / (j.frames - 1);
    f[size_t(3 * k + 2)] = acc / (j.frames - 2);
  }
  return f;
}

std::vector<double> geometric_features(const JointPositions& j) {
  require_22(j, "geometric features");
  using namespace smpl22;
  std::vector<double> f(size_t(kGeometricFeatures), 0.0);
  if (j.frames < 1) return f;
  auto angle = [&](int t, int a, int b, int c) {  // angle at b, degrees
    Eigen::Vector3d u = joint_position(j, t, a) - joint_position(j, t, b), w = joint_position(j, t, c) - joint_position(j, t, b);
    return std::acos(std::clamp(u.dot(w) / std::max(1e-9, u.norm() * w.norm()), -1.0, 1.0)) * 180.0 / M_PI;
  };
  for (int t = 0; t < j.frames; ++t) {
    // Body frame: right = left hip -> right hip, up = +y, forward = up x right.
    Eigen::Vector3d right = joint_position(j, t, kRightHip) - joint_position(j, t, kLeftHip);
    right.y() = 0;
    right = right.normalized();
    Eigen::Vector3d forward = Eigen::Vector3d::UnitY().cross(right);
    auto fwd = [&](int k) { return (joint_position(j, t, k) - joint_position(j, t, kPelvis)).dot(forward); };
    auto y = [&](int k) { return joint_position(j, t, k).y(); };
    const double shoulder_w = (joint_position(j, t, kLeftShoulder) - joint_position(j, t, kRightShoulder)).norm();
    const bool rel[kGeometricFeatures] = {
        y(kLeftWrist) > y(kHead),                                               // 0 left hand above head
        y(kRightWrist) > y(kHead),                                              // 1 right hand above head
        y(kLeftWrist) > y(kLeftShoulder),                                       // 2 left hand above shoulder
        y(kRightWrist) > y(kRightShoulder),                                     // 3 right hand above shoulder
        fwd(kLeftFoot) > fwd(kRightFoot) + 0.1,                                 // 4 left foot in front
        fwd(kRightFoot) > fwd(kLeftFoot) + 0.1,                                 // 5 right foot in front
        fwd(kLeftWrist) > 0.3,                                                  // 6 left hand reaching forward
        fwd(kRightWrist) > 0.3,                                                 // 7 right hand reaching forward
        angle(t, kLeftHip, kLeftKnee, kLeftAnkle) < 120,                        // 8 left knee bent
        angle(t, kRightHip, kRightKnee, kRightAnkle) < 120,                     // 9 right knee bent
        angle(t, kLeftShoulder, kLeftElbow, kLeftWrist) < 110,                  // 10 left elbow bent
        angle(t, kRightShoulder, kRightElbow, kRightWrist) < 110,               // 11 right elbow bent
        (joint_position(j, t, kLeftWrist) - joint_position(j, t, kRightWrist)).norm() < 0.25,           // 12 hands together
        (joint_position(j, t, kLeftAnkle) - joint_position(j, t, kRightAnkle)).norm() > 1.2 * shoulder_w,  // 13 feet apart
        y(kLeftFoot) > 0.15,                                                    // 14 left foot raised
        y(kRightFoot) > 0.15,                                                   // 15 right foot raised
        y(kHead) < 1.2,                                                         // 16 head low (crouch, bend, lie)
        fwd(kHead) > 0.2,                                                       // 17 leaning forward
    };
    for (int i = 0; i < kGeometricFeatures; ++i) f[size_t(i)] += rel[i] ? 1.0 : 0.0;
  }
  for (auto& v : f) v /= j.frames;
  return f;
}

double frechet_distance(const std::vector<std::vector<double>>& a, const std::vector<std::vector<double>>& b, FeatureScaling scaling) {
  if (a.size() < 2 || b.size() < 2) throw Error("frechet distance: at least 2 samples per set expected");
  const size_t d = a[0].size();
  auto to_matrix = [&](const std::vector<std::vector<double>>& s) {
    Eigen::MatrixXd m(Eigen::Index(s.size()), Eigen::Index(d));
    for (size_t i = 0; i < s.size(); ++i) {
      if (s[i].size() != d) throw Error("frechet distance: feature rows of different lengths");
      for (size_t k = 0; k < d; ++k) m(Eigen::Index(i), Eigen::Index(k)) = s[i][k];
    }
    return m;
  };
  Eigen::MatrixXd A = to_matrix(a), B = to_matrix(b);
  if (scaling == FeatureScaling::kStandardiseByFirst) {
    Eigen::RowVectorXd mu = A.colwise().mean();
    Eigen::RowVectorXd sd = ((A.rowwise() - mu).array().square().colwise().sum() / double(A.rows() - 1)).sqrt();
    sd = sd.unaryExpr([](double v) { return v > 1e-12 ? v : 1.0; });
    A = (A.rowwise() - mu).array().rowwise() / sd.array();
    B = (B.rowwise() - mu).array().rowwise() / sd.array();
  }
  auto cov = [](const Eigen::MatrixXd& m, Eigen::RowVectorXd& mean) {
    mean = m.colwise().mean();
    Eigen::MatrixXd c = m.rowwise() - mean;
    return Eigen::MatrixXd((c.transpose() * c) / double(m.rows() - 1));
  };
  Eigen::RowVectorXd ma, mb;
  Eigen::MatrixXd Sa = cov(A, ma), Sb = cov(B, mb);
  // tr((Sa Sb)^{1/2}) = sum sqrt(eig(Sa^{1/2} Sb Sa^{1/2})), a symmetric PSD product.
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> ea(Sa);
  Eigen::MatrixXd ra = ea.eigenvectors() * ea.eigenvalues().cwiseMax(0).cwiseSqrt().asDiagonal() * ea.eigenvectors().transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> em(ra * Sb * ra);
  const double tr_sqrt = em.eigenvalues().cwiseMax(0).cwiseSqrt().sum();
  // Rounding can leave a tiny negative for identical sets; the distance itself is >= 0.
  return std::max(0.0, (ma - mb).squaredNorm() + Sa.trace() + Sb.trace() - 2 * tr_sqrt);
}

void PairedMotionFeatures::add(const JointPositions& reference, const JointPositions& made) {
  kinetic_ref.push_back(kinetic_features(reference));
  kinetic_made.push_back(kinetic_features(made));
  geometric_ref.push_back(geometric_features(reference));
  geometric_made.push_back(geometric_features(made));
  foot_skate_ref_sum += foot_skating_ratio(reference);
  foot_skate_made_sum += foot_skating_ratio(made);
  const StepWidth wr = step_width(reference), wm = step_width(made);
  step_width_ref_sum += wr.mean_m, step_width_made_sum += wm.mean_m;
  crossed_ref_sum += wr.crossed_fraction, crossed_made_sum += wm.crossed_fraction;
}

}  // namespace maskctl::eval
