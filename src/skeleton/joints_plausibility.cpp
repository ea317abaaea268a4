#include "maskctl/skeleton/joints_plausibility.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "maskctl/core/printed.hpp"
#include "maskctl/skeleton/smpl22.hpp"

namespace maskctl {

namespace {
// Pelvis to head of the data's bodies (the capture's median is 0.47 m).
constexpr double kPelvisToHead = 0.47;

}  // namespace

std::vector<std::string> joints_plausibility_warnings(const JointPositions& j) {
  std::vector<std::string> out;
  if (j.frames < 1 || j.joints != smpl22::kJoints) return out;
  std::vector<double> lengths;
  std::array<double, 3> up{0, 0, 0};
  for (int t = 0; t < j.frames; ++t) {
    const float *p = j.at(t, smpl22::kPelvis), *h = j.at(t, smpl22::kHead);
    const double d[3] = {h[0] - p[0], h[1] - p[1], h[2] - p[2]};
    const double n = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    lengths.push_back(n);
    if (n > 0)
      for (int c = 0; c < 3; ++c) up[size_t(c)] += d[c] / n;
  }
  std::nth_element(lengths.begin(), lengths.begin() + long(lengths.size() / 2), lengths.end());
  const double median = lengths[lengths.size() / 2];
  if (median == 0) {
    out.push_back("pelvis and head are at one point: the joints hold no body");
    return out;
  }
  const double ratio = median / kPelvisToHead;
  if (ratio > 2 || ratio < 0.5) {
    std::string w = "pelvis to head is " + printed(median, "%.3g") + " in the file's units (median), a body's is about " +
                    printed(kPelvisToHead, "%.2f") + " m: ";
    // 0.47 m is 18.5 in, 47 cm, 470 mm.
    if (ratio > 25 && ratio <= 60) w += "the joints look like inches (metres expected: multiply by 0.0254)";
    else if (ratio > 60 && ratio <= 300) w += "the joints look like centimetres (metres expected: divide by 100)";
    else if (ratio > 300 && ratio <= 3000) w += "the joints look like millimetres (metres expected: divide by 1000)";
    else w += "metres expected";
    out.push_back(w);
  }
  const double norm = std::sqrt(up[0] * up[0] + up[1] * up[1] + up[2] * up[2]);
  if (norm > 0.5 * j.frames) {  // a consistent direction (not a body tumbling about)
    const int axis = std::abs(up[0]) > std::abs(up[1]) && std::abs(up[0]) > std::abs(up[2]) ? 0 : std::abs(up[2]) > std::abs(up[1]) ? 2 : 1;
    const bool down = up[size_t(axis)] < 0;
    if (axis != 1 || down) {
      const char* names[] = {"x", "y", "z"};
      std::string w = std::string("pelvis to head points ") + (down ? "-" : "+") + names[axis] + " on average: Y up expected";
      if (axis == 2 && !down) w += " (a Z-up file: (x, y, z) -> (x, z, -y))";
      out.push_back(w);
    }
  }
  return out;
}

}  // namespace maskctl
