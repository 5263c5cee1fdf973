// Photon stage: kd-tree kNN against brute force, power conservation end to end, the
// furnace box's irradiance, determinism, and a caustic map only where one is needed.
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

// 1M photons on the six faces of a unit cube and one slanted plane through it, with
// their faces' normals: the normal test has to reject the neighbours across an edge.
std::vector<RgPhoton> synthetic_photons(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  std::vector<RgPhoton> p(n);
  for (std::size_t i = 0; i < n; ++i) {
    RgPhoton& ph = p[i];
    ph = {};
    int face = static_cast<int>(u(rng) * 7.0f) % 7;
    float a = u(rng), b = u(rng);
    glm::vec3 pos, nrm;
    if (face < 6) {
      int axis = face / 2;
      pos[axis] = face % 2 ? 1.0f : 0.0f;
      pos[(axis + 1) % 3] = a;
      pos[(axis + 2) % 3] = b;
      nrm = glm::vec3(0.0f);
      nrm[axis] = face % 2 ? -1.0f : 1.0f;
    } else {
      pos = glm::vec3(a, b, 0.5f * a + 0.25f);
      nrm = glm::normalize(glm::vec3(-0.5f, 0.0f, 1.0f));
    }
    for (int k = 0; k < 3; ++k) {
      ph.pos[k] = pos[k];
      ph.normal[k] = nrm[k];
      ph.power[k] = 1.0f;
    }
    ph.key = static_cast<rg_u32>(i);
  }
  return p;
}

TEST(Knn, NeighbourSetsEqualBruteForceOverAMillionPhotons) {
  constexpr std::size_t kPhotons = 1000000, kQueries = 10000;
  constexpr unsigned kK = 50;
  constexpr float kRadius = 0.012f;  // about 55 photons a disc here: the cap matters too
  std::vector<RgPhoton> photons = synthetic_photons(kPhotons, 1);
  build_kd_tree(photons);
  // Queries at photon positions (so on the surfaces), jittered off them a little.
  std::mt19937 rng(2);
  std::uniform_int_distribution<std::size_t> pick(0, kPhotons - 1);
  std::uniform_real_distribution<float> jit(-0.003f, 0.003f);
  std::vector<RgQuery> q(kQueries);
  for (RgQuery& x : q) {
    const RgPhoton& p = photons[pick(rng)];
    x = {};
    for (int k = 0; k < 3; ++k) {
      x.pos[k] = p.pos[k] + jit(rng);
      x.normal[k] = p.normal[k];
    }
  }
  ClContext cl;
  PhotonDensity dens(cl, photons);
  DensitySettings s;
  s.k = kK;
  s.max_radius = kRadius;
  std::vector<int> got = dens.neighbours(q, s);

  // Brute force on two threads: every photon within the radius that passes the normal
  // and slab tests, sorted by distance, the first k.
  std::vector<std::vector<std::pair<float, int>>> want(kQueries);
  auto work = [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      const glm::vec3 qp(q[i].pos[0], q[i].pos[1], q[i].pos[2]);
      const glm::vec3 qn(q[i].normal[0], q[i].normal[1], q[i].normal[2]);
      auto& w = want[i];
      for (std::size_t j = 0; j < kPhotons; ++j) {
        const RgPhoton& p = photons[j];
        const float dx = p.pos[0] - qp.x, dy = p.pos[1] - qp.y, dz = p.pos[2] - qp.z;
        const float d2 = dx * dx + dy * dy + dz * dz;
        // The kernel's normal test and its slab (RG_SLAB_FRACTION of the radius).
        if (d2 < kRadius * kRadius &&
            p.normal[0] * qn.x + p.normal[1] * qn.y + p.normal[2] * qn.z >= 0.9f &&
            std::fabs(dx * qn.x + dy * qn.y + dz * qn.z) <= 0.1f * kRadius)
          w.push_back({d2, static_cast<int>(j)});
      }
      std::sort(w.begin(), w.end());
    }
  };
  std::thread t(work, 0, kQueries / 2);
  work(kQueries / 2, kQueries);
  t.join();

  int mismatched = 0, full = 0;
  for (std::size_t i = 0; i < kQueries; ++i) {
    const auto& w = want[i];
    const std::size_t n = std::min<std::size_t>(kK, w.size());
    full += w.size() >= kK;
    std::vector<int> g;
    for (unsigned j = 0; j < kK; ++j)
      if (got[i * kK + j] >= 0) g.push_back(got[i * kK + j]);
    bool ok = g.size() == n;
    if (ok) {
      // Equal sets, except that photons tied with the k-th distance may swap.
      const float kth = n ? w[n - 1].first : 0.0f;
      std::vector<int> ws;
      for (std::size_t j = 0; j < n; ++j) ws.push_back(w[j].second);
      std::sort(ws.begin(), ws.end());
      for (int idx : g)
        if (!std::binary_search(ws.begin(), ws.end(), idx)) {
          const RgPhoton& p = photons[idx];
          const float dx = p.pos[0] - q[i].pos[0], dy = p.pos[1] - q[i].pos[1],
                      dz = p.pos[2] - q[i].pos[2];
          ok = ok && std::fabs(dx * dx + dy * dy + dz * dz - kth) <= 1e-6f * kth;
        }
    }
    if (!ok && mismatched++ < 5)
      ADD_FAILURE() << "query " << i << ": kernel found " << g.size() << ", brute force " << n;
  }
  EXPECT_EQ(mismatched, 0);
  // Both regimes must occur: k found inside the radius, and the radius cap biting.
  EXPECT_GT(full, static_cast<int>(kQueries / 4));
  EXPECT_LT(full, static_cast<int>(kQueries));
}

Scene furnace_box(const std::string& mtl) {
  test::MemoryFiles f = test::furnace_scene("", 16, 1);
  f.files["f/f.mtl"] = mtl;
  return load_scene_from(f, "f/scene.json");
}

double sum_power(const std::vector<RgPhoton>& v, int c) {
  double s = 0.0;
  for (const RgPhoton& p : v) s += p.power[c];
  return s;
}

// Black walls (albedo 0) that emit: each photon is stored exactly once, at its first
// hit, so the stored powers must add up to the lights' total power.
TEST(Photons, StoredPowerEqualsLightPowerInABlackBox) {
  Scene s = furnace_box("newmtl wall\nKd 0 0 0\nKe 0.5 0.25 1\n");
  ClContext cl;
  ClScene cs(cl, s);
  PhotonSettings ps;
  ps.global_photons = 200000;
  PhotonMaps m = trace_photon_maps(cl, cs, s, ps);
  EXPECT_EQ(m.global.size(), ps.global_photons);
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(m.emitted_power[c] / m.light_power[c], 1.0, 1e-6) << c;
    EXPECT_NEAR(sum_power(m.global, c) / m.light_power[c], 1.0, 1e-5) << c;
  }
  EXPECT_FALSE(m.has_caustic_map);
}

// E / pi at every lattice sample of the furnace (radiance 1 everywhere, so the
// irradiance is pi at every point, edges and corners included).
struct FurnaceStats {
  std::size_t n = 0, edge = 0;
  double mean = 0.0, sd = 0.0, max_dev = 0.0, edge_mean = 0.0;
};

FurnaceStats furnace_irradiance(const DensitySettings& d, unsigned photons, float spacing) {
  Scene s = furnace_box("newmtl wall\nKd 0.5 0.5 0.5\nKe 0.5 0.5 0.5\n");
  ClContext cl;
  ClScene cs(cl, s);
  PhotonSettings ps;
  ps.global_photons = photons;
  PhotonMaps m = trace_photon_maps(cl, cs, s, ps);
  const DensityGeometry geo = density_geometry(s, cs.arrays);
  PhotonDensity dens(cl, m.global, &geo);
  LatticeSettings ls;
  ls.spacing = spacing;
  ls.inset = kInsetRayEpsilons * cs.arrays.ray_epsilon;  // as the renderer's
  IrradianceLattice L = precompute_irradiance(s, dens, m.global.size(), d, ls);
  FurnaceStats st;
  double sum = 0.0, sum2 = 0.0, edge_sum = 0.0;
  for (std::size_t t = 0; t < s.triangles.size(); ++t) {
    const RgTriangle& tr = s.triangles[t];
    const glm::vec3 v0(tr.v0[0], tr.v0[1], tr.v0[2]), v1(tr.v1[0], tr.v1[1], tr.v1[2]),
        v2(tr.v2[0], tr.v2[1], tr.v2[2]);
    const std::size_t lv = L.tri_level[t];
    std::size_t idx = L.tri_first[t];
    for (std::size_t i = 0; i <= lv; ++i)
      for (std::size_t j = 0; j + i <= lv; ++j, ++idx) {
        const float b1 = float(i) / float(lv), b2 = float(j) / float(lv);
        const glm::vec3 p = v0 * (1 - b1 - b2) + v1 * b1 + v2 * b2;
        int on_face = 0;  // 2 on an edge, 3 at a corner
        for (int k = 0; k < 3; ++k) on_face += std::fabs(std::fabs(p[k]) - 1.0f) < 1e-4f;
        const double e = L.irradiance[3 * idx] / std::numbers::pi;
        sum += e;
        sum2 += e * e;
        st.max_dev = std::max(st.max_dev, std::fabs(e - 1.0));
        ++st.n;
        if (on_face >= 2) {
          edge_sum += e;
          ++st.edge;
        }
      }
  }
  st.mean = sum / double(st.n);
  st.sd = std::sqrt(std::max(0.0, sum2 / double(st.n) - st.mean * st.mean));
  st.edge_mean = st.edge ? edge_sum / double(st.edge) : 0.0;
  std::printf(
      "furnace E/pi over %zu samples: mean %.4f, sd %.4f, max |E/pi - 1| %.4f; on the %zu edge "
      "and corner samples mean %.4f\n",
      st.n, st.mean, st.sd, st.max_dev, st.edge, st.edge_mean);
  return st;
}

// k-NN with k = 100 equal-power photons has Poisson noise 1/sqrt(k) = 10%, so each
// sample is checked for that spread and the mean over thousands of samples for bias,
// edges and corners included: the estimate divides by the surface area inside the
// search ball, so a quarter disc at a corner is not read as a quarter of the density.
// (Dividing by pi r^2 gives about 0.5 on the edges and 0.25 at the corners.)
TEST(Photons, FurnaceIrradianceIsPiWithPoissonNoise) {
  DensitySettings d;
  d.k = 100;
  d.max_radius = 0.5f;
  const FurnaceStats st = furnace_irradiance(d, 1000000, 0.05f);
  ASSERT_GT(st.n, 5000u);
  ASSERT_GT(st.edge, 400u);
  EXPECT_NEAR(st.mean, 1.0, 0.005);      // k/(k-1) bias would be +1%; the mean's noise ~0.001
  EXPECT_NEAR(st.edge_mean, 1.0, 0.02);  // ~500 samples, correlated along each edge
  EXPECT_GT(st.sd, 0.07);                // k-NN noise as expected, not larger (a bug) or
  EXPECT_LT(st.sd, 0.13);                // smaller (photons lost to a correlation)
}

// The bound, within 2% of pi at every sample: that needs about 1e5 photons per
// estimate (Poisson noise 0.3%, so 2% is over 6 sigma at the worst of ~2.6k samples),
// which the fixed-radius estimate gives from 2M emitted photons (4M stored).
TEST(Photons, FurnaceIrradianceWithinTwoPercentEverywhere) {
  DensitySettings d;
  d.k = 100;
  d.max_radius = 1.0f;
  d.range_count = 100000;
  const FurnaceStats st = furnace_irradiance(d, 2000000, 0.1f);
  ASSERT_GT(st.n, 2000u);
  EXPECT_LT(st.max_dev, 0.02);
  EXPECT_NEAR(st.mean, 1.0, 0.003);
}

TEST(Photons, SameSeedSameMapsBitForBit) {
  Scene s = load_scene(test::source_path("scenes/cornell-caustics"));
  ClContext cl;
  ClScene cs(cl, s);
  PhotonSettings ps;
  ps.global_photons = 50000;
  ps.caustic_photons = 50000;
  PhotonMaps a = trace_photon_maps(cl, cs, s, ps), b = trace_photon_maps(cl, cs, s, ps);
  ASSERT_EQ(a.global.size(), b.global.size());
  ASSERT_EQ(a.caustic.size(), b.caustic.size());
  EXPECT_EQ(0, std::memcmp(a.global.data(), b.global.data(), a.global.size() * sizeof(RgPhoton)));
  EXPECT_EQ(0,
            std::memcmp(a.caustic.data(), b.caustic.data(), a.caustic.size() * sizeof(RgPhoton)));
  ps.seed = 2;
  PhotonMaps c = trace_photon_maps(cl, cs, s, ps);
  EXPECT_NE(0, std::memcmp(a.global.data(), c.global.data(),
                           std::min(a.global.size(), c.global.size()) * sizeof(RgPhoton)));
}

TEST(Photons, CausticMapOnlyWhereTheSceneHasMirrorOrGlass) {
  ClContext cl;
  PhotonSettings ps;
  ps.global_photons = 20000;
  ps.caustic_photons = 20000;
  Scene box = load_scene(test::source_path("scenes/cornell-box"));
  ClScene bcs(cl, box);
  PhotonMaps mb = trace_photon_maps(cl, bcs, box, ps);
  EXPECT_FALSE(mb.has_caustic_map);
  EXPECT_TRUE(mb.caustic.empty());
  Scene caus = load_scene(test::source_path("scenes/cornell-caustics"));
  ClScene ccs(cl, caus);
  PhotonMaps mc = trace_photon_maps(cl, ccs, caus, ps);
  EXPECT_TRUE(mc.has_caustic_map);
  EXPECT_EQ(mc.specular_spheres.size(), 2u);
  EXPECT_GT(mc.caustic.size(), 1000u);
  for (const RgPhoton& p : mc.caustic) {
    ASSERT_EQ(p.prev, RG_PREV_SPECULAR);
    ASSERT_TRUE(p.caustic_path);  // the aimed pass's L S+ D photons only
  }
  // The global pass's L ..D S+ D photons, kept apart (their power is another pass's).
  for (const RgPhoton& p : mc.caustic_via_diffuse) {
    ASSERT_EQ(p.prev, RG_PREV_SPECULAR);
    ASSERT_FALSE(p.caustic_path);
  }
}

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
