#pragma once
// Whether joints a user hands in look like maskctl's: metres and Y up. A file in centimetres or
// Z up reads without error and then scores every goal wrongly (a region error of 81 m), so the
// readers say what the body looks like instead.
#include <string>
#include <vector>

#include "maskctl/skeleton/motion.hpp"

namespace maskctl {

// One sentence per doubt, empty when the body is about 0.47 m from pelvis to head (SMPL-22's,
// within a factor of two either way) and that direction points up +Y on average.
std::vector<std::string> joints_plausibility_warnings(const JointPositions& joints);

}  // namespace maskctl
