// The density estimate's visibility star (host/stages/photons/photon_density.h,
// cl/visibility_star.h): no photon or area from beyond a wall.
#include <gtest/gtest.h>
#include <numbers>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <thread>

#include "host/opencl/cl_context.h"
#include "host/opencl/cl_scene.h"
#include "host/scene/bvh.h"
#include "host/scene/kd_tree.h"
#include "host/stages/photons/irradiance_lattice.h"
#include "host/stages/photons/photon_density.h"
#include "host/stages/photons/photon_map.h"
#include "tests/test_scenes.h"

namespace rg {
namespace {

// A floor runs on under a 1 mm wall; photons (20000 W/m^2, uniform) fall only on the
// floor left of it. The normal and slab tests cannot tell the two sides apart (the same
// plane, the same facing): the visibility star must. 1 cm right of the wall the estimate
// is exactly 0; 1 cm left of it, the floor beyond the wall is left out of the area as
// its photons are, so the estimate is the true irradiance. Without occluders both are
// wrong, which shows the test can fail. The whole setup is also turned 30 degrees about
// the vertical, off the star's ray directions.
TEST(Photons, FloorRunningUnderAWallLendsNoPhotonsAcrossIt) {
  for (const float degrees : {0.0f, 30.0f}) {
    const float c = std::cos(degrees * std::numbers::pi_v<float> / 180.0f),
                sn = std::sin(degrees * std::numbers::pi_v<float> / 180.0f);
    auto turn = [&](float* p) {
      const float x = p[0], z = p[2];
      p[0] = c * x - sn * z;
      p[2] = sn * x + c * z;
    };
    auto quad = [&](std::vector<RgTriangle>& out, glm::vec3 a, glm::vec3 b, glm::vec3 cc,
                    glm::vec3 d) {
      auto tri = [&](glm::vec3 p, glm::vec3 q, glm::vec3 r) {
        RgTriangle t{};
        for (int k = 0; k < 3; ++k) t.v0[k] = p[k], t.v1[k] = q[k], t.v2[k] = r[k];
        turn(t.v0), turn(t.v1), turn(t.v2);
        out.push_back(t);
      };
      tri(a, b, cc);
      tri(a, cc, d);
    };
    std::vector<RgTriangle> floor, all;
    quad(floor, {-1, 0, -1}, {-1, 0, 1}, {1, 0, 1}, {1, 0, -1});  // facing +y
    all = floor;
    for (float x : {0.0f, 0.001f}) quad(all, {x, 0, -1}, {x, 1, -1}, {x, 1, 1}, {x, 0, 1});
    quad(all, {0, 1, -1}, {0.001f, 1, -1}, {0.001f, 1, 1}, {0, 1, 1});
    DensityGeometry with;
    const Bvh sb = build_bvh(floor), ob = build_bvh(all);
    with.surface_tris = sb.reorder(floor);
    with.surface_nodes = sb.nodes;
    with.occluder_tris = ob.reorder(all);
    with.occluder_nodes = ob.nodes;
    with.ray_epsilon = 3e-5f;
    DensityGeometry without = with;
    without.occluder_tris.clear();
    without.occluder_nodes.clear();

    constexpr std::size_t kPhotons = 40000;
    constexpr double kE = kPhotons / 2.0;  // W/m^2 on the 2 m^2 left of the wall
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    std::vector<RgPhoton> photons(kPhotons);
    for (std::size_t i = 0; i < kPhotons; ++i) {
      RgPhoton& p = photons[i];
      p = {};
      p.pos[0] = -u(rng);
      p.pos[2] = 2.0f * u(rng) - 1.0f;
      turn(p.pos);
      p.normal[1] = 1.0f;
      p.dir[1] = 1.0f;
      for (float& w : p.power) w = 1.0f;
      p.key = static_cast<rg_u32>(i);
    }
    build_kd_tree(photons);
    std::vector<RgQuery> dark, lit;
    for (int i = 0; i < 50; ++i) {
      RgQuery q{};
      q.normal[1] = 1.0f;
      q.pos[0] = 0.011f;
      q.pos[2] = -0.5f + 0.02f * static_cast<float>(i);
      dark.push_back(q);
      turn(dark.back().pos);
      q.pos[0] = -0.01f;
      lit.push_back(q);
      turn(lit.back().pos);
    }
    DensitySettings d;
    d.k = 100;             // about a 4 cm radius here ...
    d.range_count = 1000;  // ... widened to about 13 cm: 3% noise per estimate
    d.max_radius = 0.2f;
    ClContext cl;
    auto mean = [&](const DensityGeometry& g, const std::vector<RgQuery>& q, float* max_e) {
      const DensityResult r = PhotonDensity(cl, photons, &g).estimate(q, d);
      double sum = 0.0;
      *max_e = 0.0f;
      for (std::size_t i = 0; i < q.size(); ++i) {
        sum += r.irradiance[3 * i];
        *max_e = std::max(*max_e, r.irradiance[3 * i]);
      }
      return sum / static_cast<double>(q.size());
    };
    float max_dark = 0.0f, max_lit = 0.0f;
    const double e_dark = mean(with, dark, &max_dark), e_lit = mean(with, lit, &max_lit);
    std::printf("turned %g: with the star: dark %.4g (max %.4g), lit %.4g (true %.4g)\n", degrees,
                e_dark, max_dark, e_lit, kE);
    EXPECT_EQ(max_dark, 0.0f) << degrees;
    EXPECT_NEAR(e_lit, kE, 0.03 * kE) << degrees;  // 50 estimates, overlapping: ~1% noise
    const double n_dark = mean(without, dark, &max_dark), n_lit = mean(without, lit, &max_lit);
    std::printf("turned %g: without: dark %.4g, lit %.4g\n", degrees, n_dark, n_lit);
    EXPECT_GT(n_dark, 0.1 * kE) << degrees;
    EXPECT_GT(std::abs(n_lit - kE), 0.1 * kE) << degrees;
  }
}

}  // namespace
}  // namespace rg

namespace rg {
namespace {

// The caustic estimate widened past its k-NN radius (DensitySettings::range_count with
// the cone filter, --caustic-count): equal to the brute-force sum, over every photon
// within the widened radius r = r_k sqrt(count / (k - 1)), of its power times
// 1 - d / (cone_k r), over pi r^2 (1 - 2 / (3 cone_k)); r_k being the distance to the
// k-th nearest photon. Photons uniform on a plane with a denser strip, queries on and
// off it, no geometry.
TEST(Photons, ConeFilteredRangeEstimateEqualsBruteForce) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::vector<RgPhoton> photons(30000);
  for (std::size_t i = 0; i < photons.size(); ++i) {
    RgPhoton& p = photons[i];
    p = {};
    p.pos[0] = i % 3 == 0 ? 0.05f * u(rng) : u(rng);  // a third in a 10 cm strip
    p.pos[2] = u(rng);
    p.normal[1] = p.dir[1] = 1.0f;
    for (float& w : p.power) w = 1.0f + 0.5f * u(rng);
    p.key = static_cast<rg_u32>(i);
  }
  const std::vector<RgPhoton> plain = photons;  // scene order, for the brute force
  build_kd_tree(photons);
  std::vector<RgQuery> queries;
  for (int i = 0; i < 40; ++i) {
    RgQuery q{};
    q.normal[1] = 1.0f;
    q.pos[0] = -0.5f + 0.025f * static_cast<float>(i);
    q.pos[2] = 0.3f * u(rng);
    queries.push_back(q);
  }
  DensitySettings d;
  d.k = 128;
  d.cone = true;
  d.range_count = 700;
  d.max_radius = 0.3f;
  ClContext cl;
  const DensityResult r = PhotonDensity(cl, photons).estimate(queries, d);
  for (std::size_t i = 0; i < queries.size(); ++i) {
    std::vector<double> dist;
    for (const RgPhoton& p : plain)
      dist.push_back(std::hypot(p.pos[0] - queries[i].pos[0], p.pos[2] - queries[i].pos[2]));
    std::vector<double> sorted = dist;
    std::nth_element(sorted.begin(), sorted.begin() + (d.k - 1), sorted.end());
    const double rk = sorted[d.k - 1];
    const double rad =
        std::min(rk * std::sqrt(double(d.range_count) / (d.k - 1)), double(d.max_radius));
    double sum = 0.0;
    int n = 0;
    for (std::size_t j = 0; j < plain.size(); ++j)
      if (dist[j] < rad) {
        sum += plain[j].power[0] * (1.0 - dist[j] / (d.cone_k * rad));
        ++n;
      }
    const double want = sum / (3.14159265358979 * rad * rad * (1.0 - 2.0 / (3.0 * d.cone_k)));
    EXPECT_NEAR(r.irradiance[3 * i] / want, 1.0, 2e-4) << i;
    EXPECT_NEAR(r.found[i], n, 2) << i;  // photons at the radius, to rounding
  }
}

}  // namespace
}  // namespace rg
