// The rasterized final gather (host/stages/gather/final_gather.h) against what it must
// compute: the analytic furnace (a closed box of uniform radiance gives a E0 at every point, up to
// the direction set's quadrature), brute-force CPU ray casting per (point, direction)
// on the Cornell box, depth peeling against fragment lists on both Cornell scenes, and
// a node-buffer overflow that must change nothing. Every test also asserts that the
// validation layer stayed silent.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "host/scene/scene.h"
#include "host/stages/gather/final_gather.h"
#include "host/stages/photons/irradiance_lattice.h"
#include "host/stages/primary/gbuffer_pass.h"
#include "tests/test_scenes.h"
#include "vk/context.h"
#include "vk/scene_geometry.h"

namespace rg {
namespace {

using namespace rg::test;

D3 add(D3 a, D3 b) {
  return {a[0] + b[0], a[1] + b[1], a[2] + b[2]};
}
D3 mul(D3 a, double s) {
  return {a[0] * s, a[1] * s, a[2] * s};
}
D3 normalized(D3 a) {
  return mul(a, 1.0 / std::sqrt(dot(a, a)));
}
const char* name_of(GatherMethod m) {
  return gather_method_name(m);
}

// The gather's view of a lattice and per-triangle albedo.
GatherShading shading_of(const IrradianceLattice& L, const std::vector<float>& albedo) {
  return {albedo, L.tri_first, L.tri_level, L.tri_back_first, L.irradiance};
}

// Spherical Fibonacci directions (uniform over the sphere), each with its own texel
// jitter from a 2D golden-ratio sequence.
std::vector<GatherDirection> fibonacci_directions(uint32_t n) {
  std::vector<GatherDirection> out(n);
  const double golden = (1.0 + std::sqrt(5.0)) / 2.0;
  for (uint32_t i = 0; i < n; ++i) {
    const double z = 1.0 - (2.0 * i + 1.0) / n;
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    const double phi = 2.0 * std::numbers::pi * (i / golden - std::floor(i / golden));
    GatherDirection& d = out[i];
    d.dir[0] = static_cast<float>(r * std::cos(phi));
    d.dir[1] = static_cast<float>(r * std::sin(phi));
    d.dir[2] = static_cast<float>(z);
    const double j1 = 0.5 + i * 0.7548776662466927, j2 = 0.5 + i * 0.5698402909980532;
    d.jitter[0] = static_cast<float>(j1 - std::floor(j1));
    d.jitter[1] = static_cast<float>(j2 - std::floor(j2));
  }
  return out;
}

// A lattice with the layout of precompute_irradiance (host/stages/photons/irradiance_lattice.cpp)
// and E = field(sample position) on every triangle with diffuse[t].
IrradianceLattice synthetic_lattice(const std::vector<RgTriangle>& tris,
                                    const std::vector<bool>& diffuse, float spacing,
                                    const std::function<D3(D3)>& field) {
  IrradianceLattice L;
  L.spacing = spacing;
  L.tri_first.assign(tris.size(), 0);
  L.tri_level.assign(tris.size(), 0);
  for (std::size_t t = 0; t < tris.size(); ++t) {
    L.tri_first[t] = static_cast<rg_u32>(L.samples());
    if (!diffuse[t]) continue;
    const glm::vec3 v0(tris[t].v0[0], tris[t].v0[1], tris[t].v0[2]);
    const glm::vec3 e1 = glm::vec3(tris[t].v1[0], tris[t].v1[1], tris[t].v1[2]) - v0;
    const glm::vec3 e2 = glm::vec3(tris[t].v2[0], tris[t].v2[1], tris[t].v2[2]) - v0;
    const float longest = std::max({glm::length(e1), glm::length(e2), glm::length(e2 - e1)});
    const std::size_t n =
        std::clamp<std::size_t>(static_cast<std::size_t>(std::ceil(longest / spacing)), 1, 512);
    L.tri_level[t] = static_cast<rg_u32>(n);
    for (std::size_t i = 0; i <= n; ++i)
      for (std::size_t j = 0; j + i <= n; ++j) {
        const float fn = static_cast<float>(n);
        const glm::vec3 p =
            v0 + (static_cast<float>(i) / fn) * e1 + (static_cast<float>(j) / fn) * e2;
        const D3 e = field({p.x, p.y, p.z});
        for (int c = 0; c < 3; ++c) L.irradiance.push_back(static_cast<float>(e[c]));
      }
  }
  return L;
}

struct SceneSetup {
  Scene scene;
  std::vector<bool> diffuse;
  std::vector<float> albedo;
};
SceneSetup setup_of(Scene scene) {
  SceneSetup s;
  s.diffuse.resize(scene.triangles.size());
  s.albedo.assign(scene.triangles.size() * 3, 0.0f);
  for (std::size_t t = 0; t < scene.triangles.size(); ++t) {
    const RgMaterial& m = scene.materials[scene.tri_material[t]];
    s.diffuse[t] = m.type == RG_MAT_DIFFUSE;
    if (s.diffuse[t])
      for (int c = 0; c < 3; ++c) s.albedo[3 * t + c] = m.color[c];
  }
  s.scene = std::move(scene);
  return s;
}

// A smooth, distinct field per channel over a scene of size `scale`.
D3 smooth_field(D3 p, double scale) {
  const D3 q = mul(p, 1.0 / scale);
  return {1.0 + 0.5 * std::sin(5.0 * q[0]), 1.0 + 0.5 * std::cos(4.0 * q[1] + 1.0),
          1.0 + 0.4 * std::sin(3.0 * (q[0] + q[2]))};
}

RgGatherPoint point_at(D3 pos, D3 normal) {
  RgGatherPoint g{};
  for (int a = 0; a < 3; ++a) {
    g.pos[a] = static_cast<float>(pos[a]);
    g.normal[a] = static_cast<float>(normal[a]);
  }
  return g;
}

// Points on random diffuse triangles (area-weighted), on the front face.
std::vector<RgGatherPoint> random_points(const SceneSetup& s, std::size_t count, unsigned seed) {
  const std::vector<RgTriangle>& tris = s.scene.triangles;
  std::vector<double> cdf;
  double total = 0.0;
  for (std::size_t t = 0; t < tris.size(); ++t) {
    const D3 v0 = d3(tris[t].v0);
    const D3 n = cross(sub(d3(tris[t].v1), v0), sub(d3(tris[t].v2), v0));
    total += s.diffuse[t] ? std::sqrt(dot(n, n)) : 0.0;
    cdf.push_back(total);
  }
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<RgGatherPoint> out;
  while (out.size() < count) {
    const auto t = static_cast<std::size_t>(
        std::lower_bound(cdf.begin(), cdf.end(), u(rng) * total) - cdf.begin());
    if (t >= tris.size()) continue;
    double b1 = u(rng), b2 = u(rng);
    if (b1 + b2 > 1.0) {
      b1 = 1.0 - b1;
      b2 = 1.0 - b2;
    }
    const D3 v0 = d3(tris[t].v0), e1 = sub(d3(tris[t].v1), v0), e2 = sub(d3(tris[t].v2), v0);
    out.push_back(point_at(add(v0, add(mul(e1, b1), mul(e2, b2))), normalized(cross(e1, e2))));
  }
  return out;
}

// Gather points as cl/gather_points.cl makes them for directly seen diffuse surfaces:
// the G-buffer's hit, pos = v0 + b1 e1 + b2 e2, the geometric normal turned toward the
// camera ray; `jitters` sub-pixel samples per pixel.
std::vector<RgGatherPoint> camera_points(vk::Context& ctx, const SceneSetup& s, int res,
                                         int jitters) {
  const std::vector<RgTriangle>& tris = s.scene.triangles;
  const RgCamera cam = make_camera(s.scene.camera, res, res);
  const vk::SceneGeometry geometry(ctx, tris);
  GBufferPass pass(ctx, geometry);
  std::vector<RgGatherPoint> out;
  for (int k = 0; k < jitters; ++k) {
    const float jx = static_cast<float>((k % 2 + 0.5) / 2.0);
    const float jy = static_cast<float>((k / 2 % 2 + 0.5) / 2.0);
    const std::vector<RgPrimaryHit> texels =
        pass.render(cam, jitters == 1 ? 0.5f : jx, jitters == 1 ? 0.5f : jy);
    for (int py = 0; py < res; ++py)
      for (int px = 0; px < res; ++px) {
        const RgPrimaryHit& tx = texels[static_cast<std::size_t>(py * res + px)];
        if (tx.triangle == RG_NO_TRIANGLE || !s.diffuse[tx.triangle]) continue;
        const RgTriangle& t = tris[tx.triangle];
        const D3 v0 = d3(t.v0), e1 = sub(d3(t.v1), v0), e2 = sub(d3(t.v2), v0);
        const D3 pos = add(v0, add(mul(e1, tx.b1), mul(e2, tx.b2)));
        D3 n = normalized(cross(e1, e2));
        if (dot(n, sub(pos, d3(cam.eye))) > 0.0) n = mul(n, -1.0);
        RgGatherPoint g = point_at(pos, n);
        g.pixel = py * res + px;
        g.triangle = static_cast<int32_t>(tx.triangle);
        g.b1 = tx.b1;
        g.b2 = tx.b2;
        out.push_back(g);
      }
  }
  return out;
}

// relMSE (DESIGN.md) of x against ref, and the largest |x - ref|.
std::pair<double, double> rel_mse(const std::vector<float>& x, const std::vector<float>& ref) {
  double sum = 0.0, worst = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double d = static_cast<double>(x[i]) - ref[i];
    sum += d * d / (static_cast<double>(ref[i]) * ref[i] + 0.01);
    worst = std::max(worst, std::abs(d));
  }
  return {x.empty() ? 0.0 : sum / static_cast<double>(x.size()), worst};
}

// (a) Furnace: inside the closed box [-1,1]^3 (walls facing inward), uniform E0 and
// albedo a everywhere give every wall point sum_w (4/D) a E0 cos = a E0 Q(n), where
// Q(n) = (4/D) sum over the directions above n of cos is the direction set's
// quadrature of the hemisphere integral (exactly 1). Every direction from inside meets
// some wall's front face, so the gather must reproduce a E0 Q(n) to float rounding
// (1e-5), and Q(n) itself is within 1e-3 of 1 for D = 256 and 1e-4 for D = 1024.
// Some points lie within 0.0005 .. 0.04 (0.04 .. 3 texels) of an edge or a corner, and
// some within 1e-7 .. 1e-4 of one: those within 1e-4 texel of the other wall's plane
// passed it as if it were their own, and their rays left the box (seen first in a
// sealed box's render, a point of its back wall 1e-6 from its side wall).
TEST(FinalGather, FurnaceGivesAlbedoTimesIrradiance) {
  const test::MemoryFiles files = test::furnace_scene("", 8, 1);
  SceneSetup s = setup_of(load_scene_from(files, "f/scene.json"));
  const std::vector<RgTriangle>& tris = s.scene.triangles;
  ASSERT_EQ(tris.size(), 12u);
  const D3 e0 = {1.0, 2.0, 3.0};
  const double a[3] = {0.5, 0.3, 0.8};
  for (std::size_t t = 0; t < tris.size(); ++t)
    for (int c = 0; c < 3; ++c) s.albedo[3 * t + c] = static_cast<float>(a[c]);
  const IrradianceLattice lattice =
      synthetic_lattice(tris, std::vector<bool>(tris.size(), true), 0.3f, [&](D3) { return e0; });
  // Wall points, some within a texel of edges and corners.
  std::vector<RgGatherPoint> points = random_points(s, 400, 7);
  for (int k = 0; k < 40; ++k) {
    const double e =
        0.0005 + 0.001 * k;  // 0.0005 .. 0.04: up to ~5 texels from the corner at res 256
    points.push_back(point_at({-1.0 + e, -1.0, -1.0 + 2 * e}, {0, 1, 0}));
    points.push_back(point_at({1.0, 0.3 - e, 1.0 - e}, {-1, 0, 0}));
  }
  for (double e : {1e-7, 3e-7, 1e-6, 3e-6, 1e-5, 1e-4}) {
    points.push_back(point_at({1.0 - e, 0.2, -1.0}, {0, 0, 1}));
    points.push_back(point_at({-0.4, -1.0 + e, 1.0}, {0, 0, -1}));
    points.push_back(point_at({1.0, 0.3 - e, 1.0 - e}, {-1, 0, 0}));
  }
  vk::Context ctx(vk::VkOptions{.device = "", .validation = true});
  const vk::SceneGeometry geometry(ctx, tris);
  for (GatherMethod method : {GatherMethod::lists, GatherMethod::peel}) {
    FinalGather gather(ctx, geometry, shading_of(lattice, s.albedo),
                       FinalGatherSettings{.method = method});
    for (uint32_t d : {256u, 1024u}) {
      const std::vector<GatherDirection> dirs = fibonacci_directions(d);
      const std::vector<float> e = gather.irradiance(points, dirs);
      ASSERT_EQ(e.size(), points.size() * 3);
      double worst_q = 0.0, worst_gather = 0.0;
      for (std::size_t i = 0; i < points.size(); ++i) {
        const D3 n = d3(points[i].normal);
        double q = 0.0;
        for (const GatherDirection& g : dirs) q += std::max(0.0, dot(n, d3(g.dir)));
        q *= 4.0 / d;
        worst_q = std::max(worst_q, std::abs(q - 1.0));
        for (int c = 0; c < 3; ++c) {
          const double want = a[c] * e0[c] * q;
          worst_gather = std::max(worst_gather, std::abs(e[3 * i + c] - want) / want);
        }
      }
      std::printf(
          "furnace, %s, D=%u: worst |E - a E0 Q| / (a E0 Q) %.2e, worst |Q - 1| %.2e, %.3f s, "
          "%u layers\n",
          name_of(method), d, worst_gather, worst_q, gather.last_device_seconds(),
          gather.last_layers());
      EXPECT_LT(worst_gather, 1e-5) << name_of(method) << " D=" << d;
      EXPECT_LT(worst_q, d == 256 ? 1e-3 : 1e-4) << "D=" << d;
      // A convex box: every texel's line meets two walls, plus the walls' edges drawn as
      // lines (final_gather.cpp) where they cross it.
      EXPECT_GE(gather.last_layers(), 2u);
    }
  }
  EXPECT_EQ(ctx.validation_message_count(), 0u) << joined(ctx.validation_messages());
}

// The ray the gather traces (FinalGather::irradiance): from x (normal n) along w, the
// nearest triangle met but those whose plane holds x (its own, a coplanar neighbour) and
// those met from behind within `offset` (a neighbour's plane past a convex edge next to
// x), with gather_resolve.comp's test for "in the plane": parallel to x's, and within 1e-4
// of the offset (a texel) plus 4e-7 of x's largest coordinate (about 3 float steps).
CpuHit gather_cast(const std::vector<RgTriangle>& tris, D3 x, D3 n, D3 w, double offset) {
  CpuHit best;
  bool best_back = false;
  for (std::size_t i = 0; i < tris.size(); ++i) {
    const RgTriangle& t = tris[i];
    const std::optional<CpuHit> h = ray_triangle(t, x, w);
    if (!h || !(h->t > 0.0)) continue;
    const D3 v0 = d3(t.v0), nt = cross(sub(d3(t.v1), v0), sub(d3(t.v2), v0));
    // At a tie (within 1e-5) a front face beats a back face (gather_resolve.comp's
    // beats(): a two-sided surface of two triangles wound opposite ways), else the first.
    const bool back = dot(nt, w) > 0.0;
    if (best.t >= 0.0) {
      const bool tie = std::abs(h->t - best.t) <= 1e-5 * std::max(h->t, best.t);
      if (tie ? !(best_back && !back) : h->t >= best.t) continue;
    }
    const double len = std::sqrt(dot(nt, nt));
    const double mag = std::max({std::abs(x[0]), std::abs(x[1]), std::abs(x[2])});
    if (std::abs(dot(nt, sub(x, v0))) <= (1e-4 * offset + 4e-7 * mag) * len &&
        std::abs(dot(nt, n)) >= (1.0 - 1e-5) * len * std::sqrt(dot(n, n)))
      continue;
    if (back && h->t < offset) continue;
    best = {static_cast<int>(i), h->t, h->b1, h->b2};
    best_back = back;
  }
  return best;
}

// What one direction w (cos c at x) adds to channel 0 of x's gather, by the ray cast's
// hit h: 4 c albedo E at the hit on a front face, 0 on a back face or a miss.
double cast_share(const SceneSetup& s, const IrradianceLattice& lattice, const CpuHit& h, D3 w,
                  double c) {
  if (h.triangle < 0) return 0.0;
  const RgTriangle& t = s.scene.triangles[static_cast<std::size_t>(h.triangle)];
  const D3 nt = cross(sub(d3(t.v1), d3(t.v0)), sub(d3(t.v2), d3(t.v0)));
  if (dot(nt, w) >= 0.0) return 0.0;
  return 4.0 * c * s.albedo[3 * static_cast<std::size_t>(h.triangle)] *
         lattice.at(h.triangle, static_cast<float>(h.b1), static_cast<float>(h.b2)).x;
}

// Every (point, direction) pair the gather integrates (x's normal toward w), one direction
// at a time: visit(i, w, c, h, got) with the ray cast's hit h (gather_cast) and the
// gather's channel 0.
template <class Visit>
void for_each_pair(FinalGather& gather, const std::vector<RgTriangle>& tris,
                   const std::vector<RgGatherPoint>& points,
                   const std::vector<GatherDirection>& dirs, Visit visit) {
  const double offset = gather.normal_offset();
  for (const GatherDirection& g : dirs) {
    const std::vector<float> e = gather.irradiance(points, {g});
    const D3 w = normalized(d3(g.dir));
    for (std::size_t i = 0; i < points.size(); ++i) {
      const D3 n = d3(points[i].normal);
      const double c = dot(n, w);
      if (c <= 0.0) continue;
      visit(i, w, c, gather_cast(tris, d3(points[i].pos), n, w, offset),
            static_cast<double>(e[3 * i]));
    }
  }
}

// Whether the 16 rays parallel to x + t w, shifted by one and by two texels around it
// (8 each, started in x's plane, normal n), all meet the triangle the centre ray meets
// (or all miss): no silhouette or edge within the two texels that x's texel and the
// fallback texels next to it reach (gather_resolve.comp).
bool clean_pair(const std::vector<RgTriangle>& tris, D3 o, D3 w, D3 n, double texel, double offset,
                int triangle) {
  const D3 helper = std::abs(w[0]) < 0.9 ? D3{1, 0, 0} : D3{0, 1, 0};
  const D3 r = normalized(cross(w, helper)), u = cross(w, r);
  const double c = dot(n, w);
  for (int k = 0; k < 16; ++k) {
    const double ang = k * std::numbers::pi / 4.0, reach = (k < 8 ? 1.0 : 2.0) * texel;
    D3 shift = add(mul(r, reach * std::cos(ang)), mul(u, reach * std::sin(ang)));
    shift = add(shift, mul(w, -dot(n, shift) / c));  // in x's plane
    if (gather_cast(tris, add(o, shift), n, w, offset).triangle != triangle) return false;
  }
  return true;
}

// (b) The Cornell box against CPU ray casting, one direction at a time so every
// (point, direction) pair is compared: 200 points on its surfaces, 64 directions, a
// smooth lattice. The reference casts the estimator's ray (gather_cast()) in double
// over all triangles. A pair is "clean" when rays parallel to it, shifted by one and
// by two texels (8 each around it, started in x's plane) all hit the same triangle as
// the centre ray (or all miss): no silhouette or edge within two texels (the reach of
// x's texel and of the fallback texels next to it, gather_resolve.comp). Clean pairs
// must agree to 1e-3 relative; all but 0.1% of all pairs must agree, and every point's
// sum over the directions to 1e-3.
TEST(FinalGather, MatchesCpuRayCastOnCornellBox) {
  const SceneSetup s = setup_of(load_scene(test::source_path("scenes/cornell-box")));
  const std::vector<RgTriangle>& tris = s.scene.triangles;
  const double scale = 556.0;
  const IrradianceLattice lattice =
      synthetic_lattice(tris, s.diffuse, 40.0f, [&](D3 p) { return smooth_field(p, scale); });
  const std::vector<RgGatherPoint> points = random_points(s, 200, 11);
  const std::vector<GatherDirection> dirs = fibonacci_directions(64);
  vk::Context ctx(vk::VkOptions{.device = "", .validation = true});
  const vk::SceneGeometry geometry(ctx, tris);
  for (GatherMethod method : {GatherMethod::lists, GatherMethod::peel}) {
    FinalGather gather(ctx, geometry, shading_of(lattice, s.albedo),
                       FinalGatherSettings{.method = method});
    const double offset = gather.normal_offset();
    const double texel = 2.0 * gather.radius() / (256 - 1);
    int pairs = 0, clean = 0, clean_bad = 0, bad = 0, lit = 0;
    double worst_clean = 0.0;
    std::vector<double> sum_gpu(points.size(), 0.0), sum_cpu(points.size(), 0.0);
    for_each_pair(
        gather, tris, points, dirs, [&](std::size_t i, D3 w, double c, CpuHit h, double got) {
          ++pairs;
          const double want = cast_share(s, lattice, h, w, c);  // channel 0
          lit += want > 0.0;
          const bool is_clean = clean_pair(tris, d3(points[i].pos), w, d3(points[i].normal), texel,
                                           offset, h.triangle);
          const double err = std::abs(got - want) / std::max(want, 1e-3);
          sum_gpu[i] += got;
          sum_cpu[i] += want;
          const bool same = err <= 1e-3;
          bad += !same;
          if (is_clean) {
            ++clean;
            worst_clean = std::max(worst_clean, err);
            if (!same && ++clean_bad <= 5)
              ADD_FAILURE() << name_of(method) << ": point " << i << " dir (" << w[0] << ", "
                            << w[1] << ", " << w[2] << "): gather " << got << ", ray cast " << want
                            << " (hit " << h.triangle << ")";
          }
        });
    double worst_sum = 0.0;
    for (std::size_t i = 0; i < points.size(); ++i)
      if (sum_cpu[i] > 0.0)
        worst_sum = std::max(worst_sum, std::abs(sum_gpu[i] - sum_cpu[i]) / sum_cpu[i]);
    std::printf(
        "cornell box vs ray cast, %s: %d pairs (%d lit), %d clean (worst rel err %.2e, %d off), "
        "%d pairs off in all (%.2f%%); worst per-point sum error %.2e\n",
        name_of(method), pairs, lit, clean, worst_clean, clean_bad, bad, 100.0 * bad / pairs,
        worst_sum);
    EXPECT_GT(lit, pairs / 2);
    EXPECT_GT(clean, pairs * 7 / 10);
    EXPECT_EQ(clean_bad, 0);
    // Measured: no pair off, worst per-point sum 1.4e-7 (48 pairs off and 0.22 while the
    // rays started a texel off the surface and planes past the open front stood in).
    EXPECT_LE(bad, pairs / 1000);
    EXPECT_LT(worst_sum, 1e-3);
  }
  EXPECT_EQ(ctx.validation_message_count(), 0u) << joined(ctx.validation_messages());
}

// (b') The distances the irradiance cache's pilot measures (FinalGather::
// inverse_distances), against the same CPU ray casts: per (point, direction) 1 / lambda
// of the nearest surface, either face, or 0 for a miss (or a plane within two texels).
// Clean pairs (as in (b)) must agree to 1e-3 relative, all but 0.1% of all pairs too.
TEST(FinalGather, InverseDistancesMatchCpuRayCastOnCornellBox) {
  const SceneSetup s = setup_of(load_scene(test::source_path("scenes/cornell-box")));
  const std::vector<RgTriangle>& tris = s.scene.triangles;
  const IrradianceLattice lattice =
      synthetic_lattice(tris, s.diffuse, 40.0f, [&](D3 p) { return smooth_field(p, 556.0); });
  const std::vector<RgGatherPoint> points = random_points(s, 200, 13);
  const std::vector<GatherDirection> dirs = fibonacci_directions(64);
  vk::Context ctx(vk::VkOptions{.device = "", .validation = true});
  const vk::SceneGeometry geometry(ctx, tris);
  for (GatherMethod method : {GatherMethod::lists, GatherMethod::peel}) {
    FinalGather gather(ctx, geometry, shading_of(lattice, s.albedo),
                       FinalGatherSettings{.method = method});
    const double offset = gather.normal_offset();
    const double texel = 2.0 * gather.radius() / (256 - 1);
    int pairs = 0, clean = 0, clean_bad = 0, bad = 0, hits = 0;
    for (const GatherDirection& g : dirs) {
      const std::vector<float> inv = gather.inverse_distances(points, {g});
      ASSERT_EQ(inv.size(), points.size());
      const D3 w = normalized(d3(g.dir));
      for (std::size_t i = 0; i < points.size(); ++i) {
        const D3 n = d3(points[i].normal);
        const double c = dot(n, w);
        if (c <= 0.0) {
          EXPECT_EQ(inv[i], 0.0f) << name_of(method) << ": point " << i << " behind its normal";
          continue;
        }
        ++pairs;
        const D3 o = d3(points[i].pos);
        const CpuHit h = gather_cast(tris, o, n, w, offset);
        const double want = h.triangle >= 0 ? 1.0 / h.t : 0.0;
        hits += h.triangle >= 0;
        const bool is_clean = clean_pair(tris, o, w, n, texel, offset, h.triangle);
        const double got = inv[i];
        // Where the ray leaves the scene, x's texel may still hold a plane it meets
        // outside its triangle (plane-only, within a texel of an edge): nearer than
        // nothing, so the radius can only shrink, and within the texels x's lookup sees.
        const bool same = want > 0.0 ? std::abs(got - want) <= 1e-3 * want
                                     : got == 0.0 || 1.0 / got <= 2.0 * texel;
        bad += !same;
        if (is_clean) {
          ++clean;
          if (!same && ++clean_bad <= 5)
            ADD_FAILURE() << name_of(method) << ": point " << i << " dir (" << w[0] << ", " << w[1]
                          << ", " << w[2] << "): 1/lambda " << got << ", ray cast " << want;
        }
      }
    }
    std::printf(
        "cornell box distances vs ray cast, %s: %d pairs (%d hit), %d clean (%d off), %d off in "
        "all (%.2f%%)\n",
        name_of(method), pairs, hits, clean, clean_bad, bad, 100.0 * bad / pairs);
    EXPECT_GT(hits, pairs / 2);
    EXPECT_GT(clean, pairs * 7 / 10);
    EXPECT_EQ(clean_bad, 0);
    EXPECT_LE(bad, pairs / 1000);  // measured 2 (44 as above)
  }
  EXPECT_EQ(ctx.validation_message_count(), 0u) << joined(ctx.validation_messages());
}

// (b''') A non-manifold fin (degenerate: three two-sided quads on one vertical edge, 120
// degrees apart, each quad two triangles wound each way), from points on every face
// within 0.5 mm .. 1.5 texels of the shared edge, one direction at a time against the
// ray cast: all but 0.1% of the pairs must agree to 1e-3, both methods (measured: 2 of
// 3072 off, a ray grazing one quad's plane 1 degree off it, from 4 mm beside the edge;
// hardly any pair is clean as (b) means it, all points being by the edge). Two faults
// were found here (the fin's pixels read twice the reference's indirect): a quad's plane
// past the edge, behind the point's own plane, stood in as a wall across the room's open
// front (3.6 times the irradiance 1.5 mm from the edge); and of a two-sided quad's
// triangles met at one lambda the first in index order won, so half the quads showed
// their unlit back.
TEST(FinalGather, TwoSidedFinMatchesCpuRayCast) {
  const SceneSetup s = setup_of(load_scene(test::source_path("scenes/hard/degenerate")));
  const std::vector<RgTriangle>& tris = s.scene.triangles;
  const IrradianceLattice lattice =
      synthetic_lattice(tris, s.diffuse, 0.02f, [&](D3 p) { return smooth_field(p, 1.0); });
  std::vector<RgGatherPoint> points;
  for (double ang : {0.0, 120.0, 240.0}) {
    const double a = ang * std::numbers::pi / 180.0;
    const D3 along = {std::cos(a), 0.0, std::sin(a)}, n = {-std::sin(a), 0.0, std::cos(a)};
    for (double d : {0.0005, 0.0015, 0.004, 0.01})
      for (double y : {0.1, 0.3}) {
        const D3 pos = add(D3{0.35, y, 0.4}, mul(along, d));
        points.push_back(point_at(pos, n));
        points.push_back(point_at(pos, mul(n, -1.0)));
      }
  }
  const std::vector<GatherDirection> dirs = fibonacci_directions(128);
  vk::Context ctx(vk::VkOptions{.device = "", .validation = true});
  const vk::SceneGeometry geometry(ctx, tris);
  for (GatherMethod method : {GatherMethod::lists, GatherMethod::peel}) {
    FinalGather gather(ctx, geometry, shading_of(lattice, s.albedo),
                       FinalGatherSettings{.method = method});
    int pairs = 0, bad = 0;
    std::string first_off;
    for_each_pair(
        gather, tris, points, dirs, [&](std::size_t i, D3 w, double c, CpuHit h, double got) {
          ++pairs;
          const double want = cast_share(s, lattice, h, w, c);
          if (std::abs(got - want) <= 1e-3 * std::max(want, 1e-3)) return;
          if (++bad <= 5)
            first_off += "\npoint " + std::to_string(i) + " dir (" + std::to_string(w[0]) + ", " +
                         std::to_string(w[1]) + ", " + std::to_string(w[2]) + "): gather " +
                         std::to_string(got) + ", ray cast " + std::to_string(want) + " (hit " +
                         std::to_string(h.triangle) + ")";
        });
    std::printf("fin vs ray cast, %s: %d pairs, %d off\n", name_of(method), pairs, bad);
    EXPECT_LE(bad, pairs / 1000) << name_of(method) << first_off;
  }
  EXPECT_EQ(ctx.validation_message_count(), 0u) << joined(ctx.validation_messages());
}

// (b'') The gather does not see through a curved mesh's outline: on cornell-caustics,
// the (point, direction) pairs whose CPU ray cast meets a mirror or glass sphere first
// (albedo 0, so the gather must add nothing) against what the gather added. Near an
// outline the sphere's triangles are seen edge-on and the one a ray meets covers no
// texel centre; its neighbours' planes are met within a texel across the ray but far
// along their planes. Measured: 5.2% of these pairs leaked while the tolerance was
// taken along the plane (cornell-caustics' indirect mean read +1.4%), 0.52% now; the
// bound is 2x that.
TEST(FinalGather, DoesNotSeeThroughTheSpheresOutlines) {
  const SceneSetup s = setup_of(load_scene(test::source_path("scenes/cornell-caustics")));
  const std::vector<RgTriangle>& tris = s.scene.triangles;
  const IrradianceLattice lattice =
      synthetic_lattice(tris, s.diffuse, 40.0f, [&](D3 p) { return smooth_field(p, 556.0); });
  const std::vector<RgGatherPoint> points = random_points(s, 600, 17);
  const std::vector<GatherDirection> dirs = fibonacci_directions(96);
  vk::Context ctx(vk::VkOptions{.device = "", .validation = true});
  const vk::SceneGeometry geometry(ctx, tris);
  FinalGather gather(ctx, geometry, shading_of(lattice, s.albedo), FinalGatherSettings{});
  int on_sphere = 0, leaked = 0;
  for_each_pair(gather, tris, points, dirs, [&](std::size_t, D3, double, CpuHit h, double got) {
    if (h.triangle < 0 || s.diffuse[static_cast<std::size_t>(h.triangle)]) return;
    ++on_sphere;
    leaked += got > 0.0;
  });
  std::printf("cornell-caustics: %d pairs meet a sphere first, %d of them leaked (%.2f%%)\n",
              on_sphere, leaked, 100.0 * leaked / std::max(on_sphere, 1));
  EXPECT_GT(on_sphere, 200);
  EXPECT_LE(leaked * 100, on_sphere);  // at most 1%
  EXPECT_EQ(ctx.validation_message_count(), 0u) << joined(ctx.validation_messages());
}

// (c) Peeling and lists compute the same sum: on camera gather points of both Cornell
// scenes (G-buffer, one point per pixel sample), with a smooth lattice, relMSE < 1e-4
// between them (they are identical but at exact ties). RASTERGI_GATHER_BENCH=1 runs
// the full size (256 x 256 x 4 points, D = 256) and prints the timings.
TEST(FinalGather, PeelAndListsAgreeOnCornellScenes) {
  const bool bench = std::getenv("RASTERGI_GATHER_BENCH") != nullptr;
  vk::Context ctx(vk::VkOptions{.device = "", .validation = true});
  for (const char* name : {"cornell-box", "cornell-caustics"}) {
    const SceneSetup s = setup_of(load_scene(test::source_path(std::string("scenes/") + name)));
    const std::vector<RgTriangle>& tris = s.scene.triangles;
    const glm::vec3 lo = s.scene.bounds_min(), hi = s.scene.bounds_max();
    const double scale = glm::length(hi - lo);
    const IrradianceLattice lattice =
        synthetic_lattice(tris, s.diffuse, static_cast<float>(scale / 60.0),
                          [&](D3 p) { return smooth_field(p, scale); });
    const std::vector<RgGatherPoint> points =
        camera_points(ctx, s, bench ? 256 : 128, bench ? 4 : 1);
    const std::vector<GatherDirection> dirs = fibonacci_directions(bench ? 256 : 32);
    const vk::SceneGeometry geometry(ctx, tris);
    std::vector<float> results[2];
    for (GatherMethod method : {GatherMethod::lists, GatherMethod::peel}) {
      FinalGather gather(ctx, geometry, shading_of(lattice, s.albedo),
                         FinalGatherSettings{.method = method});
      results[method == GatherMethod::peel] = gather.irradiance(points, dirs);
      std::printf(
          "%s, %s: %zu triangles, %zu points, D=%zu, res 256: %.3f s device, peak %.1f MiB, "
          "%u layers, %u overflows\n",
          name, name_of(method), tris.size(), points.size(), dirs.size(),
          gather.last_device_seconds(), static_cast<double>(gather.last_peak_bytes()) / 1048576.0,
          gather.last_layers(), gather.last_overflows());
    }
    const auto [rel, worst] = rel_mse(results[1], results[0]);
    double mean = 0.0;
    for (float v : results[0]) mean += v;
    mean /= static_cast<double>(results[0].size());
    std::printf("%s: peel vs lists relMSE %.2e, max |diff| %.2e (mean E %.3f)\n", name, rel, worst,
                mean);
    EXPECT_LT(rel, 1e-4) << name;
    EXPECT_GT(mean, 0.01) << name;
  }
  EXPECT_EQ(ctx.validation_message_count(), 0u) << joined(ctx.validation_messages());
}

// The gather's noise (host/render/render_error.h) is half the difference of the gathers
// over the directions of even and of odd index, each run on its own (weighing its half
// as D/2 directions), and their mean is the full gather; both methods, several batches.
TEST(FinalGather, NoiseIsTheHalvesDifference) {
  const SceneSetup s = setup_of(load_scene(test::source_path("scenes/cornell-box")));
  const std::vector<RgTriangle>& tris = s.scene.triangles;
  const IrradianceLattice lattice =
      synthetic_lattice(tris, s.diffuse, 40.0f, [&](D3 p) { return smooth_field(p, 556.0); });
  vk::Context ctx(vk::VkOptions{.device = "", .validation = true});
  const vk::SceneGeometry geometry(ctx, tris);
  const std::vector<RgGatherPoint> points = camera_points(ctx, s, 48, 1);
  const std::vector<GatherDirection> dirs = fibonacci_directions(40);
  std::vector<GatherDirection> halves[2];
  for (std::size_t d = 0; d < dirs.size(); ++d) halves[d % 2].push_back(dirs[d]);
  for (GatherMethod method : {GatherMethod::lists, GatherMethod::peel}) {
    FinalGather gather(
        ctx, geometry, shading_of(lattice, s.albedo),
        FinalGatherSettings{.res = 128, .method = method, .max_directions_per_batch = 8});
    const std::vector<float> full = gather.irradiance(points, dirs);
    const std::vector<float> noise = gather.last_noise();
    const std::vector<float> a = gather.irradiance(points, halves[0]);
    const std::vector<float> b = gather.irradiance(points, halves[1]);
    ASSERT_EQ(noise.size(), full.size());
    std::size_t off = 0;
    double sum_noise = 0.0;
    for (std::size_t i = 0; i < full.size(); ++i) {
      const double tol = 1e-5 * (std::abs(a[i]) + std::abs(b[i])) + 1e-9;
      off += !(std::abs(noise[i] - 0.5 * (a[i] - b[i])) <= tol);
      off += !(std::abs(full[i] - 0.5 * (a[i] + b[i])) <= tol);
      sum_noise += std::abs(noise[i]);
    }
    std::printf("%s: %zu values, %zu off, mean |noise| %.3g\n", name_of(method), full.size(), off,
                sum_noise / static_cast<double>(full.size()));
    EXPECT_EQ(off, 0u) << name_of(method);
    EXPECT_GT(sum_noise, 0.0) << name_of(method);
  }
  EXPECT_EQ(ctx.validation_message_count(), 0u) << joined(ctx.validation_messages());
}

// (d) A node buffer far too small for one direction: every batch overflows, is detected
// and rerun (fewer directions, then a larger buffer), and the result is the normal
// run's, bit for bit (both add the directions in the same order).
TEST(FinalGather, ListOverflowIsDetectedAndRerun) {
  const SceneSetup s = setup_of(load_scene(test::source_path("scenes/cornell-box")));
  const std::vector<RgTriangle>& tris = s.scene.triangles;
  const IrradianceLattice lattice =
      synthetic_lattice(tris, s.diffuse, 40.0f, [&](D3 p) { return smooth_field(p, 556.0); });
  vk::Context ctx(vk::VkOptions{.device = "", .validation = true});
  const vk::SceneGeometry geometry(ctx, tris);
  const std::vector<RgGatherPoint> points = camera_points(ctx, s, 64, 1);
  const std::vector<GatherDirection> dirs = fibonacci_directions(24);
  FinalGather normal(ctx, geometry, shading_of(lattice, s.albedo), FinalGatherSettings{.res = 128});
  const std::vector<float> want = normal.irradiance(points, dirs);
  EXPECT_EQ(normal.last_overflows(), 0u);
  FinalGather tiny(ctx, geometry, shading_of(lattice, s.albedo),
                   FinalGatherSettings{.res = 128, .max_list_bytes = 8 * 1000});
  uint32_t reported = 0;
  const std::vector<float> got = tiny.irradiance(points, dirs, [&](uint32_t done, uint32_t total) {
    EXPECT_EQ(total, dirs.size());
    EXPECT_GT(done, reported);
    reported = done;
  });
  EXPECT_EQ(reported, dirs.size());
  std::printf("overflow: %u batches rerun, peak %.2f MiB (normal run %.2f MiB)\n",
              tiny.last_overflows(), static_cast<double>(tiny.last_peak_bytes()) / 1048576.0,
              static_cast<double>(normal.last_peak_bytes()) / 1048576.0);
  EXPECT_GT(tiny.last_overflows(), 0u);
  ASSERT_EQ(got.size(), want.size());
  int differ = 0;
  for (std::size_t i = 0; i < got.size(); ++i) differ += got[i] != want[i];
  EXPECT_EQ(differ, 0);
  EXPECT_EQ(ctx.validation_message_count(), 0u) << joined(ctx.validation_messages());
}

}  // namespace
}  // namespace rg
