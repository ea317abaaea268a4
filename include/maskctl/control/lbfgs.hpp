#pragma once
// LBFGS on one tensor with Ceres (ceres::GradientProblemSolver), the loss and its gradient from
// libtorch autograd: the final stage's alternative to AdamW (ControlSchedule::final_solver).
// Ceres works in double; the tensor keeps its own dtype, and every evaluation is one forward (and,
// where Ceres asks for the gradient, one backward) of `f`.
#include <torch/torch.h>

#include <functional>
#include <string>

namespace maskctl::control {

struct LbfgsOptions {
  int max_evaluations = 150;  // loss evaluations (decoder passes), line-search trials included
  int memory = 10;            // LBFGS rank
  std::string Validate() const;
};

struct LbfgsValue {
  torch::Tensor loss;    // scalar, differentiable in x
  bool converged = false;  // precise enough: stop at this point
};

struct LbfgsResult {
  int evaluations = 0, iterations = 0;
  bool converged = false;
  std::string termination;  // Ceres' reason, for reports
};

// Minimises f over x from x's value; x ends at the last accepted point (or the first point at
// which f said converged). Stops early once f converges at an accepted point.
LbfgsResult minimise_lbfgs(torch::Tensor& x, const std::function<LbfgsValue(const torch::Tensor& x)>& f, const LbfgsOptions& options);

}  // namespace maskctl::control
