// The shadow-mapped direct light against brute force on the CPU: the analytic
// point-light irradiance, lit, shadowed and at contact edges, at three scales; and on
// the Cornell box through the G-buffer against exact CPU visibility. Every test also
// asserts that the validation layer stayed silent.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "host/scene/scene.h"
#include "host/stages/direct/direct_light.h"
#include "host/stages/primary/gbuffer_pass.h"
#include "tests/test_scenes.h"
#include "vk/context.h"
#include "vk/scene_geometry.h"

namespace rg {
namespace {

using namespace rg::test;
// --- Direct light -----------------------------------------------------------------

RgTriangle tri(D3 a, D3 b, D3 c) {
  RgTriangle t{};
  for (int i = 0; i < 3; ++i) {
    t.v0[i] = static_cast<float>(a[i]);
    t.v1[i] = static_cast<float>(b[i]);
    t.v2[i] = static_cast<float>(c[i]);
  }
  return t;
}

// The horizontal square [x0, x1] x [z0, z1] at height y, as two triangles.
void add_quad(std::vector<RgTriangle>& tris, double x0, double z0, double x1, double z1, double y) {
  tris.push_back(tri({x0, y, z0}, {x0, y, z1}, {x1, y, z1}));
  tris.push_back(tri({x0, y, z0}, {x1, y, z1}, {x1, y, z0}));
}

// The closed axis-aligned box [lo, hi], 12 triangles.
void add_box(std::vector<RgTriangle>& tris, D3 lo, D3 hi) {
  for (int axis = 0; axis < 3; ++axis)
    for (int side = 0; side < 2; ++side) {
      const int a = (axis + 1) % 3, b = (axis + 2) % 3;
      D3 q[4];
      const int uv[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
      for (int i = 0; i < 4; ++i) {
        q[i][axis] = side ? hi[axis] : lo[axis];
        q[i][a] = uv[i][0] ? hi[a] : lo[a];
        q[i][b] = uv[i][1] ? hi[b] : lo[b];
      }
      tris.push_back(tri(q[0], q[1], q[2]));
      tris.push_back(tri(q[0], q[2], q[3]));
    }
}

RgGatherPoint floor_point(double x, double z, double scale) {
  RgGatherPoint p{};
  p.pos[0] = static_cast<float>(x * scale);
  p.pos[2] = static_cast<float>(z * scale);
  p.normal[1] = 1.0f;
  return p;
}

RgLightSample light(D3 pos, D3 normal, double power) {
  RgLightSample s{};
  const double len = std::sqrt(dot(normal, normal));
  for (int i = 0; i < 3; ++i) {
    s.pos[i] = static_cast<float>(pos[i]);
    s.normal[i] = static_cast<float>(normal[i] / len);
    s.power[i] = static_cast<float>(power * (i + 1));  // distinct channels
  }
  return s;
}

// P cos cos / d^2 (channel 0), from the same float inputs, in double.
double analytic(const RgGatherPoint& p, const RgLightSample& s) {
  const D3 w = sub(d3(p.pos), d3(s.pos));
  const double d = std::sqrt(dot(w, w));
  const double cos_l = dot(d3(s.normal), w) / (d * std::sqrt(dot(d3(s.normal), d3(s.normal))));
  const double cos_x = -dot(d3(p.normal), w) / d;
  if (cos_l <= 0.0 || cos_x <= 0.0) return 0.0;
  return s.power[0] * cos_l * cos_x / (d * d);
}

class DirectLightTest : public ::testing::TestWithParam<double> {};

// (a) No occluder but the floor itself: every point gets exactly the analytic value,
// out to 88.9 degrees from the normal (no acne), and nothing behind the light's plane.
TEST_P(DirectLightTest, OpenFloorIsAnalyticEverywhere) {
  const double scale = GetParam();
  std::vector<RgTriangle> floor;
  add_quad(floor, -100 * scale, -100 * scale, 100 * scale, 100 * scale, 0.0);
  std::vector<RgGatherPoint> points;
  for (int i = -40; i <= 40; ++i)
    for (int j = -40; j <= 40; ++j) points.push_back(floor_point(1.25 * i, 1.25 * j, scale));
  // Straight down, and tilted so that face seams fall anywhere and part of the floor
  // is behind the light's plane.
  const RgLightSample samples[] = {
      light({0, scale, 0}, {0, -1, 0}, 1.0),
      light({0.3 * scale, scale, -0.2 * scale}, {0.7, -0.4, 0.2}, 2.0)};

  vk::Context ctx(vk::VkOptions{.device = "", .validation = true});
  const vk::SceneGeometry geometry(ctx, floor);
  DirectLight direct(ctx, geometry, DirectLightSettings{});
  for (const RgLightSample& s : samples) {
    const std::vector<float> e = direct.irradiance(points, {s});
    ASSERT_EQ(e.size(), points.size() * 3);
    int bad = 0, dark = 0;
    double worst = 0.0;
    for (std::size_t i = 0; i < points.size(); ++i) {
      const double want = analytic(points[i], s);
      dark += want == 0.0;
      const double err = want == 0.0 ? std::abs(e[3 * i]) : std::abs(e[3 * i] - want) / want;
      worst = std::max(worst, err);
      if (err > (want == 0.0 ? 0.0 : 1e-4) && ++bad <= 5)
        ADD_FAILURE() << "point (" << points[i].pos[0] << ", " << points[i].pos[2] << "): E "
                      << e[3 * i] << ", analytic " << want;
      EXPECT_FLOAT_EQ(e[3 * i + 1], 2.0f * e[3 * i]);
      EXPECT_FLOAT_EQ(e[3 * i + 2], 3.0f * e[3 * i]);
    }
    std::printf("open floor, scale %g: %zu points, %d behind the light, worst rel err %.2e\n",
                scale, points.size(), dark, worst);
    EXPECT_EQ(bad, 0);
  }
  EXPECT_GE(direct.last_device_seconds(), 0.0);
  EXPECT_EQ(ctx.validation_message_count(), 0u) << joined(ctx.validation_messages());
}

// Does the segment (a, b) pass through the open box (lo, hi)? Slab test in double.
bool segment_hits_box(D3 a, D3 b, D3 lo, D3 hi) {
  double t0 = 0.0, t1 = 1.0;
  for (int i = 0; i < 3; ++i) {
    const double d = b[i] - a[i];
    if (d == 0.0) {
      if (a[i] <= lo[i] || a[i] >= hi[i]) return false;
      continue;
    }
    double ta = (lo[i] - a[i]) / d, tb = (hi[i] - a[i]) / d;
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  return t0 < t1;
}

// Runs one sample over floor points and checks the two classes a test states: points
// that must be dark (exactly 0) and points that must be lit (analytic within 1e-4).
struct Classes {
  std::vector<RgGatherPoint> dark, lit;
};
void expect_classes(DirectLight& direct, const Classes& c, const RgLightSample& s,
                    const char* what) {
  ASSERT_GT(c.dark.size(), 20u) << what;
  ASSERT_GT(c.lit.size(), 20u) << what;
  const std::vector<float> dark = direct.irradiance(c.dark, {s});
  const std::vector<float> lit = direct.irradiance(c.lit, {s});
  int leaks = 0, gaps = 0;
  for (std::size_t i = 0; i < c.dark.size(); ++i)
    if (dark[3 * i] != 0.0f && ++leaks <= 5)
      ADD_FAILURE() << what << ": light leaks to (" << c.dark[i].pos[0] << ", " << c.dark[i].pos[2]
                    << "): E " << dark[3 * i];
  for (std::size_t i = 0; i < c.lit.size(); ++i) {
    const double want = analytic(c.lit[i], s);
    if (!(std::abs(lit[3 * i] - want) <= 1e-4 * want) && ++gaps <= 5)
      ADD_FAILURE() << what << ": (" << c.lit[i].pos[0] << ", " << c.lit[i].pos[2] << "): E "
                    << lit[3 * i] << ", analytic " << want;
  }
  std::printf("%s: %zu dark points, %d lit; %zu lit points, %d off\n", what, c.dark.size(), leaks,
              c.lit.size(), gaps);
  EXPECT_EQ(leaks, 0) << what;
  EXPECT_EQ(gaps, 0) << what;
}

// (b) A square plate above the floor: its shadow is exactly dark, and everything more
// than 3 shadow texels (their footprint on the plate) outside the shadow's exact
// outline is fully lit.
TEST_P(DirectLightTest, FloatingPlateCastsExactShadow) {
  const double scale = GetParam();
  std::vector<RgTriangle> tris;
  add_quad(tris, -10 * scale, -10 * scale, 10 * scale, 10 * scale, 0.0);
  add_quad(tris, -0.5 * scale, -0.5 * scale, 0.5 * scale, 0.5 * scale, 1.0 * scale);
  const uint32_t res = 512;
  vk::Context ctx(vk::VkOptions{.device = "", .validation = true});
  const vk::SceneGeometry geometry(ctx, tris);
  DirectLight direct(ctx, geometry, DirectLightSettings{.shadow_res = res});
  // Above the centre (the plate in the +n face), and off to the side (the shadow
  // crosses face seams).
  const RgLightSample samples[] = {
      light({0, 2 * scale, 0}, {0, -1, 0}, 1.0),
      light({1.4 * scale, 2 * scale, 0.3 * scale}, {-0.3, -1, 0}, 1.0)};
  for (const RgLightSample& s : samples) {
    const D3 y = d3(s.pos);
    Classes c;
    for (int i = -120; i <= 120; ++i)
      for (int j = -120; j <= 120; ++j) {
        const RgGatherPoint p = floor_point(0.025 * i, 0.025 * j, scale);
        // Where the segment to the light crosses the plate's plane, and how far that is
        // inside (< 0) or outside (> 0) the plate, in texels at that distance.
        const D3 x = d3(p.pos);
        const double t = (1.0 * scale - x[1]) / (y[1] - x[1]);
        const D3 h = {x[0] + t * (y[0] - x[0]), 0.0, x[2] + t * (y[2] - x[2])};
        // A texel's footprint on the plate is 2 d / res across the ray, stretched by
        // 1 / cos on the tilted plate.
        const double outside = std::max(std::abs(h[0]), std::abs(h[2])) - 0.5 * scale;
        const D3 hy = sub({h[0], scale, h[2]}, y);
        const double d = std::sqrt(dot(hy, hy));
        const double footprint = 2.0 * d / res / (std::abs(hy[1]) / d);
        if (outside < -3.0 * footprint) c.dark.push_back(p);
        if (outside > 3.0 * footprint) c.lit.push_back(p);
      }
    expect_classes(direct, c, s, "plate");
  }
  EXPECT_EQ(ctx.validation_message_count(), 0u) << joined(ctx.validation_messages());
}

// (c) A closed box standing on the floor: no light leaks under its walls, 1.5 texels
// (at the receiver) inside the footprint, and no dark gap 3 texels outside it on the
// lit side; points well inside its cast shadow are dark too.
TEST_P(DirectLightTest, BoxOnFloorHasNoLeaksAndNoGaps) {
  const double scale = GetParam();
  std::vector<RgTriangle> tris;
  add_quad(tris, -10 * scale, -10 * scale, 10 * scale, 10 * scale, 0.0);
  const D3 lo = {-0.5 * scale, 0.0, -0.5 * scale}, hi = {0.5 * scale, 1.0 * scale, 0.5 * scale};
  add_box(tris, lo, hi);
  const uint32_t res = 512;
  vk::Context ctx(vk::VkOptions{.device = "", .validation = true});
  const vk::SceneGeometry geometry(ctx, tris);
  DirectLight direct(ctx, geometry, DirectLightSettings{.shadow_res = res});
  const RgLightSample samples[] = {
      light({1.5 * scale, 2.5 * scale, 0.8 * scale}, {-0.5, -1, -0.3}, 1.0),
      light({0.2 * scale, 3.0 * scale, -2.0 * scale}, {0, -1, 0.6}, 1.0)};
  for (const RgLightSample& s : samples) {
    const D3 y = d3(s.pos);
    auto texel_at = [&](const RgGatherPoint& p) {
      const D3 w = sub(d3(p.pos), y);
      return 2.0 * std::sqrt(dot(w, w)) / res;
    };
    Classes c;
    // Rings of points around the footprint's outline at a signed distance from it in
    // texels at the outline (negative: inside), 100 points along each edge; an inner
    // ring keeps that distance from both edges at the corners too.
    auto ring = [&](double texels, std::vector<RgGatherPoint>& into, bool lit_only) {
      for (int edge = 0; edge < 4; ++edge)
        for (int k = 0; k < 100; ++k) {
          const double u = (k + 0.5) / 100.0 - 0.5;
          const double side = edge % 2 != 0 ? -0.5 : 0.5;
          const RgGatherPoint on_edge =
              edge < 2 ? floor_point(side, u, scale) : floor_point(u, side, scale);
          const double half = 0.5 + texels * texel_at(on_edge) / scale;
          const double a = 2.0 * side * half, b = 2.0 * u * half;
          const RgGatherPoint p = edge < 2 ? floor_point(a, b, scale) : floor_point(b, a, scale);
          if (!lit_only || !segment_hits_box(d3(p.pos), y, lo, hi)) into.push_back(p);
        }
    };
    ring(-1.5, c.dark, false);
    ring(3.0, c.lit, true);
    for (int i = -80; i <= 80; ++i)
      for (int j = -80; j <= 80; ++j) {
        const RgGatherPoint p = floor_point(0.05 * i, 0.05 * j, scale);
        const D3 x = d3(p.pos);
        if (std::max(std::abs(x[0]), std::abs(x[2])) <= 0.5 * scale) continue;
        const double m = 3.0 * texel_at(p);
        const D3 shrunk_lo = {lo[0] + m, lo[1] + m, lo[2] + m};
        const D3 shrunk_hi = {hi[0] - m, hi[1] - m, hi[2] - m};
        const D3 grown_lo = {lo[0] - m, lo[1] - m, lo[2] - m};
        const D3 grown_hi = {hi[0] + m, hi[1] + m, hi[2] + m};
        if (segment_hits_box(x, y, shrunk_lo, shrunk_hi)) c.dark.push_back(p);
        if (!segment_hits_box(x, y, grown_lo, grown_hi)) c.lit.push_back(p);
      }
    expect_classes(direct, c, s, "box on floor");
  }
  EXPECT_EQ(ctx.validation_message_count(), 0u) << joined(ctx.validation_messages());
}

// The square light [-h, h]^2 at height `height`, facing down (-y), radiance L per
// channel (1, 2, 3) * L: two emitter triangles, and an 8x8 jittered grid of samples.
struct SquareLight {
  std::vector<DirectEmitter> emitters;
  std::vector<RgLightSample> samples;
};
SquareLight square_light(double h, double height, double L) {
  SquareLight s;
  const D3 c[4] = {{-h, height, -h}, {h, height, -h}, {h, height, h}, {-h, height, h}};
  // Wound so that cross(v1 - v0, v2 - v0) points down.
  const int idx[2][3] = {{0, 1, 2}, {0, 2, 3}};
  for (const auto& t : idx) {
    DirectEmitter e{};
    for (int a = 0; a < 3; ++a) {
      e.v0[a] = static_cast<float>(c[t[0]][a]);
      e.v1[a] = static_cast<float>(c[t[1]][a]);
      e.v2[a] = static_cast<float>(c[t[2]][a]);
      e.radiance[a] = static_cast<float>(L * (a + 1));
    }
    s.emitters.push_back(e);
  }
  const int n = 8;
  const double cell = 2.0 * h / n;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const double jx = std::fmod(0.5 + 0.618033988749895 * (i * n + j), 1.0);
      const double jz = std::fmod(0.5 + 0.754877666246693 * (i * n + j), 1.0);
      s.samples.push_back(light({-h + (i + jx) * cell, height, -h + (j + jz) * cell}, {0, -1, 0},
                                L * (2.0 * h) * (2.0 * h) / (n * n)));
    }
  return s;
}

// The irradiance (channel 0) at x with normal n from the square light by the midpoint
// rule over 1000^2 cells in double, the part below x's horizon left out; with
// `blocked`, the cells whose segment to x it says is blocked are left out too.
template <typename Blocked>
double brute_force(double h, double height, double L, D3 x, D3 n, Blocked&& blocked) {
  const int cells = 1000;
  const double dA = (2.0 * h / cells) * (2.0 * h / cells);
  double e = 0.0;
  for (int i = 0; i < cells; ++i)
    for (int j = 0; j < cells; ++j) {
      const D3 y = {-h + (i + 0.5) * 2.0 * h / cells, height, -h + (j + 0.5) * 2.0 * h / cells};
      const D3 w = sub(y, x);
      const double d2 = dot(w, w), d = std::sqrt(d2);
      const double cos_x = dot(n, w) / d, cos_l = w[1] / d;
      if (cos_x <= 0.0 || cos_l <= 0.0 || blocked(x, y)) continue;
      e += L * cos_l * cos_x / d2 * dA;
    }
  return e;
}

// (d) The exact-emitter path. A light 1 wide, 0.05 above the floor (a ceiling-sized
// light's near field), and points on the floor and floating beside and under it,
// facing so that the light straddles their horizon: where nothing hides the light the
// result is its exact irradiance (within 2e-4: float), which 64 point samples miss by
// their 1/d^2 near field. Then a plate between: its umbra stays exactly 0 and its
// penumbra is the ratio estimate, within what 64 samples resolve of the truth.
TEST_P(DirectLightTest, ExactEmittersMakeANearLightExact) {
  const double scale = GetParam();
  const double h = 0.5 * scale, height = 0.05 * scale, L = 2.0;
  const SquareLight sq = square_light(h, height, L);
  std::vector<RgTriangle> floor;
  add_quad(floor, -10 * scale, -10 * scale, 10 * scale, 10 * scale, 0.0);
  std::vector<RgGatherPoint> points;
  std::vector<D3> normals;
  for (int i = -12; i <= 12; ++i)
    for (int j = -3; j <= 3; ++j) {
      points.push_back(floor_point(0.05 * i, 0.07 * j, 1.0));
      normals.push_back({0, 1, 0});
    }
  const D3 tilted[] = {{1, 0, 0}, {0.6, 0.8, 0}, {0, 0.3, -1}};
  for (const D3& n : tilted)
    for (int i = -4; i <= 4; ++i) {
      const double len = std::sqrt(dot(n, n));
      RgGatherPoint p = floor_point(0.11 * i, 0.05, 1.0);
      p.pos[1] = 0.02f;
      for (int a = 0; a < 3; ++a) p.normal[a] = static_cast<float>(n[a] / len);
      points.push_back(p);
      normals.push_back({n[0] / len, n[1] / len, n[2] / len});
    }
  for (RgGatherPoint& p : points)
    for (float& v : p.pos) v = static_cast<float>(v * scale);

  vk::Context ctx(vk::VkOptions{.device = "", .validation = true});
  const auto never = [](D3, D3) { return false; };
  {
    const vk::SceneGeometry geometry(ctx, floor);
    DirectLight direct(ctx, geometry, DirectLightSettings{});
    const std::vector<float> exact = direct.irradiance(points, sq.samples, sq.emitters);
    const std::vector<float> sampled = direct.irradiance(points, sq.samples);
    int off = 0;
    double worst = 0.0, worst_sampled = 0.0;
    for (std::size_t i = 0; i < points.size(); ++i) {
      const double want = brute_force(h, height, L, d3(points[i].pos), normals[i], never);
      ASSERT_GT(want, 0.0);
      const double err = std::abs(exact[3 * i] - want) / want;
      worst = std::max(worst, err);
      worst_sampled = std::max(worst_sampled, std::abs(sampled[3 * i] - want) / want);
      if (!(err <= 2e-4) && ++off <= 5)
        ADD_FAILURE() << "point (" << points[i].pos[0] << ", " << points[i].pos[1] << ", "
                      << points[i].pos[2] << "): E " << exact[3 * i] << ", exact " << want;
      EXPECT_FLOAT_EQ(exact[3 * i + 1], 2.0f * exact[3 * i]);
      EXPECT_FLOAT_EQ(exact[3 * i + 2], 3.0f * exact[3 * i]);
    }
    std::printf(
        "near light, scale %g: %zu points, worst rel err %.2e exact emitters, %.2e from the 64 "
        "samples alone\n",
        scale, points.size(), worst, worst_sampled);
    EXPECT_EQ(off, 0);
  }
  {
    // A plate halfway up, over x > x0: a segment to the light cell at x = c meets it
    // where (x + c) / 2 > x0, so x < 2 x0 - h sees all of the light and x > 2 x0 + h
    // none of it.
    std::vector<RgTriangle> tris = floor;
    const double plate_y = 0.025 * scale, x0 = 0.1 * scale;
    add_quad(tris, x0, -2 * scale, 2 * scale, 2 * scale, plate_y);
    const auto plate = [&](D3 a, D3 b) {
      const double t = (plate_y - a[1]) / (b[1] - a[1]);
      if (!(t > 0.0 && t < 1.0)) return false;
      return a[0] + t * (b[0] - a[0]) > x0;
    };
    const vk::SceneGeometry geometry(ctx, tris);
    DirectLight direct(ctx, geometry, DirectLightSettings{});
    std::vector<RgGatherPoint> row;
    for (int i = -40; i <= 100; ++i) row.push_back(floor_point(0.01 * i * scale, 0.0, 1.0));
    const std::vector<float> e = direct.irradiance(row, sq.samples, sq.emitters);
    const std::vector<float> e_sampled = direct.irradiance(row, sq.samples);
    double sum_sampled = 0.0;
    for (std::size_t i = 0; i < row.size(); ++i) sum_sampled += e_sampled[3 * i];
    int umbra = 0, lit_off = 0;
    double sum = 0.0, sum_want = 0.0;
    for (std::size_t i = 0; i < row.size(); ++i) {
      const D3 x = d3(row[i].pos);
      const double want = brute_force(h, height, L, x, {0, 1, 0}, plate);
      if (x[0] > 2.0 * x0 + h + 0.02 * scale) {
        ++umbra;
        EXPECT_EQ(e[3 * i], 0.0f) << "x " << x[0];
      }
      if (x[0] < 2.0 * x0 - h - 1e-9 * scale)
        lit_off += !(std::abs(e[3 * i] - want) <= 2e-4 * want);
      sum += e[3 * i];
      sum_want += want;
    }
    std::printf(
        "plate over the near light, scale %g: %d umbra points, row sum %.5f of %.5f (from the "
        "samples alone %.5f)\n",
        scale, umbra, sum, sum_want, sum_sampled);
    EXPECT_GT(umbra, 10);
    EXPECT_EQ(lit_off, 0);
    EXPECT_NEAR(sum / sum_want, 1.0, 0.045);  // 0.971 measured; the samples alone 1.358
  }
  EXPECT_EQ(ctx.validation_message_count(), 0u) << joined(ctx.validation_messages());
}

// (e) A gather point on an emitter (emitters may be diffuse too) lies in its plane to a
// rounding either way, and must get nothing from it, as from its samples, while another
// light shines on it exactly: a tilted light A under the square light B, points spread
// over A.
TEST(DirectLight, AnEmitterNeverLightsItself) {
  const double h = 0.5, height = 1.0, L = 2.0;
  SquareLight sq = square_light(h, height, L);
  const glm::dvec3 n = glm::normalize(glm::dvec3(0.3, 1.0, 0.2));
  const glm::dvec3 t = glm::normalize(glm::cross(n, glm::dvec3(0, 0, 1)));
  const glm::dvec3 b = glm::cross(n, t);
  const double r = 0.4, eps = 1e-5;
  const glm::dvec3 c[4] = {-r * t - r * b, r * t - r * b, r * t + r * b, -r * t + r * b};
  std::vector<RgTriangle> geometry;
  for (const auto& tr : {std::array<int, 3>{0, 1, 2}, std::array<int, 3>{0, 2, 3}}) {
    geometry.push_back(tri({c[tr[0]].x, c[tr[0]].y, c[tr[0]].z},
                           {c[tr[1]].x, c[tr[1]].y, c[tr[1]].z},
                           {c[tr[2]].x, c[tr[2]].y, c[tr[2]].z}));
    DirectEmitter e{};
    for (int a = 0; a < 3; ++a) {
      e.v0[a] = geometry.back().v0[a];
      e.v1[a] = geometry.back().v1[a];
      e.v2[a] = geometry.back().v2[a];
      e.radiance[a] = 5.0f;
    }
    e.v0[3] = static_cast<float>(eps);
    sq.emitters.push_back(e);
  }
  ASSERT_GT(glm::dot(glm::cross(c[1] - c[0], c[2] - c[0]), n), 0.0);  // A faces up, to B
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) {
      const glm::dvec3 y = (-r + (i + 0.5) * r / 2) * t + (-r + (j + 0.5) * r / 2) * b + eps * n;
      sq.samples.push_back(light({y.x, y.y, y.z}, {n.x, n.y, n.z}, 5.0 * (2 * r) * (2 * r) / 16));
    }
  std::vector<RgGatherPoint> points;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.95 * r, 0.95 * r);
  for (int k = 0; k < 400; ++k) {
    const glm::vec3 p = glm::vec3(u(rng) * t + u(rng) * b);  // on A, rounded to float
    RgGatherPoint g{};
    for (int a = 0; a < 3; ++a) {
      g.pos[a] = p[a];
      g.normal[a] = static_cast<float>(n[a]);
    }
    points.push_back(g);
  }
  vk::Context ctx(vk::VkOptions{.device = "", .validation = true});
  const vk::SceneGeometry geo(ctx, geometry);
  DirectLight direct(ctx, geo, DirectLightSettings{});
  const std::vector<float> e = direct.irradiance(points, sq.samples, sq.emitters);
  const auto never = [](D3, D3) { return false; };
  int off = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const double want = brute_force(h, height, L, d3(points[i].pos), {n.x, n.y, n.z}, never);
    if (!(std::abs(e[3 * i] - want) <= 2e-4 * want) && ++off <= 5)
      ADD_FAILURE() << "point " << i << ": E " << e[3 * i] << ", B's alone " << want;
  }
  EXPECT_EQ(off, 0);
  EXPECT_EQ(ctx.validation_message_count(), 0u) << joined(ctx.validation_messages());
}

INSTANTIATE_TEST_SUITE_P(Scales, DirectLightTest, ::testing::Values(1.0, 1e-3, 1e3),
                         [](const ::testing::TestParamInfo<double>& p) {
                           return p.index == 0   ? std::string("Scale1")
                                  : p.index == 1 ? std::string("Scale1em3")
                                                 : std::string("Scale1e3");
                         });

// --- End to end on the Cornell scenes ------------------------------------------------

// Gather points where the G-buffer hits: position from the barycentrics, normal facing
// the camera.
std::vector<RgGatherPoint> gather_points(const Scene& scene, const std::vector<RgPrimaryHit>& g,
                                         const RgCamera& cam) {
  std::vector<RgGatherPoint> points;
  for (std::size_t i = 0; i < g.size(); ++i) {
    if (g[i].triangle == RG_NO_TRIANGLE) continue;
    const RgTriangle& t = scene.triangles[g[i].triangle];
    const D3 v0 = d3(t.v0), e1 = sub(d3(t.v1), v0), e2 = sub(d3(t.v2), v0);
    D3 n = cross(e1, e2);
    const double len = std::sqrt(dot(n, n));
    if (dot(n, sub(v0, d3(cam.eye))) > 0.0) n = {-n[0], -n[1], -n[2]};
    RgGatherPoint p{};
    for (int a = 0; a < 3; ++a) {
      p.pos[a] = static_cast<float>(v0[a] + g[i].b1 * e1[a] + g[i].b2 * e2[a]);
      p.normal[a] = static_cast<float>(n[a] / len);
    }
    p.pixel = static_cast<int>(i);
    p.triangle = static_cast<int>(g[i].triangle);
    points.push_back(p);
  }
  return points;
}

// n samples of the emissive triangles, stratified by area; power = Le * A / n.
std::vector<RgLightSample> light_samples(const Scene& scene, int n) {
  std::vector<std::size_t> lights;
  std::vector<double> area;
  double total = 0.0;
  for (std::size_t i = 0; i < scene.triangles.size(); ++i) {
    const RgMaterial& m = scene.materials[static_cast<std::size_t>(scene.tri_material[i])];
    if (m.emission[0] + m.emission[1] + m.emission[2] <= 0.0f) continue;
    const RgTriangle& t = scene.triangles[i];
    const D3 c = cross(sub(d3(t.v1), d3(t.v0)), sub(d3(t.v2), d3(t.v0)));
    lights.push_back(i);
    area.push_back(0.5 * std::sqrt(dot(c, c)));
    total += area.back();
  }
  std::vector<RgLightSample> out;
  for (int k = 0; k < n; ++k) {
    double u = (k + 0.5) / n * total;
    std::size_t l = 0;
    while (l + 1 < lights.size() && u > area[l]) u -= area[l++];
    double r1 = std::fmod(k * 0.618033988749895, 1.0), r2 = std::min(u / area[l], 1.0);
    if (r1 + r2 > 1.0) {
      r1 = 1.0 - r1;
      r2 = 1.0 - r2;
    }
    const RgTriangle& t = scene.triangles[lights[l]];
    const D3 v0 = d3(t.v0), e1 = sub(d3(t.v1), v0), e2 = sub(d3(t.v2), v0);
    const D3 pos = {v0[0] + r1 * e1[0] + r2 * e2[0], v0[1] + r1 * e1[1] + r2 * e2[1],
                    v0[2] + r1 * e1[2] + r2 * e2[2]};
    const RgMaterial& m = scene.materials[static_cast<std::size_t>(scene.tri_material[lights[l]])];
    RgLightSample s = light(pos, cross(e1, e2), 1.0);
    for (int c = 0; c < 3; ++c) s.power[c] = static_cast<float>(m.emission[c] * total / n);
    out.push_back(s);
  }
  return out;
}

// Is the segment (a, b) blocked by any triangle? A triangle whose plane holds an end
// (to a millionth of the segment) cannot cross it: skipping those is exact, and keeps
// a float-rounded end point from hitting its own surface at grazing angles.
bool blocked(const std::vector<RgTriangle>& tris, D3 a, D3 b) {
  const D3 d = sub(b, a);
  const double len = std::sqrt(dot(d, d));
  for (const RgTriangle& tr : tris) {
    const D3 v0 = d3(tr.v0), e1 = sub(d3(tr.v1), v0), e2 = sub(d3(tr.v2), v0);
    const D3 n = cross(e1, e2);
    const double tol = 1e-6 * len * std::sqrt(dot(n, n));
    if (std::abs(dot(n, sub(a, v0))) <= tol || std::abs(dot(n, sub(b, v0))) <= tol) continue;
    const std::optional<CpuHit> h = ray_triangle(tr, a, d);
    if (h && h->t > 0.0 && h->t < 1.0) return true;
  }
  return false;
}

// The Cornell box seen through the G-buffer, lit by 64 samples of its ceiling light:
// per (point, sample) pair the shadow maps agree with exact CPU visibility except in
// a thin band along shadow outlines, where the normal offset moves the outline by
// about a texel; where both see the light the values agree to 1e-4; and the sum over
// one batched call equals the sum of 64 single-sample calls, however it is batched.
TEST(DirectLight, CornellDirectLightMatchesCpuVisibility) {
  const Scene scene = load_scene(test::source_path("scenes/cornell-box"));
  const RgCamera cam = make_camera(scene.camera, 96, 96);
  vk::Context ctx(vk::VkOptions{.device = "", .validation = true});
  const vk::SceneGeometry geometry(ctx, scene.triangles);
  GBufferPass gbuffer(ctx, geometry);
  const std::vector<RgGatherPoint> points =
      gather_points(scene, gbuffer.render(cam, 0.5f, 0.5f), cam);
  const std::vector<RgLightSample> samples = light_samples(scene, 64);
  DirectLight direct(ctx, geometry, DirectLightSettings{.shadow_res = 512});
  ASSERT_LT(direct.samples_per_batch(), samples.size());  // more than one batch
  DirectLight one_by_one(ctx, geometry,
                         DirectLightSettings{.shadow_res = 512, .max_batch_bytes = 1});
  ASSERT_EQ(one_by_one.samples_per_batch(), 1u);

  const std::vector<float> all = direct.irradiance(points, samples);
  const std::vector<float> all_single_batches = one_by_one.irradiance(points, samples);
  std::vector<double> sum(points.size(), 0.0);
  long pairs = 0, differ = 0, off = 0;
  for (const RgLightSample& s : samples) {
    const std::vector<float> e = direct.irradiance(points, {s});
    for (std::size_t i = 0; i < points.size(); ++i) {
      sum[i] += e[3 * i];
      const double want = analytic(points[i], s);
      if (want == 0.0) {
        EXPECT_EQ(e[3 * i], 0.0f);
        continue;
      }
      ++pairs;
      const bool cpu = !blocked(scene.triangles, d3(points[i].pos), d3(s.pos));
      const bool gpu = e[3 * i] > 0.0f;
      differ += cpu != gpu;
      off += cpu && gpu && !(std::abs(e[3 * i] - want) <= 1e-4 * want);
    }
  }
  int sum_off = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    sum_off += !(std::abs(all[3 * i] - sum[i]) <= 1e-4 * sum[i] + 1e-30);
    sum_off += !(std::abs(all_single_batches[3 * i] - sum[i]) <= 1e-4 * sum[i] + 1e-30);
  }
  std::printf(
      "Cornell box: %zu points x %zu samples: %ld lit pairs, %ld (%.2f%%) differ from "
      "CPU visibility\n",
      points.size(), samples.size(), pairs, differ,
      100.0 * static_cast<double>(differ) / static_cast<double>(pairs));
  EXPECT_LT(differ, pairs / 100);
  EXPECT_EQ(off, 0);
  EXPECT_EQ(sum_off, 0);
  EXPECT_EQ(ctx.validation_message_count(), 0u) << joined(ctx.validation_messages());
}

// Device times for the bench's reference workloads (printed, not asserted: DESIGN.md):
// one 256^2 G-buffer, and 64 light samples at 512^2 per face over 65536 gather points.
TEST(DirectLight, ReportsDeviceTimesOnCornellScenes) {
  vk::Context ctx(vk::VkOptions{});
  for (const char* name : {"scenes/cornell-box", "scenes/cornell-caustics"}) {
    const Scene scene = load_scene(test::source_path(name));
    const RgCamera cam = make_camera(scene.camera, 256, 256);
    const vk::SceneGeometry geometry(ctx, scene.triangles);
    GBufferPass gbuffer(ctx, geometry);
    std::vector<RgGatherPoint> points = gather_points(scene, gbuffer.render(cam, 0.5f, 0.5f), cam);
    gbuffer.render(cam, 0.5f, 0.5f);  // the first render also warms caches
    const double g_seconds = gbuffer.last_device_seconds();
    ASSERT_FALSE(points.empty());
    for (std::size_t i = 0; points.size() < 65536; ++i) points.push_back(points[i]);
    DirectLight direct(ctx, geometry, DirectLightSettings{.shadow_res = 512});
    const std::vector<float> e = direct.irradiance(points, light_samples(scene, 64));
    for (float v : e) ASSERT_TRUE(std::isfinite(v) && v >= 0.0f);
    std::printf(
        "%s (%zu triangles) on %s: G-buffer 256^2 %.2f ms; direct light, 64 samples, "
        "512^2 per face, %zu points, %u samples per batch: %.1f ms\n",
        name, scene.triangles.size(), ctx.device_name().c_str(), g_seconds * 1e3, points.size(),
        direct.samples_per_batch(), direct.last_device_seconds() * 1e3);
  }
  EXPECT_EQ(ctx.validation_message_count(), 0u) << joined(ctx.validation_messages());
}

}  // namespace
}  // namespace rg
