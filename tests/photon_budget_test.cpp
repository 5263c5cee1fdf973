// The photon budget (host/stages/photons/photon_budget.h): its k-NN radius against brute
// force, the planned counts meeting the radii they were planned for, the same counts for
// a scene moved and scaled, and counts the settings give kept as given.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include <glm/glm.hpp>

#include "host/opencl/cl_context.h"
#include "host/opencl/cl_scene.h"
#include "host/scene/kd_tree.h"
#include "host/stages/photons/photon_budget.h"
#include "host/stages/photons/photon_map.h"
#include "tests/test_scenes.h"

namespace rg {
namespace {

float brute_radius(const std::vector<RgPhoton>& v, const float p[3], unsigned k) {
  if (v.size() < k) return INFINITY;
  std::vector<float> d2;
  for (const RgPhoton& q : v) {
    const float dx = q.pos[0] - p[0], dy = q.pos[1] - p[1], dz = q.pos[2] - p[2];
    d2.push_back(dx * dx + dy * dy + dz * dz);
  }
  std::nth_element(d2.begin(), d2.begin() + (k - 1), d2.end());
  return std::sqrt(d2[k - 1]);
}

// Half the photons uniform in a box, half in a tight cluster (ties and deep subtrees),
// queries at photons and anywhere.
TEST(PhotonBudget, KnnRadiusEqualsBruteForce) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::normal_distribution<float> g(0.3f, 0.01f);
  std::vector<RgPhoton> v(20000);
  for (std::size_t i = 0; i < v.size(); ++i) {
    v[i] = RgPhoton{};
    v[i].key = static_cast<rg_u32>(i);
    for (float& c : v[i].pos) c = i % 2 ? u(rng) : g(rng);
  }
  build_kd_tree(v);
  for (unsigned k : {1u, 7u, 100u, 128u}) {
    for (int q = 0; q < 100; ++q) {
      float p[3];
      if (q % 2) {
        for (float& c : p) c = 1.2f * u(rng);
      } else {
        const RgPhoton& at = v[(q * 7919u) % v.size()];
        std::copy(at.pos, at.pos + 3, p);
      }
      ASSERT_EQ(knn_radius(v, p, k), brute_radius(v, p, k)) << "k " << k << " query " << q;
    }
  }
  const std::vector<RgPhoton> few(v.begin(), v.begin() + 50);
  const float o[3] = {0, 0, 0};
  EXPECT_TRUE(std::isinf(knn_radius(few, o, 51)));
  EXPECT_TRUE(std::isinf(median_knn_radius(few, 51, 10)));
}

// Each map, traced at the planned count, has the median radius it was planned for
// where its need set the count (r^2 goes as 1 / photons, measured on a pilot of another
// seed), and no larger where the floor or another map's need set a larger count.
TEST(PhotonBudget, PlannedCountsMeetTheirRadiiOnTheCornellScenes) {
  for (const char* name : {"cornell-box", "cornell-caustics"}) {
    const Scene s = load_scene(test::source_path(std::string("scenes/") + name));
    ClContext cl;
    ClScene cs(cl, s);
    const PhotonStageSettings ps;
    const PhotonBudget b = plan_photon_budget(cl, cs, s, ps, 1);
    std::printf("%s: %s\n", name, b.summary.c_str());
    PhotonStageSettings counted = ps;
    counted.global_photons = b.global_photons;
    counted.caustic_photons = b.caustic_photons;
    const PhotonMaps m = trace_photon_maps(cl, cs, s, counted, 1);
    const float diag = glm::length(s.bounds_max() - s.bounds_min());
    const float resolved = kResolvedRadius * diag, uncapped = kUncappedShare * 0.02f * diag;
    const float rg = median_knn_radius(m.global, ps.k_global, 4096);
    std::printf("%s: global %u, radius %.4g of the diagonal\n", name, b.global_photons, rg / diag);
    EXPECT_LT(rg, 1.05f * resolved) << name;
    if (m.has_caustic_map) {
      const float rc = median_knn_radius(m.caustic, ps.k_caustic, 4096);
      const float rv = median_knn_radius(m.caustic_via_diffuse, ps.k_caustic, 4096);
      std::printf("%s: caustic %u, radius %.4g; the global pass's caustic photons %.4g\n", name,
                  b.caustic_photons, rc / diag, rv / diag);
      EXPECT_LT(rc, 1.05f * resolved) << name;  // here its floor sets the aimed count
      EXPECT_LT(rv, 1.05f * uncapped) << name;
      // cornell-caustics' global count is set by its caustic photons: met, not overshot.
      EXPECT_GT(rv, 0.9f * uncapped) << name;
    } else {
      // The box's is set by the global map itself.
      EXPECT_GT(rg, 0.9f * resolved) << name;
    }
  }
}

// The radii are relative to the scene's size, so the box moved by 1e5 or scaled by 1e-3
// or 1e3 plans the same counts, within the pilot's noise (rounding sends some photon
// paths elsewhere).
TEST(PhotonBudget, SameCountsForTheBoxMovedAndScaled) {
  const Scene base = load_scene(test::source_path("scenes/cornell-box"));
  ClContext cl;
  const PhotonStageSettings ps;
  const PhotonBudget b0 = plan_photon_budget(cl, ClScene(cl, base), base, ps, 1);
  for (auto [scale, shift] :
       {std::pair{1.0f, 1e5f}, std::pair{1e-3f, 0.0f}, std::pair{1e3f, 0.0f}}) {
    Scene s = base;
    for (RgTriangle& t : s.triangles)
      for (float* v : {t.v0, t.v1, t.v2})
        for (int c = 0; c < 3; ++c) v[c] = v[c] * scale + shift;
    const PhotonBudget b = plan_photon_budget(cl, ClScene(cl, s), s, ps, 1);
    EXPECT_NEAR(double(b.global_photons) / b0.global_photons, 1.0, 0.03) << scale << " " << shift;
  }
}

// Counts the settings give are the counts traced: both given, no pilot runs; one given,
// the other is planned.
TEST(PhotonBudget, GivenCountsAreKept) {
  const Scene s = load_scene(test::source_path("scenes/cornell-caustics"));
  ClContext cl;
  ClScene cs(cl, s);
  PhotonStageSettings ps;
  ps.global_photons = 12345;
  ps.caustic_photons = 0;
  PhotonBudget b = plan_photon_budget(cl, cs, s, ps, 1);
  EXPECT_EQ(b.global_photons, 12345u);
  EXPECT_EQ(b.caustic_photons, 0u);
  EXPECT_TRUE(b.summary.empty());  // no pilot
  ps.caustic_photons = kPhotonsFromScene;
  b = plan_photon_budget(cl, cs, s, ps, 1);
  EXPECT_EQ(b.global_photons, 12345u);
  EXPECT_GE(b.caustic_photons, kMinCausticPhotons);
  EXPECT_FALSE(b.summary.empty());
  ps.global_photons = kPhotonsFromScene;
  ps.caustic_photons = 0;  // no caustic map: none of the global pass's caustic photons either
  b = plan_photon_budget(cl, cs, s, ps, 1);
  EXPECT_EQ(b.caustic_photons, 0u);
  EXPECT_GE(b.global_photons, kMinPhotons);
  EXPECT_LE(b.global_photons, kMaxPhotons);
}

}  // namespace
}  // namespace rg
