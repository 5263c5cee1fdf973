// The irradiance on the model (host/stages/photons/irradiance_lattice.h) in the furnace
// box, whose irradiance is pi everywhere: unbiased at edges and corners, with the
// k-NN estimate's Poisson noise, and within 2% everywhere with the fixed-radius one.
#include <gtest/gtest.h>
#include <numbers>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <random>
#include <thread>

#include "host/opencl/cl_context.h"
#include "host/opencl/cl_scene.h"
#include "host/scene/bvh.h"
#include "host/scene/kd_tree.h"
#include "host/scene/scene_generator.h"
#include "host/stages/photons/irradiance_lattice.h"
#include "host/stages/photons/photon_density.h"
#include "host/stages/photons/photon_map.h"
#include "tests/test_scenes.h"

namespace rg {
namespace {

using test::furnace_box;

// irradiance is pi at every point, edges and corners included).
struct FurnaceStats {
  std::size_t n = 0, edge = 0;
  double mean = 0.0, sd = 0.0, max_dev = 0.0, edge_mean = 0.0;
};

IrradianceLattice furnace_lattice(const Scene& s, const DensitySettings& d, unsigned photons,
                                  LatticeSettings ls) {
  ClContext cl;
  ClScene cs(cl, s);
  PhotonStageSettings ps;
  ps.global_photons = photons;
  ps.caustic_photons = 0;
  PhotonMaps m = trace_photon_maps(cl, cs, s, ps, 1);
  const DensityGeometry geo = density_geometry(s, cs.arrays, d.max_radius);
  PhotonDensity dens(cl, m.global, &geo);
  ls.inset = kInsetRayEpsilons * cs.arrays.ray_epsilon;  // as the renderer's
  return precompute_irradiance(s, dens, m.global.size(), d, ls);
}

// Every lattice sample of the scene: its triangle, position and E / pi.
template <class F>
void for_each_sample(const Scene& s, const IrradianceLattice& L, F&& f) {
  for (std::size_t t = 0; t < s.triangles.size(); ++t) {
    const RgTriangle& tr = s.triangles[t];
    const glm::vec3 v0(tr.v0[0], tr.v0[1], tr.v0[2]), v1(tr.v1[0], tr.v1[1], tr.v1[2]),
        v2(tr.v2[0], tr.v2[1], tr.v2[2]);
    const std::size_t lv = L.tri_level[t];
    std::size_t idx = L.tri_first[t];
    for (std::size_t i = 0; i <= lv; ++i)
      for (std::size_t j = 0; j + i <= lv; ++j, ++idx) {
        const float b1 = float(i) / float(lv), b2 = float(j) / float(lv);
        f(t, v0 * (1 - b1 - b2) + v1 * b1 + v2 * b2, L.irradiance[3 * idx] / std::numbers::pi);
      }
  }
}

FurnaceStats furnace_irradiance(const DensitySettings& d, unsigned photons, float spacing) {
  const Scene s = furnace_box("newmtl wall\nKd 0.5 0.5 0.5\nKe 0.5 0.5 0.5\n");
  LatticeSettings ls;
  ls.spacing = spacing;
  const IrradianceLattice L = furnace_lattice(s, d, photons, ls);
  FurnaceStats st;
  double sum = 0.0, sum2 = 0.0, edge_sum = 0.0;
  for_each_sample(s, L, [&](std::size_t, const glm::vec3& p, double e) {
    int on_face = 0;  // 2 on an edge, 3 at a corner
    for (int k = 0; k < 3; ++k) on_face += std::fabs(std::fabs(p[k]) - 1.0f) < 1e-4f;
    sum += e;
    sum2 += e * e;
    st.max_dev = std::max(st.max_dev, std::fabs(e - 1.0));
    ++st.n;
    if (on_face >= 2) {
      edge_sum += e;
      ++st.edge;
    }
  });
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

// A finely tessellated sphere in the furnace reads pi too (it sees only the walls, of
// radiance 1). Its triangles are shorter than the spacing, so the lattice keeps their
// corners only, and those are shared: one estimate per vertex, where each triangle
// used to have three of its own (a 1M-triangle sphere spent 85 s on them).
TEST(Photons, FurnaceIrradianceOnAFineSphereFromSharedCorners) {
  Scene s = furnace_box("newmtl wall\nKd 0.5 0.5 0.5\nKe 0.5 0.5 0.5\n");
  const std::size_t walls = s.triangles.size();
  s.object_names.push_back("sphere");
  add_uv_sphere(s, {0.0, 0.0, 0.0}, 0.5, 20000, s.tri_material[0],
                static_cast<int>(s.object_names.size()) - 1);
  const std::size_t sphere_tris = s.triangles.size() - walls;
  DensitySettings d;
  d.k = 100;
  d.max_radius = 0.5f;
  LatticeSettings ls;
  ls.spacing = 0.05f;
  const IrradianceLattice L = furnace_lattice(s, d, 1000000, ls);
  std::size_t wall_samples = 0;
  for (std::size_t t = 0; t < walls; ++t)
    wall_samples += (L.tri_level[t] + 1) * (L.tri_level[t] + 2) / 2;
  double sum = 0.0, sum2 = 0.0;
  std::size_t n = 0;
  for (std::size_t t = walls; t < s.triangles.size(); ++t) {
    ASSERT_EQ(L.tri_level[t], 1u) << t;
    for (std::size_t k = 0; k < 3; ++k, ++n) {
      const double e = L.irradiance[3 * (L.tri_first[t] + k)] / std::numbers::pi;
      sum += e;
      sum2 += e * e;
    }
  }
  const double mean = sum / double(n),
               sd = std::sqrt(std::max(0.0, sum2 / double(n) - mean * mean));
  const double per_tri = double(L.estimates - wall_samples) / double(sphere_tris);
  std::printf("fine sphere: %zu triangles, %.3f estimates a triangle; E/pi mean %.4f, sd %.4f\n",
              sphere_tris, per_tri, mean, sd);
  // A closed mesh has V = T/2 + 2 vertices; the UV sphere's seam adds its 2n copies.
  EXPECT_GT(per_tri, 0.49);
  EXPECT_LT(per_tri, 0.52);
  EXPECT_NEAR(mean, 1.0, 0.01);  // ~10k estimates of 10% noise, neighbours correlated
  EXPECT_GT(sd, 0.07);           // k-NN noise, as on the walls
  EXPECT_LT(sd, 0.13);
}

// Quads of the walls' albedo, not emitting, lying in the furnace's ceiling and floor
// planes and overlapping them (as a model's decals and doubled faces do): the radiance
// is still 1 and the irradiance pi everywhere, and the photons there land on one or the
// other of the two, a single layer. Dividing by the area of both read them at 0.55 on
// the quads and 0.83 on the walls beside them (stacked_surfaces.h). (A quad stacked a
// little under the ceiling cannot be checked here: the furnace ceiling above it emits
// into the gap, whose photons then lie above one another, where in a scene the gap is
// dark.)
TEST(Photons, FurnaceIrradianceOnAndBesideCoplanarQuads) {
  Scene s = furnace_box("newmtl wall\nKd 0.5 0.5 0.5\nKe 0.5 0.5 0.5\n");
  const std::size_t walls = s.triangles.size();
  s.object_names.push_back("quads");
  // Not emitting: the region the two share then emits photons once, as it is seen once.
  RgMaterial m = s.materials[s.tri_material[0]];
  m.emission[0] = m.emission[1] = m.emission[2] = 0.0f;
  s.materials.push_back(m);
  s.material_names.push_back("quad");
  auto quad = [&](float y, float lo, float hi, bool up) {
    const float c[4][3] = {{lo, y, lo}, {hi, y, lo}, {hi, y, hi}, {lo, y, hi}};
    for (const auto& f : {std::array<int, 3>{0, 2, 1}, std::array<int, 3>{0, 3, 2}}) {
      RgTriangle t{};
      float* v[3] = {t.v0, t.v1, t.v2};
      for (int k = 0; k < 3; ++k)  // facing +y wound 0 2 1 seen from above; -y the reverse
        std::memcpy(v[k], c[f[up ? k : (3 - k) % 3]], sizeof(c[0]));
      s.triangles.push_back(t);
      s.tri_material.push_back(static_cast<int>(s.materials.size()) - 1);
      s.tri_object.push_back(static_cast<int>(s.object_names.size()) - 1);
    }
  };
  quad(1.0f, -0.4f, 0.4f, false);  // on the ceiling
  quad(-1.0f, -0.5f, 0.3f, true);  // on the floor
  DensitySettings d;
  d.k = 100;
  d.max_radius = 0.5f;
  d.range_count = 2000;  // 2% noise an estimate
  LatticeSettings ls;
  ls.spacing = 0.05f;
  const IrradianceLattice L = furnace_lattice(s, d, 1000000, ls);
  // Means over the samples within 0.3 of a quad's edges, on the walls and on the quads.
  double wall_sum = 0.0, quad_sum = 0.0;
  std::size_t wall_n = 0, quad_n = 0;
  for_each_sample(s, L, [&](std::size_t t, const glm::vec3& p, double e) {
    if (std::fabs(std::fabs(p.y) - 1.0f) > 1e-4f) return;
    // Distance from the edge of the square [lo, hi]^2 (in x, z) in that plane.
    const float lo = p.y > 0.0f ? -0.4f : -0.5f, hi = p.y > 0.0f ? 0.4f : 0.3f;
    if (std::fabs(std::max({lo - p.x, p.x - hi, lo - p.z, p.z - hi})) > 0.3f) return;
    (t < walls ? wall_sum : quad_sum) += e;
    ++(t < walls ? wall_n : quad_n);
  });
  std::printf(
      "furnace E/pi within 0.3 of the coplanar quads' edges: walls %.4f (%zu samples), "
      "quads %.4f (%zu)\n",
      wall_sum / double(wall_n), wall_n, quad_sum / double(quad_n), quad_n);
  ASSERT_GT(wall_n, 1000u);
  ASSERT_GT(quad_n, 500u);
  EXPECT_NEAR(wall_sum / double(wall_n), 1.0, 0.02);
  EXPECT_NEAR(quad_sum / double(quad_n), 1.0, 0.02);
}

// Where the spacing's floor binds (the render's: a quarter of a pixel's footprint), the
// lattice is coarser than the photon count alone would make it, and each estimate widens
// to use the photons its larger share of the surface holds: the samples fall by the
// area ratio and so does the variance (a k-NN estimate would keep its 10% noise).
TEST(Photons, FurnaceLatticeAtItsSpacingFloorUsesEveryPhoton) {
  const Scene s = furnace_box("newmtl wall\nKd 0.5 0.5 0.5\nKe 0.5 0.5 0.5\n");
  DensitySettings d;
  d.k = 100;
  d.max_radius = 0.5f;
  LatticeSettings ls;
  ls.photons_per_sample = 25.0f;  // the render's, for k = 100
  const IrradianceLattice natural = furnace_lattice(s, d, 1000000, ls);
  ls.min_spacing = 4.0f * natural.spacing;
  const IrradianceLattice L = furnace_lattice(s, d, 1000000, ls);
  double sum = 0.0, sum2 = 0.0;
  for (std::size_t i = 0; i < L.samples(); ++i) {
    const double e = L.irradiance[3 * i] / std::numbers::pi;
    sum += e;
    sum2 += e * e;
  }
  const double n = double(L.samples()), mean = sum / n;
  const double sd = std::sqrt(std::max(0.0, sum2 / n - mean * mean));
  std::printf("spacing %.4f -> %.4f, samples %zu -> %zu, range count %u: E/pi mean %.4f, sd %.4f\n",
              natural.spacing, L.spacing, natural.samples(), L.samples(), L.range_count, mean, sd);
  EXPECT_EQ(natural.range_count, 0u);
  EXPECT_FLOAT_EQ(L.spacing, ls.min_spacing);
  EXPECT_EQ(L.range_count, 1600u);  // 16 x k
  EXPECT_LT(L.samples(), natural.samples() / 10);
  EXPECT_NEAR(mean, 1.0, 0.005);
  // Poisson noise of 1600 photons is 2.5%; below 4% the estimates are wider than k-NN.
  EXPECT_GT(sd, 0.015);
  EXPECT_LT(sd, 0.04);
}

}  // namespace
}  // namespace rg
