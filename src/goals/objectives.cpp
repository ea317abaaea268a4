#include "maskctl/goals/objectives.hpp"

#include "maskctl/core/error.hpp"
#include "maskctl/goals/capsule_clearance.hpp"
#include "maskctl/goals/physical.hpp"
#include "maskctl/goals/scene_fields.hpp"
#include "maskctl/skeleton/smpl22.hpp"

namespace maskctl::goals {
using torch::indexing::Slice;

CompiledGoals::CompiledGoals(GoalSpec spec, std::shared_ptr<const scene::BakedScene> scene, GoalLossOptions loss)
    : spec_(std::move(spec)), scene_(std::move(scene)), loss_(loss) {
  if (spec_.needs_scene() && !scene_) throw Error({spec_.file.string()}, "goals need a baked scene");
}

CompiledGoals compile_goals(const std::filesystem::path& path, int length, int threads, GoalLossOptions loss) {
  GoalSpec s = read_goal_spec(path, length);
  std::shared_ptr<const scene::BakedScene> baked;
  // A spec's scene may be a bare mesh, read as --scene reads one with its defaults (metres, Y up,
  // a floor under it).
  if (!s.scene.empty()) baked = scene::bake_scene(scene::read_scene_or_mesh(s.scene, "m", "y", {{0, 0}}, false), threads, false);
  return CompiledGoals(std::move(s), baked, loss);
}

// The motion starts at the origin; a floor made for a bare mesh also covers the arrival.
static std::vector<std::array<double, 2>> cover_of(const GoalRequest& r) {
  std::vector<std::array<double, 2>> cover{{0, 0}};
  if (r.quick.arrive) cover.push_back(r.quick.arrive_xz);
  return cover;
}

// Goals query the obstacles' SDF only and never report self-intersections: both are skipped
// (scene/baked_scene.hpp, scene/scene_file.hpp), which halves the load of a large scene.
CompiledGoals compile_goal_request(const GoalRequest& r) {
  GoalSpec s;
  if (!r.spec.empty()) {
    s = read_goal_spec(r.spec, r.length);
  } else {
    s.prompt = r.prompt;
    s.length = r.length;
  }
  add_quick_goals(s, r.quick);
  std::shared_ptr<const scene::BakedScene> baked;
  if (!r.scene.empty()) {
    baked = scene::bake_scene(scene::read_scene_or_mesh(r.scene, r.units, r.up_axis, cover_of(r), false), r.threads, false);
    s.scene = r.scene;
  } else if (!s.scene.empty()) {
    baked = scene::bake_scene(scene::read_scene_or_mesh(s.scene, "m", "y", cover_of(r), false), r.threads, false);
  }
  if (s.needs_scene() && !baked) throw Error("goals: --avoid and obstacle goals need a scene (--scene FILE or the spec's 'scene')");
  if (s.goals.empty()) throw Error("goals: nothing to optimise (give --goals, --avoid or --arrive)");
  return CompiledGoals(std::move(s), baked, r.loss);
}

torch::Tensor polygon_outside_distance(const std::vector<std::array<double, 2>>& poly, const torch::Tensor& pts) {
  return torch::relu(polygon_signed_outside_distance(poly, pts));
}

torch::Tensor polygon_signed_outside_distance(const std::vector<std::array<double, 2>>& poly, const torch::Tensor& pts) {
  torch::Tensor x = pts.index({"...", 0}), z = pts.index({"...", 2});
  torch::Tensor best;
  torch::Tensor inside = torch::zeros_like(x, torch::kBool);
  const size_t n = poly.size();
  for (size_t i = 0; i < n; ++i) {
    const auto& p = poly[i];
    const auto& q = poly[(i + 1) % n];
    double ex = q[0] - p[0], ez = q[1] - p[1], len2 = std::max(1e-18, ex * ex + ez * ez);
    torch::Tensor t = (((x - p[0]) * ex + (z - p[1]) * ez) / len2).clamp(0, 1);
    torch::Tensor dx = x - (p[0] + t * ex), dz = z - (p[1] + t * ez);
    torch::Tensor d = torch::sqrt(dx * dx + dz * dz + 1e-12);
    best = best.defined() ? torch::minimum(best, d) : d;
    // Even-odd crossing test (not differentiated).
    torch::NoGradGuard ng;
    torch::Tensor cond = ((z > p[1]) != (z > q[1]));
    torch::Tensor xc = (q[0] - p[0]) * (z - p[1]) / (q[1] - p[1] + ((q[1] - p[1]) == 0 ? 1e-18 : 0.0)) + p[0];
    inside = inside ^ (cond & (x < xc));
  }
  return torch::where(inside, -best, best);
}

torch::Tensor goal_loss(const torch::Tensor& s, bool one_sided, const GoalLossOptions& opt) {
  if (opt.shape == GoalLoss::kMeanSquare) {
    torch::Tensor v = torch::relu(s);
    return (v * v).mean(1);
  }
  // One-sided bounds are optimised against a bound moved `solve_margin` into the feasible side, so
  // the optimum lies strictly inside and the reported violation reaches exactly 0; the mean keeps
  // every entry moving and the max makes the worst one drive the goal once the rest are met.
  torch::Tensor v = torch::relu(one_sided ? s + opt.solve_margin : s);
  return v.mean(1) + v.amax(1);
}

namespace {

// Violations [B, S, J] of steps between selected frames count only where the frames follow each
// other (`steps` [S]); elsewhere they are -bound (satisfied).
torch::Tensor only_steps(const torch::Tensor& s, const torch::Tensor& steps, double bound) {
  return torch::where(steps.view({1, -1, 1}), s, torch::full_like(s, -bound));
}

}  // namespace

GoalEval CompiledGoals::evaluate_one(const Goal& g, const torch::Tensor& joints) const {
  GoalEval r;
  r.name = g.name;
  r.type = type_name(g.type);
  r.tolerance = g.tolerance;
  const int64_t B = joints.size(0), T = joints.size(1);
  for (int f : g.frames)
    if (f >= T) throw Error({spec_.file.string(), 0, 0, g.name}, "goal uses frame " + std::to_string(f) + " but the motion has " + std::to_string(T) + " frames");
  torch::Tensor fi = torch::tensor(std::vector<int64_t>(g.frames.begin(), g.frames.end()));
  torch::Tensor ji = torch::tensor(std::vector<int64_t>(g.joints.begin(), g.joints.end()));
  torch::Tensor sel = joints.index_select(1, fi);  // [B, F, 22, 3]
  torch::Tensor P = sel.index_select(2, ji);       // [B, F, J, 3]
  // s: the signed violation per entry [B, ...] (> 0 violates, <= 0 satisfied) where the goal is a
  // one-sided bound; `one_sided` false for distances to a target, which cannot overshoot.
  torch::Tensor s;
  bool one_sided = true;
  bool deepest = false;  // error = max (penetration) or mean
  switch (g.type) {
    case GoalType::kJointHeight: {
      torch::Tensor y = P.index({"...", 1});
      if (g.op == Compare::kLessEqual) s = y - g.value;
      else if (g.op == Compare::kGreaterEqual) s = g.value - y;
      else s = torch::abs(y - g.value), one_sided = false;
      break;
    }
    case GoalType::kObstacle: {
      // A limb inside a wall leaves toward the body (goals/scene_fields.hpp): the frame's pelvis.
      s = g.margin - (g.capsules ? capsule_clearance(scene_->obstacle_sdf, sel, &r.outside_grid)
                                 : sdf_lookup_escaping_toward(scene_->obstacle_sdf, P, sel.narrow(2, 0, 1), &r.outside_grid));
      deepest = true;
      break;
    }
    case GoalType::kRegionBox: {
      std::vector<torch::Tensor> h;
      for (int a = 0; a < 3; ++a) {
        torch::Tensor c = P.index({"...", a});
        if (std::isfinite(g.box_max[size_t(a)])) h.push_back(c - g.box_max[size_t(a)]);
        if (std::isfinite(g.box_min[size_t(a)])) h.push_back(g.box_min[size_t(a)] - c);
      }
      s = h.empty() ? torch::full_like(P.index({"...", 0}), -1.0) : torch::stack(h, -1);
      break;
    }
    case GoalType::kRegionPolygon: s = polygon_signed_outside_distance(g.polygon, P); break;
    case GoalType::kUnderCeiling:
      s = P.index({"...", 1}) + g.margin - height_lookup(scene_->ceiling, P);
      deepest = true;
      break;
    case GoalType::kGroundContact: {
      torch::Tensor floor = scene_ ? height_lookup(scene_->floor, P) : torch::zeros_like(P.index({"...", 1}));
      s = floor - P.index({"...", 1});
      deepest = true;
      break;
    }
    case GoalType::kFootSkating: {
      torch::Tensor floor = scene_ ? height_lookup(scene_->floor, P) : torch::zeros_like(P.index({"...", 1}));
      s = physical::foot_skating_violation(P, P.index({"...", 1}) - floor, g.value, g.contact_height);
      s = only_steps(s, physical::consecutive_steps(g.frames), g.value);
      break;
    }
    case GoalType::kSelfCollision:
      s = physical::self_penetration(sel, g.margin);
      deepest = true;
      break;
    case GoalType::kSpeedLimit:
      s = only_steps(physical::speed_violation(P, g.value), physical::consecutive_steps(g.frames), g.value);
      break;
    case GoalType::kAccelerationLimit: {
      torch::Tensor steps = physical::consecutive_steps(g.frames);
      const int64_t n = steps.size(0);
      s = only_steps(physical::acceleration_violation(P, g.value), steps.narrow(0, 0, n - 1) & steps.narrow(0, 1, n - 1), g.value);
      break;
    }
    case GoalType::kWaypoint:
    case GoalType::kTrajectory: {
      std::vector<float> tv;
      for (const auto& t : g.targets)
        for (int a = 0; a < 3; ++a) tv.push_back(float(t[size_t(a)]));
      torch::Tensor tgt = torch::tensor(tv).view({1, int64_t(g.targets.size()), 1, 3});
      torch::Tensor mask = torch::tensor(std::vector<float>{float(g.axes[0]), float(g.axes[1]), float(g.axes[2])});
      torch::Tensor diff = (P - tgt) * mask;
      s = torch::sqrt((diff * diff).sum(-1) + 1e-12);
      one_sided = false;
      break;
    }
  }
  torch::Tensor flat_s = s.reshape({B, -1});
  torch::Tensor flat = torch::relu(flat_s);
  r.loss = goal_loss(flat_s, one_sided, loss_);
  torch::NoGradGuard ng;
  torch::Tensor worst = flat.amax(1);
  r.worst = worst.detach();
  r.error = deepest ? r.worst : flat.mean(1).detach();
  r.pass = worst <= g.tolerance + kFloatTolerance;
  r.converged = worst <= std::min(g.tolerance, loss_.precision) + kFloatTolerance;
  r.settled = one_sided ? r.converged & (r.loss.detach() <= 0) : r.converged;
  return r;
}

std::vector<GoalEval> CompiledGoals::evaluate(const torch::Tensor& joints) const {
  if (joints.dim() != 4 || joints.size(2) != 22 || joints.size(3) != 3) throw Error("goals: joints [B, T, 22, 3] expected");
  std::vector<GoalEval> out;
  for (const auto& g : spec_.goals) out.push_back(evaluate_one(g, joints));
  return out;
}

torch::Tensor CompiledGoals::total_loss(const torch::Tensor& joints) const {
  torch::Tensor total = torch::zeros({joints.size(0)});
  auto ev = evaluate(joints);
  for (size_t i = 0; i < ev.size(); ++i) total = total + spec_.goals[i].weight * ev[i].loss;
  return total;
}

}  // namespace maskctl::goals
