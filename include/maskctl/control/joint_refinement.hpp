#pragma once
// The last resort of controlled generation: where a sample's goals still fail on its fitted
// motion after the embedding stages and the fit rounds, its joints move directly. The decoder
// can only reach motions near its training data: it keeps the arms of a walk swinging wide, so a
// corridor narrower than that walk's arm span (scenes/narrow_gap.yaml) is never met through the
// embeddings. Here each joint's displacement is free, held back by the goals' opposite: every
// bone keeps its length (the fitted skeleton's), the displacement stays small and smooth in time
// (so an arm tucks in over a second, not in one frame), and nothing moves without a goal asking.
// Cheap: no decoder pass, only the objectives on [B, T, 22, 3].
#include <string>
#include <vector>

#include "maskctl/control/objective.hpp"

namespace maskctl::control {

struct JointRefinementJob {
  int iterations = 600;       // Adam steps (0: off); stops once every refined sample's goals converge
  int rounds = 3;             // refine, refit, and again from the refit while goals fail
  double lr = 5e-3;           // Adam on the displacement, metres per step at most, roughly
  // Each x a sum over bones or joints of a square (m^2), averaged over frames:
  double bone_weight = 2000;  // bone-length change: one bone 1 cm off costs 0.2
  double smooth_weight = 150; // the displacement's second difference over frames
  double stay_weight = 0.15;  // the displacement
  std::string Validate() const;
  // joints [B, T, 22, 3] (fitted: their bones are the lengths kept); `rows` [B] bool: the samples
  // to refine (the others come back unchanged); `goals`: what they must meet (not the body priors,
  // whose reference is the raw network motion). Returns the refined joints and the iterations run.
  struct Result {
    torch::Tensor joints;
    int iterations = 0;
  };
  Result Run(const torch::Tensor& joints, const torch::Tensor& rows, const std::vector<JointObjective>& goals) const;
};

}  // namespace maskctl::control
