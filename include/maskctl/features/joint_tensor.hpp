#pragma once
// Joint positions between the plain-data form (skeleton/motion.hpp) and a libtorch tensor
// [T, J, 3] float32, for the evaluation and generation code that decodes with libtorch.
#include <torch/torch.h>

#include "maskctl/skeleton/motion.hpp"

namespace maskctl::features {

// j: [T, J, 3] of any float layout (made contiguous float32 first); a copy, not a view.
JointPositions joints_from_tensor(const torch::Tensor& j, float fps = kMotionFps);
// The other way: [T, J, 3] float32, a copy.
torch::Tensor joints_to_tensor(const JointPositions& j);

}  // namespace maskctl::features
