#include "maskctl/goals/scene_fields.hpp"

#include <ATen/Parallel.h>

#include <atomic>

namespace maskctl::goals {
using torch::autograd::AutogradContext;
using torch::autograd::variable_list;

namespace {
// Forward computes values and gradients in one pass; backward scales the stored gradient.
// The point gradient of a field saved in forward ([n, 3]) times the incoming gradient ([...]).
torch::Tensor scaled_point_gradient(AutogradContext* ctx, const torch::Tensor& incoming) {
  torch::Tensor grad = ctx->get_saved_variables()[0];
  auto shape = incoming.sizes().vec();
  shape.push_back(3);
  return (grad * incoming.reshape({-1, 1}).to(torch::kFloat)).view(shape).to(incoming.scalar_type());
}

// Values of a field at points [..., 3] -> [...], with the field's gradient saved for backward.
torch::Tensor field_output(AutogradContext* ctx, const torch::Tensor& pts, const torch::Tensor& val, const torch::Tensor& grad) {
  ctx->save_for_backward({grad});
  auto shape = pts.sizes().vec();
  shape.pop_back();
  return val.view(shape).to(pts.scalar_type());
}

// Inside an obstacle whose nearest way out leads away from the anchor (a limb in a thin wall,
// nearer its far face than its near one), the gradient points horizontally toward the anchor.
void escape_toward(const torch::Tensor& p, const torch::Tensor& anchors, const torch::Tensor& val, torch::Tensor& grad) {
  torch::Tensor toward = anchors.to(torch::kFloat).expand(p.sizes()).reshape({-1, 3}) - p.reshape({-1, 3});
  toward.select(1, 1).zero_();
  torch::Tensor len = toward.norm(2, 1, true);
  toward = toward / len.clamp_min(1e-6);
  torch::Tensor flip = (val < 0) & ((grad * toward).sum(1) < 0) & (len.squeeze(1) > kEscapeMinReach);
  grad = torch::where(flip.unsqueeze(1), toward, grad);
}

struct SdfFn : public torch::autograd::Function<SdfFn> {
  // `anchors` (may be null): a non-tensor argument, so that none needs defining for plain lookups.
  static torch::Tensor forward(AutogradContext* ctx, torch::Tensor pts, const scene::SignedDistanceGrid* grid, int64_t* outside,
                               const torch::Tensor* anchors) {
    torch::Tensor p = pts.to(torch::kFloat).contiguous();
    const int64_t n = p.numel() / 3;
    torch::Tensor val = torch::empty({n});
    torch::Tensor grad = torch::empty({n, 3});
    const float* pp = p.data_ptr<float>();
    float* vv = val.data_ptr<float>();
    float* gg = grad.data_ptr<float>();
    std::atomic<int64_t> out{0};
    at::parallel_for(0, n, 4096, [&](int64_t b, int64_t e) { out += grid->lookup_many(pp + 3 * b, e - b, vv + b, gg + 3 * b); });
    if (outside) *outside = out;
    if (anchors) escape_toward(p, *anchors, val, grad);
    return field_output(ctx, pts, val, grad);
  }
  static variable_list backward(AutogradContext* ctx, variable_list g) {
    return {scaled_point_gradient(ctx, g[0]), torch::Tensor(), torch::Tensor(), torch::Tensor()};
  }
};

struct HeightFn : public torch::autograd::Function<HeightFn> {
  static torch::Tensor forward(AutogradContext* ctx, torch::Tensor pts, const scene::HeightMap* map) {
    torch::Tensor p = pts.to(torch::kFloat).contiguous();
    const int64_t n = p.numel() / 3;
    torch::Tensor val = torch::empty({n}), grad = torch::zeros({n, 3});
    const float* pp = p.data_ptr<float>();
    float* vv = val.data_ptr<float>();
    float* gg = grad.data_ptr<float>();
    for (int64_t i = 0; i < n; ++i) vv[i] = map->lookup(pp[3 * i], pp[3 * i + 2], gg + 3 * i, gg + 3 * i + 2);
    return field_output(ctx, pts, val, grad);
  }
  static variable_list backward(AutogradContext* ctx, variable_list g) { return {scaled_point_gradient(ctx, g[0]), torch::Tensor()}; }
};
}  // namespace

torch::Tensor sdf_lookup(const scene::SignedDistanceGrid& grid, const torch::Tensor& points, int64_t* outside_count) {
  return SdfFn::apply(points, &grid, outside_count, static_cast<const torch::Tensor*>(nullptr));
}

torch::Tensor sdf_lookup_escaping_toward(const scene::SignedDistanceGrid& grid, const torch::Tensor& points, const torch::Tensor& anchors,
                                         int64_t* outside_count) {
  const torch::Tensor a = anchors.detach();
  return SdfFn::apply(points, &grid, outside_count, &a);
}

torch::Tensor height_lookup(const scene::HeightMap& map, const torch::Tensor& points) { return HeightFn::apply(points, &map); }

}  // namespace maskctl::goals
