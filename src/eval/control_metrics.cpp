#include "maskctl/eval/control_metrics.hpp"

#include <algorithm>
#include <numeric>

#include "maskctl/core/error.hpp"

namespace maskctl::eval {

ControlErrors control_errors(const std::vector<double>& e) {
  if (e.empty()) throw Error("control errors: no controlled entry");
  ControlErrors c;
  c.avg = std::accumulate(e.begin(), e.end(), 0.0) / double(e.size());
  c.loc = double(std::count_if(e.begin(), e.end(), [](double d) { return d > 0.5; })) / double(e.size());
  const double worst = *std::max_element(e.begin(), e.end());
  c.traj = worst > 0.5 ? 1 : 0;
  c.traj_20cm = worst > 0.2 ? 1 : 0;
  return c;
}

ControlErrors mean_control_errors(const std::vector<ControlErrors>& per_motion) {
  ControlErrors m;
  for (const auto& c : per_motion) m.avg += c.avg, m.loc += c.loc, m.traj += c.traj, m.traj_20cm += c.traj_20cm;
  const double n = std::max<double>(1, double(per_motion.size()));
  m.avg /= n, m.loc /= n, m.traj /= n, m.traj_20cm /= n;
  return m;
}

}  // namespace maskctl::eval
