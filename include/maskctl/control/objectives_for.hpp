#pragma once
// Everything controlled generation optimises for one request, built in one place so the CLI and
// the benchmarks only say what they want: joint targets from waypoints (widened to the batch),
// every goal of a compiled goal spec, and the body priors.
#include <array>
#include <memory>
#include <vector>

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
  // Against goals in metres: at 1 the priors kept HSI-3 (walks in a circle) from its region on 5
  // of 6 samples; at 0.3 all 6 met it (objectives/hsi3_region.yaml, seed 1).
  double weight = 0.3;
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
  double route_weight = 1.0;
  std::string Validate() const;
};

std::vector<JointObjective> objectives_for(const ObjectiveRequest& request);

}  // namespace maskctl::control
