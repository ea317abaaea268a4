#pragma once
// A 1-D Gaussian filter with 'nearest' edges (the ends repeat), as scipy.ndimage.gaussian_filter1d,
// over `radius` samples either side. Used by the HumanML3D facing (features/humanml3d.cpp,
// radius 4 sigma) and the foot lock's offsets (skeleton/foot_lock.cpp, radius 3 sigma).
#include <algorithm>
#include <cmath>
#include <vector>

namespace maskctl {

// T: anything with T * double and T + T (double, Eigen vectors); `zero` is T's zero.
template <class T> std::vector<T> gaussian_filter(const std::vector<T>& x, double sigma, int radius, const T& zero) {
  if (sigma <= 0 || x.empty()) return x;
  std::vector<double> w(size_t(2 * radius + 1));
  double sum = 0;
  for (int i = -radius; i <= radius; ++i) sum += w[size_t(i + radius)] = std::exp(-0.5 * i * i / (sigma * sigma));
  const int n = int(x.size());
  std::vector<T> y(x.size(), zero);
  for (int t = 0; t < n; ++t)
    for (int i = -radius; i <= radius; ++i) y[size_t(t)] += w[size_t(i + radius)] / sum * x[size_t(std::clamp(t + i, 0, n - 1))];
  return y;
}

}  // namespace maskctl
