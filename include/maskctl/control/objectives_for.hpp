#pragma once
// Everything controlled generation optimises for one request, built in one place so the CLI and
// the benchmarks only say what they want: joint targets from waypoints (widened to the batch),
// every goal of a compiled goal spec, and the body priors.
#include <array>
#include <memory>
#include <vector>

#include "maskctl/control/controlled_generator.hpp"
#include "maskctl/control/joint_targets.hpp"
#include "maskctl/control/objective.hpp"

namespace maskctl::goals {
class CompiledGoals;
}

namespace maskctl::control {

struct BodyPriorOptions {
  bool enabled = true;
  double bone_tolerance = 0.02;  // relative change of a bone from its median over the motion
  double acceleration_limit = 0; // m/frame^2; 0: the data's 99.9th percentile (body_prior.hpp)
  double pelvis_vertical_speed_limit = 0;  // m/frame; 0: the data's 99.9th percentile (goals/physical_limits.hpp)
  // Against goals in metres, held to the unconstrained motion (`reference`). With the
  // self-collision prior, 2 failed fewest val samples over HSI-3 and the four scenes (87.5 points
  // summed, against 100 at 1); 3 and 10 lose the obstacle course's goals to the body
  // (bench/results/hsi_body_priors.md).
  double weight = 2.0;
  // Feet skate no more than in `reference` (skating_prior, with ground_prior so they are not
  // lifted instead); needs a reference.
  bool skating = true;
  double skating_weight = 1.0;  // x `weight`
  // The skating prior allows what `reference` skated at the same step; false: every skating step pays.
  bool skating_allowance = true;
  // Limbs sink into each other no deeper than in `reference` (self_collision_prior); needs it.
  bool self_collision = true;
  // Joints no further from a rigid body than in `reference`, joint by joint (rigidity_prior).
  // On val (HSI-3 and the five scene tasks, 24 samples each): 17 samples failed without it, 3
  // with it; all 14 of the difference were bent bodies (bench/results/hsi_rigidity_val.md).
  bool rigidity = true;
  // [B, T, 22, 3] (optional): the motion the priors hold to; default: where the optimiser starts.
  torch::Tensor reference;
  // Per sample (optional), metres: the skeleton-fit residual above which the body counts as bent
  // and the fit rounds repair it (ControlSchedule::fit_round_body_scale); control/goal_generation
  // sets it to the unconstrained motion's + kFitResidualSlack.
  std::vector<double> fit_residual_limit;
};

struct ObjectiveRequest {
  std::vector<Waypoint> waypoints;
  double waypoint_tolerance = 0.01;  // m
  std::shared_ptr<const goals::CompiledGoals> goals;  // may be null; needs the geometry build
  int frames = 0;                                     // the motion's length
  int batch = 1;                                      // samples generated together
  BodyPriorOptions body;
  // Planned pelvis xz per sample and frame (control/route_objective.hpp); empty: no route.
  std::vector<std::vector<std::array<double, 2>>> routes;
  double route_band = 0.1;  // m the pelvis may stray from its route before paying
  // Optional: the routes as pelvis targets (route_targets), the Logits Regularizer's signal where
  // the model has one. Planned loops (a hint, not a path) leave it empty.
  JointTargets route_targets;
  double route_weight = 5.0;  // at 1 the obstacle course still cut through boxes on 3 of 4 samples
  // The route's weight where it is a loop in a region with no scene (goals/region_loop.hpp): a
  // hint of where to turn, not a path to hold. Val HSI-3, 16 samples: weight 5 fails 69% (bodies
  // bent by holding a tight loop), 1 37.5%, 0.3 12.5%, 0.1 6.25%; no route 31% (runs leave the box).
  double loop_weight = 0.1;
  std::string Validate() const;
};

std::vector<JointObjective> objectives_for(const ObjectiveRequest& request);

// Controlled generation of `reqs` (one length) under everything `request` asks; its frames and
// batch are set from `reqs`. Builds without the geometry libraries use this directly;
// control/goal_generation.hpp plans a route and sets the priors' reference first, then calls it.
std::vector<ControlledMotion> generate_under_request(model::Generator& generator, const std::vector<model::GenerateRequest>& reqs,
                                                     const model::GenerateOptions& opt, const ControlSchedule& schedule,
                                                     ObjectiveRequest request);

}  // namespace maskctl::control
