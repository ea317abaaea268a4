#include "maskctl/model/joint_error_sums.hpp"

#include <cmath>

namespace maskctl::model {

void JointErrorSums::add(const torch::Tensor& truth, const torch::Tensor& recon) {
  torch::Tensor e = (truth - recon).norm(2, -1).sum(0).contiguous();  // [22]
  torch::Tensor el = ((truth - truth.narrow(1, 0, 1)) - (recon - recon.narrow(1, 0, 1))).norm(2, -1).sum(0).contiguous();
  for (int k = 0; k < 22; ++k) global[size_t(k)] += e[k].item<double>(), root_aligned[size_t(k)] += el[k].item<double>();
  frames += truth.size(0);
}

static double mean_of(const std::vector<double>& sums, int64_t frames) {
  double s = 0;
  for (double v : sums) s += v;
  return frames > 0 ? 1000 * s / double(frames * int64_t(sums.size())) : std::nan("");
}
double JointErrorSums::mean_mm() const { return mean_of(global, frames); }
double JointErrorSums::root_aligned_mean_mm() const { return mean_of(root_aligned, frames); }

}  // namespace maskctl::model
