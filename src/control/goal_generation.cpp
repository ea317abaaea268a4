#include "maskctl/control/goal_generation.hpp"

#include <algorithm>
#include <utility>

#include "maskctl/control/body_prior.hpp"
#include "maskctl/control/route_objective.hpp"
#include "maskctl/core/error.hpp"
#include "maskctl/features/joint_tensor.hpp"

namespace maskctl::control {

GoalGeneration generate_under_goals(model::Generator& generator, const std::vector<model::GenerateRequest>& reqs,
                                    const model::GenerateOptions& asked, const ControlSchedule& schedule, ObjectiveRequest request,
                                    bool plan, const goals::RouteOptions& route, const std::vector<model::GeneratedMotion>* plain) {
  if (reqs.empty()) return {};
  model::GenerateOptions opt = asked;  // the plain motion at the controlled one's guidance
  opt.cfg = opt.cfg_or(model::kCfgUnderGoals);
  GoalGeneration out;  // generate_under_request sets the request's frames and batch
  const bool routed = plan && request.goals && needs_route(request.goals->spec());
  if (plain) out.plain = *plain;
  else if (routed || request.body.enabled) out.plain = generator.generate(reqs, opt);
  if (request.body.enabled && !request.body.reference.defined()) {
    // The body priors hold the motion to the one the prompt gives without goals.
    std::vector<torch::Tensor> rows;
    for (const auto& m : out.plain) rows.push_back(features::joints_to_tensor(m.joints));
    request.body.reference = torch::stack(rows);
  }
  if (request.body.enabled && request.body.fit_residual_limit.empty() &&
      std::all_of(out.plain.begin(), out.plain.end(), [](const model::GeneratedMotion& m) { return bool(m.fit); }))
    for (const auto& m : out.plain) request.body.fit_residual_limit.push_back(m.fit->max_residual_m + kFitResidualSlack);
  if (routed) {
    for (const auto& m : out.plain) out.plans.push_back(plan_for_goals(*request.goals, m.joints, route));
    // One route per sample or none: the objective is batched.
    if (std::all_of(out.plans.begin(), out.plans.end(), [](const goals::RoutePlan& p) { return p.found; })) {
      for (const auto& p : out.plans) request.routes.push_back(p.pelvis);
      if (std::all_of(out.plans.begin(), out.plans.end(), [](const goals::RoutePlan& p) { return p.loop; })) {
        request.route_weight = request.loop_weight;
      } else {
        std::vector<JointPositions> from;
        for (const auto& m : out.plain) from.push_back(m.joints);
        request.route_targets = route_targets(request.routes, from);
      }
    }
  }
  out.controlled = generate_under_request(generator, reqs, opt, schedule, std::move(request));
  return out;
}

}  // namespace maskctl::control
