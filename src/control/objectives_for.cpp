#include "maskctl/control/objectives_for.hpp"

#include <algorithm>

#include "maskctl/control/body_prior.hpp"
#include "maskctl/goals/physical_limits.hpp"
#include "maskctl/control/retry_failing.hpp"
#include "maskctl/core/error.hpp"
#ifdef MASKCTL_HAVE_GEOMETRY
#include "maskctl/control/goal_objective.hpp"
#include "maskctl/control/route_objective.hpp"
#endif

namespace maskctl::control {

std::string ObjectiveRequest::Validate() const {
  if (frames < 4) return "controlled generation needs a length of at least 4 frames";
  if (batch < 1) return "batch must be at least 1";
  if (!(waypoint_tolerance >= 0)) return "waypoint tolerance must be >= 0";
  if (!(body.bone_tolerance > 0) || !(body.acceleration_limit >= 0) || !(body.weight >= 0) || !(body.skating_weight >= 0))
    return "body prior: bone tolerance > 0, acceleration limit >= 0 and weights >= 0 expected";
#ifndef MASKCTL_HAVE_GEOMETRY
  if (goals) return "goal specs need the geometry build (MASKCTL_WITH_GEOMETRY)";
#endif
  return "";
}

std::vector<JointObjective> objectives_for(const ObjectiveRequest& q) {
  if (auto why = q.Validate(); !why.empty()) throw Error("objectives: " + why);
  std::vector<JointObjective> out;
  if (!q.waypoints.empty()) {
    JointTargets t = targets_from_waypoints(q.waypoints, q.frames);
    const int64_t B = q.batch;
    t.position = t.position.expand({B, -1, -1, -1}).contiguous();
    t.mask = t.mask.expand({B, -1, -1}).contiguous();
    out.push_back(joint_control_objective(t, q.waypoint_tolerance));
  }
#ifdef MASKCTL_HAVE_GEOMETRY
  if (q.goals)
    for (auto& o : goal_objectives(q.goals)) out.push_back(std::move(o));
  if (!q.routes.empty()) {
    if (int(q.routes.size()) != q.batch) throw Error("objectives: one route per sample expected");
    out.push_back(route_objective(q.routes, q.route_band));
    out.back().weight = q.route_weight;
    out.back().targets = q.route_targets;
    out.back().planned_targets = true;
  }
#endif
  if (q.body.enabled && !out.empty()) {
    out.push_back(bone_length_prior(q.body.bone_tolerance, q.body.reference));
    out.push_back(acceleration_prior(q.body.acceleration_limit > 0 ? q.body.acceleration_limit : kDataAcceleration999));
    out[out.size() - 2].weight = out.back().weight = q.body.weight;
    out.push_back(pelvis_vertical_speed_prior(q.body.pelvis_vertical_speed_limit > 0 ? q.body.pelvis_vertical_speed_limit
                                                                                   : goals::physical::kDataPelvisVerticalSpeedPerFrame999));
    out.back().weight = q.body.weight;
    bool skating_goal = false;
#ifdef MASKCTL_HAVE_GEOMETRY
    skating_goal = q.goals && std::any_of(q.goals->spec().goals.begin(), q.goals->spec().goals.end(),
                                          [](const goals::Goal& g) { return g.type == goals::GoalType::kFootSkating; });
#endif
    if (q.body.skating && q.body.reference.defined()) {
      out.push_back(skating_prior(q.body.skating_allowance ? q.body.reference : torch::Tensor()));
      out.back().weight = q.body.weight * q.body.skating_weight;
    }
    // Skating feet may be lifted instead of slowed (goals/physical.hpp): not beyond the reference.
    if ((skating_goal || q.body.skating) && q.body.reference.defined()) {
      out.push_back(ground_prior(q.body.reference));
      out.back().weight = q.body.weight;
    }
    if (q.body.self_collision && q.body.reference.defined()) {
      out.push_back(self_collision_prior(q.body.reference));
      out.back().weight = q.body.weight;
    }
    if (q.body.rigidity && q.body.reference.defined()) {
      out.push_back(rigidity_prior(q.body.reference));
      out.back().weight = q.body.weight;
    }
    if (!q.body.fit_residual_limit.empty()) {
      if (int(q.body.fit_residual_limit.size()) != q.batch) throw Error("objectives: one fit-residual limit per sample expected");
      out.back().fit_residual_limit = torch::tensor(q.body.fit_residual_limit, torch::kDouble);
    }
  }
  return out;
}

namespace {

// The request for the samples `rows` of `q` alone: per-sample entries (the priors' reference,
// fit-residual limits, routes and their targets) cut to those rows.
ObjectiveRequest rows_of(const ObjectiveRequest& q, const std::vector<int64_t>& rows) {
  ObjectiveRequest s = q;
  const torch::Tensor idx = torch::tensor(rows);
  auto pick = [&](const auto& per_sample) {
    std::decay_t<decltype(per_sample)> out;
    for (int64_t r : rows) out.push_back(per_sample[size_t(r)]);
    return out;
  };
  if (s.body.reference.defined() && s.body.reference.size(0) == q.batch) s.body.reference = s.body.reference.index_select(0, idx);
  if (!s.body.fit_residual_limit.empty()) s.body.fit_residual_limit = pick(q.body.fit_residual_limit);
  if (!s.routes.empty()) s.routes = pick(q.routes);
  if (s.route_targets.mask.defined() && s.route_targets.mask.size(0) == q.batch) {
    s.route_targets.position = s.route_targets.position.index_select(0, idx);
    s.route_targets.mask = s.route_targets.mask.index_select(0, idx);
  }
  s.batch = int(rows.size());
  return s;
}

}  // namespace

std::vector<ControlledMotion> generate_under_request(model::Generator& generator, const std::vector<model::GenerateRequest>& reqs,
                                                     const model::GenerateOptions& opt, const ControlSchedule& asked,
                                                     ObjectiveRequest request) {
  if (reqs.empty()) return {};
  ControlSchedule schedule = asked;
  // Feet the request lets skate (--no-skating-prior, --no-body-prior) get no skating round either.
  if (!request.body.enabled || !request.body.skating) schedule.skating_round_iterations = 0;
  request.frames = reqs[0].frames;
  request.batch = int(reqs.size());
  ControlledGenerator controlled(generator);
  std::vector<ControlledMotion> out = controlled.generate(reqs, opt, schedule, objectives_for(request));
  retry_failing(controlled, reqs, opt, schedule, [&](const std::vector<int64_t>& rows) { return objectives_for(rows_of(request, rows)); }, out);
  return out;
}

}  // namespace maskctl::control
