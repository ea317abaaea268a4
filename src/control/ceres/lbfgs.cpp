#include "maskctl/control/lbfgs.hpp"

#include <ceres/ceres.h>

#include <vector>

#include "maskctl/core/error.hpp"

namespace maskctl::control {

std::string LbfgsOptions::Validate() const {
  if (max_evaluations < 1 || max_evaluations > 1000000) return "LBFGS evaluations must be in 1..1000000";
  if (memory < 1 || memory > 100) return "LBFGS memory must be in 1..100";
  return "";
}

namespace {

// The tensor as Ceres sees it: a flat double vector, copied in and out at every evaluation.
class TorchFunction final : public ceres::FirstOrderFunction {
 public:
  TorchFunction(const torch::Tensor& like, const std::function<LbfgsValue(const torch::Tensor&)>& f) : like_(like), f_(f) {}
  bool Evaluate(const double* p, double* cost, double* gradient) const override {
    torch::Tensor x = torch::from_blob(const_cast<double*>(p), like_.sizes(), torch::kDouble).to(like_.dtype()).requires_grad_(gradient != nullptr);
    torch::AutoGradMode grad(gradient != nullptr);
    LbfgsValue v = f_(x);
    ++evaluations;
    *cost = v.loss.item<double>();
    last_converged = v.converged;
    last_point.assign(p, p + NumParameters());
    if (converged_point.empty() && v.converged) converged_point = last_point;
    if (gradient) {
      v.loss.backward();
      torch::Tensor g = x.grad().defined() ? x.grad().to(torch::kDouble).contiguous() : torch::zeros(like_.sizes(), torch::kDouble);
      std::copy(g.data_ptr<double>(), g.data_ptr<double>() + NumParameters(), gradient);
    }
    return std::isfinite(*cost);
  }
  int NumParameters() const override { return int(like_.numel()); }

  mutable int evaluations = 0;
  mutable bool last_converged = false;
  mutable std::vector<double> last_point, converged_point;

 private:
  torch::Tensor like_;
  const std::function<LbfgsValue(const torch::Tensor&)>& f_;
};

// After every accepted step: stop once the point converged or the evaluations are spent.
class StopWhen final : public ceres::IterationCallback {
 public:
  StopWhen(const TorchFunction& f, int max_evaluations) : f_(f), max_(max_evaluations) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary&) override {
    if (!f_.converged_point.empty()) return ceres::SOLVER_TERMINATE_SUCCESSFULLY;
    // Not SOLVER_ABORT: Ceres then leaves the parameters at the start.
    return f_.evaluations >= max_ ? ceres::SOLVER_TERMINATE_SUCCESSFULLY : ceres::SOLVER_CONTINUE;
  }

 private:
  const TorchFunction& f_;
  int max_;
};

}  // namespace

LbfgsResult minimise_lbfgs(torch::Tensor& x, const std::function<LbfgsValue(const torch::Tensor&)>& f, const LbfgsOptions& options) {
  if (auto why = options.Validate(); !why.empty()) throw Error("lbfgs: " + why);
  const torch::Tensor start = x.detach().to(torch::kDouble).contiguous();
  std::vector<double> p(start.data_ptr<double>(), start.data_ptr<double>() + start.numel());
  auto* fn = new TorchFunction(x.detach(), f);  // owned by the problem
  ceres::GradientProblem problem(fn);
  ceres::GradientProblemSolver::Options o;
  o.line_search_direction_type = ceres::LBFGS;
  o.max_lbfgs_rank = options.memory;
  o.max_num_iterations = options.max_evaluations;
  o.logging_type = ceres::SILENT;
  o.minimizer_progress_to_stdout = false;
  StopWhen stop(*fn, options.max_evaluations);
  o.callbacks.push_back(&stop);
  ceres::GradientProblemSolver::Summary summary;
  ceres::Solve(o, problem, p.data(), &summary);
  // `p` holds the solver's last accepted point; a converged point seen in a line search wins.
  const std::vector<double>& best = fn->converged_point.empty() ? p : fn->converged_point;
  torch::Tensor out = torch::from_blob(const_cast<double*>(best.data()), x.sizes(), torch::kDouble).to(x.dtype()).clone();
  LbfgsResult r;
  r.evaluations = fn->evaluations;
  r.iterations = int(summary.iterations.size());
  r.converged = !fn->converged_point.empty();
  r.termination = summary.message;
  x = out;
  return r;
}

}  // namespace maskctl::control
