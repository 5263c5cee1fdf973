// BVH closest-hit and any-hit (cl/bvh_query.cl) against brute force on 100k random
// rays: over both Cornell scenes and a 100k-triangle generated soup. The brute force
// runs in OpenCL with the same watertight test, so the tolerance only has to absorb
// exact ties (two triangles at the same distance, e.g. a shared edge); a second,
// independent check in double precision on the host validates the triangle test.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "host/opencl/cl_context.h"
#include "host/opencl/cl_scene.h"
#include "host/scene/scene.h"
#include "tests/test_scenes.h"

namespace rg {
namespace {

constexpr int kRays = 100000;
constexpr float kTieTolerance = 1e-5f;  // relative difference in t treated as a tie

// Origins in the scene's bounds (a little beyond), uniform directions, and a random
// any-hit tmax in dir[3].
std::vector<RgRay> random_rays(const Scene& s, int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  glm::vec3 lo = s.bounds_min(), hi = s.bounds_max(), d = hi - lo;
  lo -= 0.05f * d;
  hi += 0.05f * d;
  const float diag = glm::length(hi - lo);
  std::vector<RgRay> rays(n);
  for (RgRay& r : rays) {
    glm::vec3 o = lo + glm::vec3(u(rng), u(rng), u(rng)) * (hi - lo);
    float z = 2.0f * u(rng) - 1.0f, phi = 6.2831853f * u(rng), s2 = std::sqrt(1.0f - z * z);
    glm::vec3 dir(s2 * std::cos(phi), s2 * std::sin(phi), z);
    for (int k = 0; k < 3; ++k) {
      r.org[k] = o[k];
      r.dir[k] = dir[k];
    }
    r.org[3] = 0.0f;
    r.dir[3] = u(rng) * diag;
  }
  return rays;
}

struct Queries {
  std::vector<RgHit> bvh_hits, brute_hits;  // closest hits with tmax = infinity
  std::vector<int> occluded;                // any-hit with each ray's own tmax
};

// `rays` carry their any-hit tmax in dir[3]; the closest-hit queries ignore it, so one
// brute-force pass answers both (occluded exactly when the closest hit is below tmax).
Queries run(const ClContext& cl, const Scene& scene, const std::vector<RgRay>& rays) {
  ClScene cs(cl, scene);
  ClProgram q = cl.build("bvh_query.cl");
  ClProgram b = cl.build("brute_force.cl");
  ClKernel closest = make_kernel(q, "closest_hit"), any = make_kernel(q, "any_hit"),
           brute = make_kernel(b, "brute_closest");
  const int n = static_cast<int>(rays.size());
  const std::size_t global = rays.size();
  std::vector<RgRay> unbounded(rays);
  for (RgRay& r : unbounded) r.dir[3] = INFINITY;
  ClMem ray_buf = cl.upload(unbounded), shadow_buf = cl.upload(rays);
  ClMem hits = cl.buffer(n * sizeof(RgHit), CL_MEM_WRITE_ONLY);
  ClMem brute_hits = cl.buffer(n * sizeof(RgHit), CL_MEM_WRITE_ONLY);
  ClMem occ = cl.buffer(n * sizeof(int), CL_MEM_WRITE_ONLY);
  // The brute force gets the scene-order triangles, so its ids need no mapping.
  ClMem scene_tris = cl.upload(scene.triangles);
  std::vector<cl_float4> spheres(scene.triangles.size());
  for (std::size_t t = 0; t < scene.triangles.size(); ++t) {
    const RgTriangle& tr = scene.triangles[t];
    const glm::vec3 va(tr.v0[0], tr.v0[1], tr.v0[2]), vb(tr.v1[0], tr.v1[1], tr.v1[2]),
        vc(tr.v2[0], tr.v2[1], tr.v2[2]), ctr = (va + vb + vc) / 3.0f;
    const float r = std::max({glm::length(va - ctr), glm::length(vb - ctr), glm::length(vc - ctr)});
    spheres[t] = {{ctr.x, ctr.y, ctr.z, r * 1.0001f + 1e-6f * glm::length(ctr)}};
  }
  ClMem sphere_buf = cl.upload(spheres);
  const int nt = static_cast<int>(scene.triangles.size());
  set_args(closest, cs.tris, cs.nodes, cs.prim_index, ray_buf, hits, n);
  set_args(any, cs.tris, cs.nodes, shadow_buf, occ, n);
  set_args(brute, scene_tris, sphere_buf, nt, ray_buf, brute_hits, n);
  for (const ClKernel* k : {&closest, &any, &brute}) cl.run(*k, global);
  Queries out;
  out.bvh_hits.resize(n);
  out.brute_hits.resize(n);
  out.occluded.resize(n);
  cl.read(hits, out.bvh_hits.data(), n * sizeof(RgHit));
  cl.read(brute_hits, out.brute_hits.data(), n * sizeof(RgHit));
  cl.read(occ, out.occluded.data(), n * sizeof(int));
  return out;
}

bool tie(float a, float b) {
  return std::fabs(a - b) <= kTieTolerance * std::max(std::fabs(a), std::fabs(b));
}

void check_scene(const Scene& scene, const char* label) {
  ClContext cl;
  auto rays = random_rays(scene, kRays, 7);
  Queries q = run(cl, scene, rays);
  int closest_bad = 0, any_bad = 0, hits = 0, occluded = 0;
  for (int i = 0; i < kRays; ++i) {
    const RgHit &a = q.bvh_hits[i], &b = q.brute_hits[i];
    hits += b.triangle >= 0;
    bool ok = (a.triangle < 0) == (b.triangle < 0) &&
              (a.triangle < 0 || tie(a.t, b.t));  // another triangle only at a tie
    if (!ok && closest_bad++ < 5)
      ADD_FAILURE() << label << " ray " << i << ": bvh tri " << a.triangle << " t " << a.t
                    << ", brute tri " << b.triangle << " t " << b.t;
    const float tmax = rays[i].dir[3];
    const bool brute_occ = b.triangle >= 0 && b.t < tmax;
    occluded += brute_occ;
    // The only allowed difference: the nearest blocker lies at tmax itself.
    if ((q.occluded[i] != 0) != brute_occ && !(b.triangle >= 0 && tie(b.t, tmax)) && any_bad++ < 5)
      ADD_FAILURE() << label << " shadow ray " << i << ": bvh " << q.occluded[i] << ", brute "
                    << brute_occ << " (t " << b.t << ", tmax " << tmax << ")";
  }
  EXPECT_EQ(closest_bad, 0) << label;
  EXPECT_EQ(any_bad, 0) << label;
  // The rays must actually exercise both outcomes.
  EXPECT_GT(hits, kRays / 10) << label;
  EXPECT_GT(occluded, kRays / 20) << label;
  EXPECT_LT(occluded, kRays) << label;
}

// Möller-Trumbore in double: an independent test of the watertight float kernel.
// Returns t or -1, and the smallest barycentric (how close to an edge it passed).
double mt_double(const RgRay& r, const RgTriangle& t, double* edge) {
  const double o[3] = {r.org[0], r.org[1], r.org[2]}, d[3] = {r.dir[0], r.dir[1], r.dir[2]};
  double e1[3], e2[3], s[3], p[3], q[3];
  for (int k = 0; k < 3; ++k) {
    e1[k] = double(t.v1[k]) - t.v0[k];
    e2[k] = double(t.v2[k]) - t.v0[k];
    s[k] = o[k] - t.v0[k];
  }
  p[0] = d[1] * e2[2] - d[2] * e2[1];
  p[1] = d[2] * e2[0] - d[0] * e2[2];
  p[2] = d[0] * e2[1] - d[1] * e2[0];
  double det = e1[0] * p[0] + e1[1] * p[1] + e1[2] * p[2];
  *edge = 1.0;
  if (det == 0.0) return -1.0;
  double u = (s[0] * p[0] + s[1] * p[1] + s[2] * p[2]) / det;
  q[0] = s[1] * e1[2] - s[2] * e1[1];
  q[1] = s[2] * e1[0] - s[0] * e1[2];
  q[2] = s[0] * e1[1] - s[1] * e1[0];
  double v = (d[0] * q[0] + d[1] * q[1] + d[2] * q[2]) / det;
  double tt = (e2[0] * q[0] + e2[1] * q[1] + e2[2] * q[2]) / det;
  *edge = std::min({u, v, 1.0 - u - v});
  if (u < 0 || v < 0 || u + v > 1 || tt <= 0) return -1.0;
  return tt;
}

TEST(Bvh, CornellBoxMatchesBruteForce) {
  check_scene(load_scene(test::source_path("scenes/cornell-box")), "cornell-box");
}

TEST(Bvh, CornellCausticsMatchesBruteForce) {
  check_scene(load_scene(test::source_path("scenes/cornell-caustics")), "cornell-caustics");
}

TEST(Bvh, HundredThousandTriangleSoupMatchesBruteForce) {
  // Small random triangles filling a unit cube, overlapping and interpenetrating.
  Scene s;
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(0.0f, 1.0f), o(-0.02f, 0.02f);
  for (int i = 0; i < 100000; ++i) {
    glm::vec3 c(u(rng), u(rng), u(rng));
    RgTriangle t{};
    for (float* v : {t.v0, t.v1, t.v2})
      for (int k = 0; k < 3; ++k) v[k] = c[k] + o(rng);
    s.triangles.push_back(t);
    s.tri_material.push_back(0);
  }
  RgMaterial m{};
  m.emission[0] = m.emission[1] = m.emission[2] = 1.0f;  // so the light list is valid
  s.materials.push_back(m);
  s.source = "soup";
  check_scene(s, "soup");
}

TEST(Bvh, WatertightTestAgreesWithDoublePrecision) {
  Scene scene = load_scene(test::source_path("scenes/cornell-box"));
  ClContext cl;
  auto rays = random_rays(scene, kRays, 11);
  Queries q = run(cl, scene, rays);
  // The kernel's t is float: allow a few ulps of the coordinates' magnitude.
  const double abs_tol = 1e-6 * glm::length(scene.bounds_max() - scene.bounds_min());
  int bad = 0;
  for (int i = 0; i < kRays; ++i) {
    double best = -1.0, best_edge = 1.0;
    int best_tri = -1;
    double min_edge = 1.0;  // nearest edge passed by among all triangles hit or nearly hit
    for (std::size_t k = 0; k < scene.triangles.size(); ++k) {
      double edge = 1.0;
      double t = mt_double(rays[i], scene.triangles[k], &edge);
      if (std::fabs(edge) < 1e-5) min_edge = std::min(min_edge, std::fabs(edge));
      if (t > 0 && (best < 0 || t < best)) {
        best = t;
        best_tri = static_cast<int>(k);
        best_edge = edge;
      }
    }
    const RgHit& h = q.bvh_hits[i];
    const bool near_edge = min_edge < 1e-5 || best_edge < 1e-5;
    bool ok = (h.triangle < 0) == (best_tri < 0) &&
              (h.triangle < 0 || std::fabs(h.t - best) <= 1e-5 * best + abs_tol);
    if (!ok && !near_edge && bad++ < 5)
      ADD_FAILURE() << "ray " << i << ": kernel tri " << h.triangle << " t " << h.t
                    << ", double tri " << best_tri << " t " << best;
  }
  EXPECT_EQ(bad, 0);
}

TEST(Bvh, DepthStaysWithinTraversalStack) {
  Scene s = load_scene(test::source_path("scenes/cornell-caustics"));
  Bvh b = build_bvh(s.triangles);
  EXPECT_LE(b.depth, Bvh::kMaxDepth);
  // Every triangle appears exactly once in the leaves.
  std::vector<int> seen(s.triangles.size(), 0);
  for (const RgBvhNode& n : b.nodes)
    for (int i = 0; i < n.count; ++i) ++seen[b.prim_index[n.offset + i]];
  for (int c : seen) ASSERT_EQ(c, 1);
}

}  // namespace
}  // namespace rg
