#include "maskctl/control/joint_targets.hpp"

#include <cmath>
#include <cstdlib>

#include "maskctl/core/error.hpp"
#include "maskctl/skeleton/smpl22.hpp"

namespace maskctl::control {

std::string JointTargets::Validate() const {
  if (!position.defined() || !mask.defined()) return "joint targets: position and mask are both required";
  if (position.dim() != 4 || position.size(2) != 22 || position.size(3) != 3) return "joint targets: position must be [B, T, 22, 3]";
  if (mask.dim() != 3 || mask.size(0) != position.size(0) || mask.size(1) != position.size(1) || mask.size(2) != 22)
    return "joint targets: mask must be [B, T, 22] matching position";
  if (mask.scalar_type() != torch::kBool) return "joint targets: mask must be boolean";
  if (!torch::isfinite(position.masked_select(mask.unsqueeze(-1).expand_as(position))).all().item<bool>())
    return "joint targets: a controlled target is not finite";
  return "";
}

static int parse_int(const std::string& s, const std::string& what, const std::string& text) {
  char* end = nullptr;
  long v = std::strtol(s.c_str(), &end, 10);
  if (s.empty() || *end || v < 0 || v > 100000) throw Error("waypoint '" + text + "': " + what + " must be a non-negative integer, found '" + s + "'");
  return int(v);
}

Waypoint parse_waypoint(const std::string& text) {
  auto a = text.find(':'), b = a == std::string::npos ? a : text.find(':', a + 1);
  if (b == std::string::npos) throw Error("waypoint '" + text + "': expected JOINT:FRAME:X,Y,Z (e.g. pelvis:40:1.5,0.9,2.0)");
  Waypoint w;
  std::string joint = text.substr(0, a), frame = text.substr(a + 1, b - a - 1), xyz = text.substr(b + 1);
  if (!joint.empty() && joint.find_first_not_of("0123456789") == std::string::npos) {
    w.joint = parse_int(joint, "the joint index", text);
    if (w.joint > 21) throw Error("waypoint '" + text + "': joint index must be 0..21, found " + joint);
  } else {
    w.joint = smpl22::index_of(joint);
    if (w.joint < 0) throw Error("waypoint '" + text + "': unknown joint '" + joint + "' (SMPL-22 names such as pelvis, head, left_wrist, or 0..21)");
  }
  w.frame = parse_int(frame, "FRAME", text);
  size_t pos = 0;
  for (int k = 0; k < 3; ++k) {
    size_t next = k < 2 ? xyz.find(',', pos) : xyz.size();
    if (next == std::string::npos) throw Error("waypoint '" + text + "': expected three coordinates X,Y,Z in metres after the frame");
    std::string c = xyz.substr(pos, next - pos);
    char* end = nullptr;
    double v = std::strtod(c.c_str(), &end);
    if (c.empty() || *end || !std::isfinite(v) || std::abs(v) > 1e4)
      throw Error("waypoint '" + text + "': coordinate " + std::string(1, "XYZ"[k]) + " must be a number of metres, found '" + c + "'");
    w.xyz[size_t(k)] = float(v);
    pos = next + 1;
  }
  return w;
}

JointTargets targets_from_waypoints(const std::vector<Waypoint>& waypoints, int frames) {
  if (frames < 1) throw Error("waypoints need a motion length (give --length or --seconds)");
  JointTargets t{torch::zeros({1, frames, 22, 3}), torch::zeros({1, frames, 22}, torch::kBool)};
  for (const auto& w : waypoints) {
    if (w.frame >= frames)
      throw Error("waypoint " + std::string(smpl22::kNames[size_t(w.joint)]) + ":" + std::to_string(w.frame) + ": frame past the motion's " +
                  std::to_string(frames) + " frames (0.." + std::to_string(frames - 1) + ")");
    t.position[0][w.frame][w.joint] = torch::tensor({w.xyz[0], w.xyz[1], w.xyz[2]});
    t.mask[0][w.frame][w.joint] = true;
  }
  return t;
}

// Squared distances [B, T, 22] of the first T frames, and the mask as float.
static std::pair<torch::Tensor, torch::Tensor> squared_distances(const torch::Tensor& joints, const JointTargets& t) {
  const int64_t T = t.frames();
  if (joints.dim() != 4 || joints.size(1) < T || joints.size(0) != t.position.size(0))
    throw Error("joint control: motion [B, T', 22, 3] must match the targets' batch and have T' >= " + std::to_string(T) + " frames");
  torch::Tensor d2 = (joints.narrow(1, 0, T) - t.position.to(joints.dtype())).pow(2).sum(-1);
  return {d2, t.mask.to(joints.dtype())};
}

torch::Tensor joint_control_loss(const torch::Tensor& joints, const JointTargets& t) {
  auto [d2, m] = squared_distances(joints, t);
  return (d2 * m).sum({1, 2}) / m.sum({1, 2}).clamp_min(1);
}

torch::Tensor joint_control_excess(const torch::Tensor& joints, const JointTargets& t, double margin_m) {
  auto [d2, m] = squared_distances(joints, t);
  torch::Tensor excess = torch::relu(torch::sqrt(d2 + 1e-12) - margin_m) * m;
  return excess.sum({1, 2}) / m.sum({1, 2}).clamp_min(1) + excess.flatten(1).amax(1);
}

JointControlError joint_control_error(const torch::Tensor& joints, const JointTargets& t) {
  torch::NoGradGuard ng;
  auto [d2, m] = squared_distances(joints.detach(), t);
  torch::Tensor d = d2.sqrt() * m;
  return {d.sum({1, 2}) / m.sum({1, 2}).clamp_min(1), std::get<0>(d.flatten(1).max(1))};
}

}  // namespace maskctl::control
