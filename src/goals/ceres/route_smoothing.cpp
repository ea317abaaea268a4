#include "maskctl/goals/route_smoothing.hpp"

#include <ceres/ceres.h>
#include <ceres/cubic_interpolation.h>

#include <memory>

namespace maskctl::goals {

namespace {

struct Curvature {
  double w;
  template <class T> bool operator()(const T* a, const T* b, const T* c, T* r) const {
    for (int i = 0; i < 2; ++i) r[i] = T(w) * (a[i] - T(2) * b[i] + c[i]);
    return true;
  }
};

struct Fit {
  double w, x, z;
  template <class T> bool operator()(const T* p, T* r) const {
    r[0] = T(w) * (p[0] - T(x));
    r[1] = T(w) * (p[1] - T(z));
    return true;
  }
};

using Interp = ceres::BiCubicInterpolator<ceres::Grid2D<float, 1>>;

struct Clearance {
  const Interp* field;
  const ClearanceMap* map;
  double w, need;
  template <class T> bool operator()(const T* p, T* r) const {
    T c;
    // Grid2D rows are z, columns x.
    field->Evaluate((p[1] - T(map->origin[1])) / T(map->cell), (p[0] - T(map->origin[0])) / T(map->cell), &c);
    const T short_by = T(need) - c;
    r[0] = short_by > T(0) ? T(w) * short_by : T(0);
    return true;
  }
};

}  // namespace

std::vector<std::array<double, 2>> smooth_route(const std::vector<std::array<double, 2>>& points, const ClearanceMap& map,
                                                const SmoothingWeights& w, int iterations) {
  if (iterations == 0 || points.size() < 3) return points;
  std::vector<std::array<double, 2>> p = points;
  ceres::Grid2D<float, 1> grid(map.hard.data(), 0, map.dims[1], 0, map.dims[0]);
  Interp field(grid);
  ceres::Problem problem;
  for (size_t i = 1; i + 1 < p.size(); ++i)
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<Curvature, 2, 2, 2, 2>(new Curvature{std::sqrt(w.curvature)}), nullptr,
                             p[i - 1].data(), p[i].data(), p[i + 1].data());
  for (size_t i = 1; i + 1 < p.size(); ++i) {
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<Fit, 2, 2>(new Fit{std::sqrt(w.fit), points[i][0], points[i][1]}), nullptr,
                             p[i].data());
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<Clearance, 1, 2>(new Clearance{&field, &map, std::sqrt(w.clearance), w.min_clearance}),
                             nullptr, p[i].data());
  }
  problem.SetParameterBlockConstant(p.front().data());
  problem.SetParameterBlockConstant(p.back().data());
  ceres::Solver::Options o;
  o.max_num_iterations = iterations;
  o.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  o.num_threads = 1;
  o.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(o, &problem, &summary);
  return p;
}

}  // namespace maskctl::goals
