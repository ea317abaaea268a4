#include "maskctl/control/snap_to_targets.hpp"

#include <algorithm>
#include <cstdlib>
#include <vector>

namespace maskctl::control {

torch::Tensor snap_to_targets(const torch::Tensor& j, const JointTargets& t, double radius, int spread) {
  if (spread < 0) spread = 0;
  torch::NoGradGuard ng;
  const torch::Tensor near = t.mask & ((j - t.position).norm(2, -1) <= radius);
  if (!near.any().item<bool>()) return j;
  torch::Tensor out = j.detach().clone().contiguous();
  const torch::Tensor d = (t.position - j).contiguous();
  auto o = out.accessor<float, 4>();
  auto dd = d.accessor<float, 4>();
  auto nn = near.accessor<bool, 3>();
  const int64_t B = j.size(0), F = j.size(1);
  for (int64_t b = 0; b < B; ++b)
    for (int64_t k = 0; k < 22; ++k) {
      std::vector<int64_t> keys;
      for (int64_t f = 0; f < F; ++f)
        if (nn[b][f][k]) keys.push_back(f);
      if (keys.empty()) continue;
      size_t next = 0;  // the first key at or after f
      for (int64_t f = 0; f < F; ++f) {
        while (next < keys.size() && keys[next] < f) ++next;
        if (next < keys.size() && keys[next] == f) {
          for (int a = 0; a < 3; ++a) o[b][f][k][a] += dd[b][f][k][a];  // exactly the target
          continue;
        }
        // The nearest snapped frame on each side, weighed by a triangle of half-width spread + 1.
        double w_sum = 0, reach = 0, acc[3] = {0, 0, 0};
        for (int side = 0; side < 2; ++side) {
          if (side == 0 ? next == 0 : next == keys.size()) continue;
          const int64_t key = side == 0 ? keys[next - 1] : keys[next];
          const double w = 1.0 - double(std::llabs(f - key)) / double(spread + 1);
          if (w <= 0) continue;
          w_sum += w, reach = std::max(reach, w);
          for (int a = 0; a < 3; ++a) acc[a] += w * dd[b][key][k][a];
        }
        if (w_sum > 0)
          for (int a = 0; a < 3; ++a) o[b][f][k][a] += float(reach * acc[a] / w_sum);
      }
    }
  return out;
}

}  // namespace maskctl::control
