#pragma once
// Joint-control errors of one motion (METHOD.md 6.1, the OmniControl protocol as MaskControl
// uses it), from the distances e (metres) at its controlled (frame, joint) entries.
#include <vector>

namespace maskctl::eval {

struct ControlErrors {
  double avg = 0;        // Avg. err: mean e
  double loc = 0;        // Loc. err: fraction of entries with e > 0.5 m
  double traj = 0;       // Traj. err: 1 when any entry has e > 0.5 m, else 0
  double traj_20cm = 0;  // the same at 0.2 m
};

// e must be non-empty (a motion without a controlled entry has no control error).
ControlErrors control_errors(const std::vector<double>& e);

// Mean of each field over motions.
ControlErrors mean_control_errors(const std::vector<ControlErrors>& per_motion);

}  // namespace maskctl::eval
