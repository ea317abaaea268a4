#include "maskctl/scene/embree_scene.hpp"

#include <embree3/rtcore.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "maskctl/core/error.hpp"

namespace maskctl::scene {
using V3 = std::array<float, 3>;

static V3 sub(const V3& a, const V3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
static float dot(const V3& a, const V3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
static V3 madd(const V3& a, float s, const V3& b) { return {a[0] + s * b[0], a[1] + s * b[1], a[2] + s * b[2]}; }

V3 closest_on_triangle(const V3& p, const V3& a, const V3& b, const V3& c) {
  V3 ab = sub(b, a), ac = sub(c, a), ap = sub(p, a);
  float d1 = dot(ab, ap), d2 = dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return a;
  V3 bp = sub(p, b);
  float d3 = dot(ab, bp), d4 = dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return b;
  float vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return madd(a, d1 / (d1 - d3), ab);
  V3 cp = sub(p, c);
  float d5 = dot(ab, cp), d6 = dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return c;
  float vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return madd(a, d2 / (d2 - d6), ac);
  float va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return madd(b, (d4 - d3) / ((d4 - d3) + (d5 - d6)), sub(c, b));
  float denom = 1.0f / (va + vb + vc);
  float v = vb * denom, w = vc * denom;
  return madd(madd(a, v, ab), w, ac);
}

struct EmbreeScene::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
};

namespace {
struct QueryState {
  const TriangleMesh* mesh;
  V3 p;
  ClosestPoint best;
};

bool point_query_cb(RTCPointQueryFunctionArguments* args) {
  auto* st = static_cast<QueryState*>(args->userPtr);
  const auto& f = st->mesh->faces[args->primID];
  V3 q = closest_on_triangle(st->p, st->mesh->vertices[f[0]], st->mesh->vertices[f[1]], st->mesh->vertices[f[2]]);
  V3 d = sub(q, st->p);
  float dist = std::sqrt(dot(d, d));
  if (dist < args->query->radius) {
    args->query->radius = dist;
    st->best = {dist, q, args->primID};
    return true;
  }
  return false;
}
}  // namespace

EmbreeScene::EmbreeScene(const TriangleMesh& mesh) : impl_(std::make_unique<Impl>()), mesh_(mesh) {
  if (mesh.faces.empty()) throw Error("Embree scene: mesh has no triangles");
  impl_->device = rtcNewDevice(nullptr);
  if (!impl_->device) throw Error("Embree: cannot create device");
  impl_->scene = rtcNewScene(impl_->device);
  rtcSetSceneBuildQuality(impl_->scene, RTC_BUILD_QUALITY_HIGH);
  RTCGeometry g = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), mesh.vertices.size()));
  auto* idx = static_cast<uint32_t*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(uint32_t), mesh.faces.size()));
  for (size_t i = 0; i < mesh.vertices.size(); ++i)
    for (int c = 0; c < 3; ++c) v[3 * i + size_t(c)] = mesh.vertices[i][size_t(c)];
  for (size_t i = 0; i < mesh.faces.size(); ++i)
    for (int c = 0; c < 3; ++c) {
      if (mesh.faces[i][size_t(c)] >= mesh.vertices.size()) {
        rtcReleaseGeometry(g);
        throw Error("Embree scene: face " + std::to_string(i) + " references a missing vertex");
      }
      idx[3 * i + size_t(c)] = mesh.faces[i][size_t(c)];
    }
  rtcCommitGeometry(g);
  rtcAttachGeometry(impl_->scene, g);
  rtcReleaseGeometry(g);
  rtcCommitScene(impl_->scene);
}

EmbreeScene::~EmbreeScene() {
  if (impl_->scene) rtcReleaseScene(impl_->scene);
  if (impl_->device) rtcReleaseDevice(impl_->device);
}

// Embree asserts (aborts) on a ray or query that is not finite: refused here, for every caller.
static void require_finite(const V3& a, const char* what) {
  if (!std::isfinite(a[0]) || !std::isfinite(a[1]) || !std::isfinite(a[2]))
    throw Error(std::string("scene query: ") + what + " is not finite");
}

ClosestPoint EmbreeScene::closest(const V3& p, float max_radius) const {
  require_finite(p, "the point");
  RTCPointQuery q;
  q.x = p[0], q.y = p[1], q.z = p[2], q.time = 0;
  q.radius = max_radius > 0 ? max_radius : std::numeric_limits<float>::infinity();
  RTCPointQueryContext ctx;
  rtcInitPointQueryContext(&ctx);
  QueryState st{&mesh_, p, {std::numeric_limits<float>::infinity(), {0, 0, 0}, 0}};
  rtcPointQuery(impl_->scene, &q, &ctx, point_query_cb, &st);
  return st.best;
}

float EmbreeScene::ray(const V3& o, const V3& d, float tmax) const {
  require_finite(o, "the ray's origin");
  require_finite(d, "the ray's direction");
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRayHit rh{};
  rh.ray.org_x = o[0], rh.ray.org_y = o[1], rh.ray.org_z = o[2];
  rh.ray.dir_x = d[0], rh.ray.dir_y = d[1], rh.ray.dir_z = d[2];
  rh.ray.tnear = 0, rh.ray.tfar = tmax, rh.ray.mask = 0xFFFFFFFFu, rh.ray.flags = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(impl_->scene, &ctx, &rh);
  return rh.hit.geomID == RTC_INVALID_GEOMETRY_ID ? std::numeric_limits<float>::infinity() : rh.ray.tfar;
}

std::vector<float> EmbreeScene::all_hits(const V3& o, const V3& d, float tmax) const {
  std::vector<float> hits;
  float t0 = 0;
  for (int guard = 0; guard < 100000; ++guard) {
    V3 start = madd(o, t0, d);
    float t = ray(start, d, tmax - t0);
    if (!std::isfinite(t)) break;
    hits.push_back(t0 + t);
    // Step past the hit by a tiny relative epsilon so coplanar duplicates count once.
    t0 += t + 1e-5f * std::max(1.0f, t0 + t);
  }
  return hits;
}

bool EmbreeScene::inside_parity(const V3& p) const {
  int votes = 0;
  // Slightly tilted axes: exact axis directions graze the edges of axis-aligned boxes.
  const V3 dirs[3] = {{0.99999f, 0.0031f, 0.0017f}, {0.0023f, 0.99999f, 0.0041f}, {0.0037f, 0.0013f, 0.99999f}};
  for (const auto& d : dirs) votes += int(all_hits(p, d).size() % 2);
  return votes >= 2;
}

}  // namespace maskctl::scene
