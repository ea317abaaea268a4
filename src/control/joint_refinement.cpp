#include "maskctl/control/joint_refinement.hpp"

#include <cmath>

#include "maskctl/control/body_prior.hpp"

namespace maskctl::control {

std::string JointRefinementJob::Validate() const {
  if (iterations < 0 || iterations > 100000 || rounds < 0 || rounds > 100) return "joint refinement iterations must be in 0..100000 and rounds in 0..100";
  if (!(lr > 0 && std::isfinite(lr))) return "the joint refinement learning rate must be positive";
  for (double w : {bone_weight, smooth_weight, stay_weight})
    if (!(w >= 0 && std::isfinite(w))) return "the joint refinement weights must be >= 0";
  return "";
}

JointRefinementJob::Result JointRefinementJob::Run(const torch::Tensor& joints, const torch::Tensor& rows,
                                                   const std::vector<JointObjective>& goals) const {
  Result r{joints.detach().clone(), 0};
  if (iterations == 0 || goals.empty() || !rows.any().item<bool>()) return r;
  const torch::Tensor idx = rows.nonzero().view({-1});
  const torch::Tensor start = joints.detach().index_select(0, idx);
  const int64_t T = start.size(1);
  const torch::Tensor len0 = bone_lengths(start);  // [b, T, 21]: each frame keeps its own lengths
  torch::AutoGradMode grad(true);
  torch::Tensor delta = torch::zeros_like(start).requires_grad_(true);
  torch::optim::Adam adam({delta}, torch::optim::AdamOptions(lr).betas({0.9, 0.99}));
  // The goals' rows are the batch's: refined samples are scattered into a copy of all of them.
  const torch::Tensor base = joints.detach();
  for (int it = 0; it < iterations; ++it) {
    torch::Tensor moved = start + delta;
    torch::Tensor all = base.index_copy(0, idx, moved);
    CombinedValue v = evaluate_all(goals, all);
    // Not at convergence but once settled: the fit after this moves joints by millimetres, so the
    // one-sided goals go on to their solve margin (loss 0) inside the bound. A waypoint's distance
    // stays positive to the end: waiting for its loss to reach 0 ran the obstacle course's
    // refinement to its cap, 600 steps, where it had converged in 50.
    const torch::Tensor goal_loss = v.loss.index_select(0, idx);
    if (v.settled.index_select(0, idx).all().item<bool>()) break;
    // Each term sums over bones or joints and averages over samples and frames: one bone 1 cm
    // off on every frame costs bone_weight x 1e-4, however many others hold.
    auto per_frame = [](const torch::Tensor& sq) { return sq.sum({-1}).mean(); };
    torch::Tensor dl = bone_lengths(moved) - len0;
    torch::Tensor loss = goal_loss.sum() + bone_weight * per_frame(dl * dl) + stay_weight * per_frame((delta * delta).sum(-1));
    if (T >= 3) {
      torch::Tensor acc = delta.narrow(1, 2, T - 2) - 2 * delta.narrow(1, 1, T - 2) + delta.narrow(1, 0, T - 2);
      loss = loss + smooth_weight * per_frame((acc * acc).sum(-1));
    }
    adam.zero_grad();
    loss.backward();
    adam.step();
    ++r.iterations;
  }
  torch::NoGradGuard ng;
  r.joints = base.index_copy(0, idx, start + delta.detach());
  return r;
}

}  // namespace maskctl::control
