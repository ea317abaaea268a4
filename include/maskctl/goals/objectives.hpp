#pragma once
// Goal specs compiled into differentiable objectives of global joints [B, T, 22, 3]: each goal
// gives a loss per sample (what the control optimiser minimises) and a report per sample
// (constraint error in metres and pass/fail against the goal's tolerance). docs/goals.md
// defines every error.
#include <torch/torch.h>

#include <memory>
#include <string>
#include <vector>

#include "maskctl/goals/goal_spec.hpp"
#include "maskctl/scene/baked_scene.hpp"

namespace maskctl::goals {

// A tolerance of 0 means "met within floating-point precision": pass compares the worst
// violation with tolerance + kFloatTolerance (10 um; float32 coordinates of a few metres resolve
// to about 0.5 um, and a solver never lands on a bound exactly).
inline constexpr double kFloatTolerance = 1e-5;

// How a goal's violations become the loss the optimiser minimises.
enum class GoalLoss {
  kMeanSquare,   // mean of v^2: smooth, but its gradient vanishes as v -> 0, so the last millimetres stall
  kHingeMeanMax  // mean(v') + max(v'), v' the violation against a bound moved inside by solve_margin
};

struct GoalLossOptions {
  GoalLoss shape = GoalLoss::kHingeMeanMax;
  double solve_margin = 0.005;  // m, for one-sided bounds (obstacles, regions, heights, ceilings, floor)
  // The optimiser stops once every goal's worst violation is within min(tolerance, precision): the
  // tolerance says what fails, the precision what the solver aims for.
  double precision = 0.001;
};

// The loss of signed violations s [B, E] (> 0 violates); `one_sided`: a bound (not a target).
torch::Tensor goal_loss(const torch::Tensor& s, bool one_sided, const GoalLossOptions& opt);

struct GoalEval {
  std::string name, type;
  torch::Tensor loss;   // [B], differentiable
  torch::Tensor error;  // [B], metres, detached: the mean violation, or the deepest (docs/goals.md)
  torch::Tensor worst;  // [B], metres, detached: the largest violation, what `pass` compares
  torch::Tensor pass;   // [B], bool
  torch::Tensor converged;  // [B], bool: worst <= min(tolerance, precision), where the optimiser may stop
  // [B], bool: converged with nothing left to gain: a bound past its solve margin (loss 0), a
  // distance to a target (positive until exact) converged
  torch::Tensor settled;
  double tolerance = 0;
  int64_t outside_grid = 0;  // SDF queries that fell outside the baked grid
};

class CompiledGoals {
 public:
  CompiledGoals(GoalSpec spec, std::shared_ptr<const scene::BakedScene> scene, GoalLossOptions loss = {});
  std::vector<GoalEval> evaluate(const torch::Tensor& joints) const;
  torch::Tensor total_loss(const torch::Tensor& joints) const;  // weighted sum, [B]
  GoalEval evaluate_one(const Goal& g, const torch::Tensor& joints) const;  // g: one of spec().goals
  const GoalSpec& spec() const { return spec_; }
  const scene::BakedScene* scene() const { return scene_.get(); }

 private:
  GoalSpec spec_;
  std::shared_ptr<const scene::BakedScene> scene_;
  GoalLossOptions loss_;
};

// Reads the spec, bakes its scene (if any) and compiles. `length` > 0 overrides the spec's.
CompiledGoals compile_goals(const std::filesystem::path& spec, int length = 0, int threads = 0, GoalLossOptions loss = {});

// What `maskctl generate` may give instead of, or beside, a goal spec file: a scene YAML or a bare
// mesh (replacing the spec's scene), and quick goals (appended to the spec's).
struct GoalRequest {
  std::filesystem::path spec;         // goal spec YAML; empty: none
  std::filesystem::path scene;        // scene YAML or mesh (.obj/.ply/.off/.stl); empty: the spec's
  std::string units = "m", up_axis = "y";  // of a bare mesh
  std::string prompt;                 // without a spec
  int length = 0;                     // > 0 overrides the spec's; needed without one
  QuickGoals quick;
  int threads = 0;
  GoalLossOptions loss;
};
CompiledGoals compile_goal_request(const GoalRequest& request);

// Distance from points [..., 3] (xz) to the outside of a polygon; 0 inside.
torch::Tensor polygon_outside_distance(const std::vector<std::array<double, 2>>& polygon, const torch::Tensor& points);
// The same, negative inside (minus the distance to the boundary).
torch::Tensor polygon_signed_outside_distance(const std::vector<std::array<double, 2>>& polygon, const torch::Tensor& points);

}  // namespace maskctl::goals
