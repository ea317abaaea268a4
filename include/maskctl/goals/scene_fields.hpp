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

// Height at the xz of points [..., 3] -> [...].
torch::Tensor height_lookup(const scene::HeightMap& map, const torch::Tensor& points);

}  // namespace maskctl::goals
