#include "maskctl/scene/bake.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <thread>

#include "maskctl/core/parallel_for.hpp"
#include "maskctl/core/error.hpp"
#include "maskctl/core/printed.hpp"
#include "maskctl/scene/embree_scene.hpp"
#include "maskctl/scene/mesh_check.hpp"
#include "maskctl/scene/winding_number.hpp"

namespace maskctl::scene {
namespace {
constexpr float kInf = std::numeric_limits<float>::infinity();

// 1D squared-distance transform with argmin (Felzenszwalb & Huttenlocher 2012) over positions
// 0..n-1 with cost f (inf = no seed); writes d and the index of the minimising input.
void edt_1d(const float* f, int n, float* d, int* arg, std::vector<int>& v, std::vector<float>& z) {
  v.resize(size_t(n));
  z.resize(size_t(n) + 1);
  int k = -1;
  for (int q = 0; q < n; ++q) {
    if (!std::isfinite(f[q])) continue;
    if (k < 0) {
      k = 0;
      v[0] = q;
      z[0] = -kInf;
      z[1] = kInf;
      continue;
    }
    float s;
    for (;;) {
      int p = v[size_t(k)];
      s = ((f[q] + float(q) * float(q)) - (f[p] + float(p) * float(p))) / (2.0f * float(q - p));
      if (s <= z[size_t(k)] && k > 0) --k;
      else break;
    }
    if (s <= z[size_t(k)]) {  // k == 0 and the new parabola dominates
      v[0] = q;
      z[0] = -kInf;
      z[1] = kInf;
      k = 0;
      continue;
    }
    ++k;
    v[size_t(k)] = q;
    z[size_t(k)] = s;
    z[size_t(k) + 1] = kInf;
  }
  if (k < 0) {
    for (int q = 0; q < n; ++q) d[q] = kInf, arg[q] = -1;
    return;
  }
  int j = 0;
  for (int q = 0; q < n; ++q) {
    while (z[size_t(j) + 1] < float(q)) ++j;
    int p = v[size_t(j)];
    d[q] = float(q - p) * float(q - p) + f[p];
    arg[q] = p;
  }
}
}  // namespace

SignedDistanceGrid sdf_grid_frame(const std::vector<SdfObject>& objects, const BakeOptions& opt) {
  if (objects.empty()) throw Error("SDF bake: scene has no objects");
  if (!(opt.voxel > 0)) throw Error("SDF bake: voxel size must be > 0");
  Box3 box = opt.box;
  if (box.empty()) {
    // The bounds of every object's vertices together (what bounds() of the appended meshes gives).
    box.min = {kInf, kInf, kInf};
    box.max = {-kInf, -kInf, -kInf};
    for (const auto& o : objects) {
      Box3 b = bounds(*o.mesh);
      for (int c = 0; c < 3; ++c) box.min[c] = std::min(box.min[c], b.min[c]), box.max[c] = std::max(box.max[c], b.max[c]);
    }
    for (int c = 0; c < 3; ++c) box.min[c] -= opt.padding, box.max[c] += opt.padding;
  }
  SignedDistanceGrid g;
  g.voxel = opt.voxel;
  size_t total = 1;
  for (int c = 0; c < 3; ++c) {
    g.origin[c] = box.min[c];
    g.dims[c] = std::max(2, int(std::ceil((box.max[c] - box.min[c]) / opt.voxel)) + 1);
    total *= size_t(g.dims[c]);
  }
  if (total > size_t(1) << 31) {
    const std::string extent = printed(double(box.max[0] - box.min[0]), "%.4g") + " x " + printed(double(box.max[1] - box.min[1]), "%.4g") +
                               " x " + printed(double(box.max[2] - box.min[2]), "%.4g") + " m";
    throw Error("SDF bake: grid of " + std::to_string(total) + " voxels is too large: the scene spans " + extent +
                " with padding (an object far from the others, or in other units?); use a larger voxel or 'bounds'");
  }
  return g;
}

SignedDistanceGrid bake_sdf(const std::vector<SdfObject>& objects, const BakeOptions& opt) {
  SignedDistanceGrid g = sdf_grid_frame(objects, opt);
  const int T = thread_count(opt.threads);
  TriangleMesh all;
  for (const auto& o : objects) append(all, *o.mesh);
  const size_t total = size_t(g.dims[0]) * size_t(g.dims[1]) * size_t(g.dims[2]);
  const int nx = g.dims[0], ny = g.dims[1], nz = g.dims[2];
  auto centre = [&](int i, int j, int k) {
    return std::array<float, 3>{g.origin[0] + g.voxel * float(i), g.origin[1] + g.voxel * float(j), g.origin[2] + g.voxel * float(k)};
  };
  // 1. Narrow band, split in z slabs so threads never write the same voxel. A voxel within B
  // voxels of a triangle lies within B voxels of the triangle's bounding sphere, so voxels
  // farther from the sphere are skipped, and so are voxels that already know a surface point
  // nearer than the sphere can offer: on a fine mesh (a scan, triangles smaller than a voxel)
  // most of a triangle's box is culled without computing its closest point.
  std::vector<float> band(total, kInf);
  std::vector<std::array<float, 3>> cp(total);
  const int B = opt.band_voxels;
  const float reach = float(B) * g.voxel;
  const int slabs = std::min(nz, T * 8);
  parallel_for(slabs, T, [&](int s) {
    int k0 = s * nz / slabs, k1 = (s + 1) * nz / slabs;
    for (const auto& f : all.faces) {
      const auto &a = all.vertices[f[0]], &b = all.vertices[f[1]], &c = all.vertices[f[2]];
      int lo[3], hi[3];
      float mid[3], r2 = 0;
      for (int d = 0; d < 3; ++d) {
        float mn = std::min({a[d], b[d], c[d]}), mx = std::max({a[d], b[d], c[d]});
        lo[d] = std::max(0, int(std::floor((mn - g.origin[d]) / g.voxel)) - B);
        hi[d] = std::min(g.dims[d] - 1, int(std::ceil((mx - g.origin[d]) / g.voxel)) + B);
        mid[d] = 0.5f * (mn + mx);
        r2 += 0.25f * (mx - mn) * (mx - mn);
      }
      int ka = std::max(lo[2], k0), kb = std::min(hi[2], k1 - 1);
      if (ka > kb) continue;
      const float r = std::sqrt(r2);  // the box's half diagonal: the sphere holds the triangle
      const float outer2 = (r + reach) * (r + reach);
      for (int k = ka; k <= kb; ++k)
        for (int j = lo[1]; j <= hi[1]; ++j)
          for (int i = lo[0]; i <= hi[0]; ++i) {
            auto p = centre(i, j, k);
            const float e0 = p[0] - mid[0], e1 = p[1] - mid[1], e2 = p[2] - mid[2];
            const float m2 = e0 * e0 + e1 * e1 + e2 * e2;
            if (m2 > outer2) continue;
            size_t id = g.index(i, j, k);
            const float m = std::sqrt(m2);
            if (m > r && (m - r) * (m - r) >= band[id]) continue;  // no point of the sphere is nearer
            auto q = closest_on_triangle(p, a, b, c);
            float d2 = (p[0] - q[0]) * (p[0] - q[0]) + (p[1] - q[1]) * (p[1] - q[1]) + (p[2] - q[2]) * (p[2] - q[2]);
            if (d2 < band[id]) band[id] = d2, cp[id] = q;
          }
    }
  });
  // 2. Nearest band voxel for every voxel: separable EDT carrying the seed index.
  std::vector<float> f(total), d(total);
  std::vector<int> seed(total, -1), arg(total);
  // Seeds are only the voxels within half a voxel diagonal of the surface (a shell that every
  // surface point touches): a thick band would bias the far field towards the surface whose band
  // happens to reach closer, by up to the band's width. Band voxels keep their exact distance.
  const float shell2 = 0.76f * g.voxel * g.voxel;  // (0.87 voxel)^2, a hair over half the diagonal
  for (size_t i = 0; i < total; ++i) {
    const bool s = band[i] <= shell2;
    f[i] = s ? 0.f : kInf;
    seed[i] = s ? int(i) : -1;
  }
  auto pass = [&](int axis) {
    int n = g.dims[axis];
    int lines = int(total / size_t(n));
    parallel_for(T, T, [&](int t) {
      std::vector<float> fin(static_cast<size_t>(n)), dout(static_cast<size_t>(n)), zz;
      std::vector<int> a(static_cast<size_t>(n)), vv, sin(static_cast<size_t>(n));
      for (int l = t; l < lines; l += T) {
        // Line l along `axis`: decompose l into the two other coordinates.
        size_t base, stride;
        if (axis == 0) base = size_t(l) * size_t(nx), stride = 1;
        else if (axis == 1) base = size_t(l / nx) * size_t(nx) * size_t(ny) + size_t(l % nx), stride = size_t(nx);
        else base = size_t(l), stride = size_t(nx) * size_t(ny);
        for (int q = 0; q < n; ++q) fin[size_t(q)] = f[base + size_t(q) * stride], sin[size_t(q)] = seed[base + size_t(q) * stride];
        edt_1d(fin.data(), n, dout.data(), a.data(), vv, zz);
        for (int q = 0; q < n; ++q) {
          d[base + size_t(q) * stride] = dout[size_t(q)];
          arg[base + size_t(q) * stride] = a[size_t(q)] < 0 ? -1 : sin[size_t(a[size_t(q)])];
        }
      }
    });
    std::swap(f, d);
    std::swap(seed, arg);
  };
  pass(0);
  pass(1);
  pass(2);
  g.values.assign(total, 0.f);
  parallel_for(nz, T, [&](int k) {
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        size_t id = g.index(i, j, k);
        if (std::isfinite(band[id])) {
          g.values[id] = std::sqrt(band[id]);
          continue;
        }
        int s = seed[id];
        if (s < 0) {  // no surface inside the grid at all
          g.values[id] = 1e9f;
          continue;
        }
        auto p = centre(i, j, k);
        const auto& q = cp[size_t(s)];
        g.values[id] = std::sqrt((p[0] - q[0]) * (p[0] - q[0]) + (p[1] - q[1]) * (p[1] - q[1]) + (p[2] - q[2]) * (p[2] - q[2]));
      }
  });
  // 3. Sign. The voxels of a box, clamped to the grid: false when the box misses the grid.
  auto voxel_range = [&](const Box3& b, int lo[3], int hi[3]) {
    for (int c = 0; c < 3; ++c) {
      lo[c] = std::max(0, int(std::floor((b.min[c] - g.origin[c]) / g.voxel)));
      hi[c] = std::min(g.dims[c] - 1, int(std::ceil((b.max[c] - g.origin[c]) / g.voxel)));
    }
    return hi[0] >= lo[0] && hi[1] >= lo[1] && hi[2] >= lo[2];
  };
  // Each object's connected parts and whether each is watertight, found once for both passes.
  struct Part {
    TriangleMesh mesh;
    bool watertight;
  };
  std::vector<std::vector<Part>> parts(objects.size());
  std::vector<bool> parts_found(objects.size(), false);
  auto parts_of = [&](size_t o) -> const std::vector<Part>& {
    if (!parts_found[o]) {
      for (auto& m : connected_components(*objects[o].mesh)) {
        const bool w = is_watertight(m);
        parts[o].push_back({std::move(m), w});
      }
      parts_found[o] = true;
    }
    return parts[o];
  };
  // Parity of crossings along +y columns, per closed object.
  if (opt.sign == SignMethod::kRayParity) {
    std::vector<uint8_t> inside(total, 0);
    // Per connected component: overlapping closed parts (chair legs under a seat) would
    // cancel each other's crossings if scanned together.
    for (size_t oi = 0; oi < objects.size(); ++oi) {
      for (const auto& part : parts_of(oi)) {
        // A watertight part of an open object (overlapping boxes) has an exact parity too.
        if (!objects[oi].closed && !part.watertight) continue;
        EmbreeScene es(part.mesh);
        Box3 pb = bounds(part.mesh);
        pb.min[1] = g.origin[1], pb.max[1] = g.origin[1];  // whole columns: only x and z bound them
        int lo[3], hi[3];
        if (!voxel_range(pb, lo, hi)) continue;
        const int i0 = lo[0], i1 = hi[0], k0 = lo[2], k1 = hi[2];
        parallel_for(k1 - k0 + 1, T, [&](int kk) {
          int k = k0 + kk;
          for (int i = i0; i <= i1; ++i) {
            // Slightly perturbed column so rays do not run along mesh edges.
            std::array<float, 3> start = centre(i, 0, k);
            start[0] += 1.3e-4f * g.voxel;
            start[2] += 0.7e-4f * g.voxel;
            start[1] -= 1.0f;
            auto hits = es.all_hits(start, {0, 1, 0});
            size_t h = 0;
            for (int j = 0; j < ny; ++j) {
              float y = 1.0f + g.voxel * float(j);
              while (h < hits.size() && hits[h] < y) ++h;
              if (h % 2 == 1) inside[g.index(i, j, k)] = 1;
            }
          }
        });
      }
    }
    for (size_t i = 0; i < total; ++i)
      if (inside[i]) g.values[i] = -g.values[i];
  } else if (opt.sign == SignMethod::kCgalSide) {
    // CGAL's Side_of_triangle_mesh per closed object, over the voxels of its bounding box only.
    std::vector<uint8_t> inside(total, 0);
    for (const auto& o : objects) {
      if (!o.closed) continue;
      CgalReference ref(*o.mesh);
      int lo[3], hi[3];
      if (!voxel_range(bounds(*o.mesh), lo, hi)) continue;
      parallel_for(hi[2] - lo[2] + 1, T, [&](int kk) {
        int k = lo[2] + kk;
        for (int j = lo[1]; j <= hi[1]; ++j)
          for (int i = lo[0]; i <= hi[0]; ++i) {
            auto p = centre(i, j, k);
            if (ref.inside({p[0], p[1], p[2]})) inside[g.index(i, j, k)] = 1;
          }
      });
    }
    for (size_t i = 0; i < total; ++i)
      if (inside[i]) g.values[i] = -g.values[i];
  }
  // Open parts (scans with holes, soups CGAL could not close) have no parity; their sign is the
  // generalised winding number (METHOD.md 7.1), per connected part, over each part's box. Every
  // voxel within 4 voxels of a surface gets its own w; farther ones take the sign of the nearest
  // sample of a 4-voxel lattice (the sign varies slowly there, and 64x fewer queries).
  if (opt.sign != SignMethod::kNone) {
    std::vector<uint8_t> inside(total, 0);
    constexpr int kStride = 4;
    for (size_t oi = 0; oi < objects.size(); ++oi) {
      if (objects[oi].closed && opt.sign != SignMethod::kWindingNumber) continue;
      for (const auto& part : parts_of(oi)) {
        if (opt.sign == SignMethod::kRayParity && part.watertight) continue;  // signed by parity above
        WindingNumber wn(part.mesh);
        if (wn.encloses_nothing()) continue;  // a plane or a wall panel: no inside to sign
        int lo[3], hi[3];
        if (!voxel_range(bounds(part.mesh), lo, hi)) continue;
        const int cn[3] = {(hi[0] - lo[0]) / kStride + 1, (hi[1] - lo[1]) / kStride + 1, (hi[2] - lo[2]) / kStride + 1};
        std::vector<uint8_t> coarse(size_t(cn[0]) * size_t(cn[1]) * size_t(cn[2]), 0);
        parallel_for(cn[2], T, [&](int ck) {
          for (int cj = 0; cj < cn[1]; ++cj)
            for (int ci = 0; ci < cn[0]; ++ci)
              coarse[(size_t(ck) * size_t(cn[1]) + size_t(cj)) * size_t(cn[0]) + size_t(ci)] =
                  wn.inside(centre(lo[0] + ci * kStride, lo[1] + cj * kStride, lo[2] + ck * kStride));
        });
        const float band = float(kStride) * g.voxel;
        parallel_for(hi[2] - lo[2] + 1, T, [&](int kk) {
          const int k = lo[2] + kk;
          for (int j = lo[1]; j <= hi[1]; ++j)
            for (int i = lo[0]; i <= hi[0]; ++i) {
              const size_t id = g.index(i, j, k);
              bool in;
              if (std::abs(g.values[id]) < band) {
                in = wn.inside(centre(i, j, k));
              } else {
                auto nearest = [&](int v, int l, int n) { return std::clamp((v - l + kStride / 2) / kStride, 0, n - 1); };
                in = coarse[(size_t(nearest(k, lo[2], cn[2])) * size_t(cn[1]) + size_t(nearest(j, lo[1], cn[1]))) * size_t(cn[0]) +
                            size_t(nearest(i, lo[0], cn[0]))];
              }
              if (in) inside[id] = 1;
            }
        });
      }
    }
    for (size_t i = 0; i < total; ++i)
      if (inside[i] && g.values[i] > 0) g.values[i] = -g.values[i];
  }
  return g;
}

float HeightMap::lookup(float x, float z, float* dx, float* dz) const {
  float u = std::clamp((x - origin[0]) / cell, 0.f, float(dims[0] - 1)), v = std::clamp((z - origin[1]) / cell, 0.f, float(dims[1] - 1));
  bool cu = (x - origin[0]) / cell != u, cv = (z - origin[1]) / cell != v;
  int i = std::min(int(u), dims[0] - 2), j = std::min(int(v), dims[1] - 2);
  i = std::max(i, 0), j = std::max(j, 0);
  float s = u - float(i), t = v - float(j);
  auto at = [&](int a, int b) { return values[size_t(b) * size_t(dims[0]) + size_t(a)]; };
  float a = at(i, j), b = at(i + 1, j), c = at(i, j + 1), d = at(i + 1, j + 1);
  if (dx) *dx = cu ? 0.f : ((1 - t) * (b - a) + t * (d - c)) / cell;
  if (dz) *dz = cv ? 0.f : ((1 - s) * (c - a) + s * (d - b)) / cell;
  return (1 - t) * ((1 - s) * a + s * b) + t * ((1 - s) * c + s * d);
}

static HeightMap bake_height(const EmbreeScene& es, const Box3& box, float cell, float probe_y, float none, int threads, bool up) {
  HeightMap h;
  h.cell = cell;
  h.origin = {box.min[0], box.min[2]};
  h.dims = {std::max(2, int(std::ceil((box.max[0] - box.min[0]) / cell)) + 1), std::max(2, int(std::ceil((box.max[2] - box.min[2]) / cell)) + 1)};
  h.values.assign(size_t(h.dims[0]) * size_t(h.dims[1]), none);
  parallel_for(h.dims[1], thread_count(threads), [&](int j) {
    for (int i = 0; i < h.dims[0]; ++i) {
      std::array<float, 3> o{h.origin[0] + cell * float(i), probe_y, h.origin[1] + cell * float(j)};
      float t = es.ray(o, {0, up ? 1.f : -1.f, 0});
      if (std::isfinite(t)) h.values[size_t(j) * size_t(h.dims[0]) + size_t(i)] = probe_y + (up ? t : -t);
    }
  });
  return h;
}

HeightMap bake_floor(const EmbreeScene& es, const Box3& box, float cell, float probe_y, float default_floor, int threads) {
  return bake_height(es, box, cell, probe_y, default_floor, threads, false);
}

HeightMap bake_ceiling(const EmbreeScene& es, const Box3& box, float cell, float probe_y, float none_value, int threads) {
  return bake_height(es, box, cell, probe_y, none_value, threads, true);
}

}  // namespace maskctl::scene
