#pragma once
// MaskControl's logits steps for the samples that need them: controlled generation runs the
// cheap schedule first (embeddings only), and the samples whose goals still fail, or whose body is
// implausible, are generated again with ControlSchedule::retry_iterations_per_step logits
// iterations per unmasking step. Each keeps the run closer to its goals: fewer goals failed, then
// a plausible body, then the smaller sum of the failed goals' errors.
#include <functional>
#include <vector>

#include "maskctl/control/controlled_generator.hpp"

namespace maskctl::control {

// The objectives of the given rows of the batch (their targets, references and limits cut to them).
using ObjectivesOfRows = std::function<std::vector<JointObjective>(const std::vector<int64_t>& rows)>;

// Retries the failing rows of `out` (the first run of `reqs` under `schedule`) in one batch and
// keeps, per row, the closer run; a retried row's report counts both runs' iterations and seconds.
// Returns the retry batch's decoder passes (0: nothing retried, or the schedule has no retry).
int retry_failing(ControlledGenerator& generator, const std::vector<model::GenerateRequest>& reqs, const model::GenerateOptions& opt,
                  const ControlSchedule& schedule, const ObjectivesOfRows& objectives_of_rows, std::vector<ControlledMotion>& out);

}  // namespace maskctl::control
