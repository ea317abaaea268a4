#pragma once
// R(features) in plain C++ (double precision): the reference backend of the libtorch op in
// recover.hpp (a parity test holds them together), used where libtorch is not linked.
#include "maskctl/skeleton/motion.hpp"

namespace maskctl::features {

// rows x 263 (row-major) -> joints [rows, 22, 3].
JointPositions recover_joints_cpu(const float* features, int rows, int stride = 263);

}  // namespace maskctl::features
