#pragma once
// Differentiable scene fields for libtorch: the baked SDF (trilinear, exact gradient) and the
// floor / ceiling height maps (bilinear), as autograd functions over points [..., 3].
#include <torch/torch.h>

#include "maskctl/scene/bake.hpp"
#include "maskctl/scene/signed_distance_grid.hpp"

namespace maskctl::goals {

// Signed distance at points [..., 3] -> [...]; `outside_count` (if given) receives how many
// points lay outside the grid (they get the continuous extension, see signed_distance_grid.hpp).
torch::Tensor sdf_lookup(const scene::SignedDistanceGrid& grid, const torch::Tensor& points, int64_t* outside_count = nullptr);

// sdf_lookup with the same values, whose gradient differs where a point lies inside an obstacle
// (value < 0) and the field's nearest way out leads away from its anchor (`anchors`, broadcast to
// `points`: the frame's pelvis): there it points horizontally toward the anchor. A limb that
// entered a thin wall from the body's side (a hand swinging into a corridor's wall) is nearer the
// far face once it is past the middle, and the plain gradient would push it through; the body
// must leave the way it came. Points within kEscapeMinReach of the anchor keep the plain gradient.
inline constexpr float kEscapeMinReach = 0.05f;  // metres, horizontal
torch::Tensor sdf_lookup_escaping_toward(const scene::SignedDistanceGrid& grid, const torch::Tensor& points, const torch::Tensor& anchors,
                                         int64_t* outside_count = nullptr);

// Height at the xz of points [..., 3] -> [...].
torch::Tensor height_lookup(const scene::HeightMap& map, const torch::Tensor& points);

}  // namespace maskctl::goals
