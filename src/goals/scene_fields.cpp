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

struct SdfFn : public torch::autograd::Function<SdfFn> {
  static torch::Tensor forward(AutogradContext* ctx, torch::Tensor pts, const scene::SignedDistanceGrid* grid, int64_t* outside) {
    torch::Tensor p = pts.to(torch::kFloat).contiguous();
    const int64_t n = p.numel() / 3;
    torch::Tensor val = torch::empty({n});
    torch::Tensor grad = torch::empty({n, 3});
    const float* pp = p.data_ptr<float>();
    float* vv = val.data_ptr<float>();
    float* gg = grad.data_ptr<float>();
    std::atomic<int64_t> out{0};
    at::parallel_for(0, n, 4096, [&](int64_t b, int64_t e) {
      int64_t local = 0;
      for (int64_t i = b; i < e; ++i) local += grid->lookup(pp + 3 * i, vv + i, gg + 3 * i);
      out += local;
    });
    if (outside) *outside = out;
    return field_output(ctx, pts, val, grad);
  }
  static variable_list backward(AutogradContext* ctx, variable_list g) {
    return {scaled_point_gradient(ctx, g[0]), torch::Tensor(), torch::Tensor()};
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
  return SdfFn::apply(points, &grid, outside_count);
}

torch::Tensor height_lookup(const scene::HeightMap& map, const torch::Tensor& points) { return HeightFn::apply(points, &map); }

}  // namespace maskctl::goals
