// Stacked same-facing triangles cut apart for the density estimate's area
// (host/stages/photons/stacked_surfaces.h): against brute force (random points of a
// tilted plane, each inside exactly one piece where any input triangle covers it, and
// inside none elsewhere), an exact union area, the upper layer keeping the overlap
// whatever the order, and everything not overlapped coming back bit for bit.
#include "host/stages/photons/stacked_surfaces.h"

#include <gtest/gtest.h>

#include <cstring>
#include <random>
#include <vector>

#include <glm/glm.hpp>

namespace rg {
namespace {

// A tilted plane: points (x, y) of it in 3D, and its normal.
const glm::dvec3 kO(0.3, -0.2, 0.7);
const glm::dvec3 kU = glm::normalize(glm::dvec3(1.0, 0.3, -0.2));
const glm::dvec3 kV = glm::normalize(glm::cross(glm::dvec3(0.1, 1.0, 0.4), kU));
const glm::dvec3 kN = glm::cross(kU, kV);

glm::dvec3 at(glm::dvec2 p, double h = 0.0) {
  return kO + p.x * kU + p.y * kV + h * kN;
}

RgTriangle tri(glm::dvec3 a, glm::dvec3 b, glm::dvec3 c) {
  RgTriangle t{};
  const glm::dvec3 v[3] = {a, b, c};
  float* out[3] = {t.v0, t.v1, t.v2};
  for (int k = 0; k < 3; ++k)
    for (int c2 = 0; c2 < 3; ++c2) out[k][c2] = static_cast<float>(v[k][c2]);
  return t;
}

// A square [x0, x0 + s] x [y0, y0 + s] of the plane at height h, as two triangles
// facing +kN (or -kN, flipped).
void square(std::vector<RgTriangle>& out, double x0, double y0, double s, double h = 0.0,
            bool flipped = false) {
  const glm::dvec3 a = at({x0, y0}, h), b = at({x0 + s, y0}, h), c = at({x0 + s, y0 + s}, h),
                   d = at({x0, y0 + s}, h);
  if (flipped) {
    out.push_back(tri(a, c, b));
    out.push_back(tri(a, d, c));
  } else {
    out.push_back(tri(a, b, c));
    out.push_back(tri(a, c, d));
  }
}

glm::dvec3 v3(const float* v) {
  return {v[0], v[1], v[2]};
}

double area(const RgTriangle& t) {
  return 0.5 * glm::length(glm::cross(v3(t.v1) - v3(t.v0), v3(t.v2) - v3(t.v0)));
}

double total_area(const std::vector<RgTriangle>& ts) {
  double a = 0.0;
  for (const RgTriangle& t : ts) a += area(t);
  return a;
}

// Barycentric coordinates of the plane point p in t (projected onto the plane): the
// smallest of them, so > m is inside by a margin m.
double inside_margin(const RgTriangle& t, glm::dvec2 p) {
  auto proj = [](const float* v) {
    const glm::dvec3 d = v3(v) - kO;
    return glm::dvec2(glm::dot(d, kU), glm::dot(d, kV));
  };
  const glm::dvec2 a = proj(t.v0), b = proj(t.v1), c = proj(t.v2);
  const double den = (b.x - a.x) * (c.y - a.y) - (c.x - a.x) * (b.y - a.y);
  const double l1 = ((p.x - a.x) * (c.y - a.y) - (c.x - a.x) * (p.y - a.y)) / den;
  const double l2 = ((b.x - a.x) * (p.y - a.y) - (p.x - a.x) * (b.y - a.y)) / den;
  return std::min({1.0 - l1 - l2, l1, l2});
}

bool same_bits(const RgTriangle& a, const RgTriangle& b) {
  return std::memcmp(&a, &b, sizeof(RgTriangle)) == 0;
}

class StackedSurfacesSeed : public ::testing::TestWithParam<unsigned> {};

TEST_P(StackedSurfacesSeed, CoplanarOverlapsBecomeAPartitionOfTheirUnion) {
  std::mt19937 rng(GetParam());
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<RgTriangle> in;
  for (int i = 0; i < 24; ++i) {
    glm::dvec2 p[3];
    for (glm::dvec2& q : p) q = {u(rng), u(rng)};
    const double s = (p[1].x - p[0].x) * (p[2].y - p[0].y) - (p[2].x - p[0].x) * (p[1].y - p[0].y);
    if (s < 0.0) std::swap(p[1], p[2]);
    in.push_back(tri(at(p[0]), at(p[1]), at(p[2])));
  }
  const std::vector<RgTriangle> out = without_stacked_overlaps(in, 0.0f);
  ASSERT_GT(out.size(), in.size());
  for (const RgTriangle& t : out) {
    const glm::dvec3 n = glm::cross(v3(t.v1) - v3(t.v0), v3(t.v2) - v3(t.v0));
    EXPECT_GT(glm::dot(glm::normalize(n), kN), 0.9999) << "a piece's winding turned";
  }
  // Points within 1e-5 of an edge are where float rounding decides: the margins skip them.
  constexpr double kMargin = 1e-5;
  int covered = 0;
  for (int s = 0; s < 20000; ++s) {
    const glm::dvec2 p(u(rng), u(rng));
    bool in_any = false, near_any = false;
    for (const RgTriangle& t : in) {
      const double m = inside_margin(t, p);
      in_any |= m > kMargin;
      near_any |= m > -kMargin;
    }
    int strict = 0, loose = 0;
    for (const RgTriangle& t : out) {
      const double m = inside_margin(t, p);
      strict += m > kMargin;
      loose += m > -kMargin;
    }
    EXPECT_LE(strict, 1) << "point " << p.x << " " << p.y << " counted twice";
    if (in_any) {
      EXPECT_GE(loose, 1) << "point " << p.x << " " << p.y << " lost";
    }
    if (!near_any) {
      EXPECT_EQ(loose, 0) << "point " << p.x << " " << p.y << " added";
    }
    covered += in_any;
  }
  // Their areas add up to the union's, as the points estimate it (2 sigma ~ 0.007).
  EXPECT_NEAR(total_area(out), covered / 20000.0, 0.01);
}

INSTANTIATE_TEST_SUITE_P(StackedSurfaces, StackedSurfacesSeed, ::testing::Values(7u, 8u, 9u));

TEST(StackedSurfaces, TwoOverlappingSquaresKeepTheirUnionsArea) {
  std::vector<RgTriangle> in;
  square(in, 0.0, 0.0, 1.0);
  square(in, 0.5, 0.5, 1.0);
  const std::vector<RgTriangle> out = without_stacked_overlaps(in, 0.0f);
  EXPECT_NEAR(total_area(out), 1.75, 1e-6);
  // The first square, earlier in the one plane, keeps all of itself.
  EXPECT_TRUE(same_bits(out[0], in[0]) && same_bits(out[1], in[1]));
}

TEST(StackedSurfaces, TheUpperLayerWithinTheSlabKeepsTheOverlapInEitherOrder) {
  for (bool rug_first : {false, true}) {
    std::vector<RgTriangle> floor, rug, in;
    square(floor, 0.0, 0.0, 1.0);
    square(rug, 0.25, 0.25, 0.5, 0.003);
    in = rug_first ? rug : floor;
    in.insert(in.end(), rug_first ? floor.begin() : rug.begin(),
              rug_first ? floor.end() : rug.end());
    const std::vector<RgTriangle> out = without_stacked_overlaps(in, 0.005f);
    EXPECT_NEAR(total_area(out), 1.0, 1e-6) << rug_first;
    const std::size_t r = rug_first ? 0 : out.size() - 2;
    EXPECT_TRUE(same_bits(out[r], rug[0]) && same_bits(out[r + 1], rug[1])) << rug_first;
    // Beyond the slab the rug is another surface: nothing is cut.
    const std::vector<RgTriangle> apart = without_stacked_overlaps(in, 0.002f);
    ASSERT_EQ(apart.size(), in.size());
    for (std::size_t i = 0; i < in.size(); ++i) EXPECT_TRUE(same_bits(apart[i], in[i]));
  }
}

// A rug 3 mm over a floor of 20,000 small triangles, its edges a little off the grid's
// lines so that the floor's triangles along them are cut, among 20,000 small faces
// tilted 5.7 degrees (other cells of normal space, and more than 8192 cell entries: the
// cells run on threads). The floor keeps exactly what the rug does not cover.
TEST(StackedSurfaces, ARugOverAFineFloorAmongTiltedFaces) {
  std::vector<RgTriangle> in;
  const int n = 100;
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) square(in, double(x) / n, double(y) / n, 1.0 / n);
  // Small faces 5.7 degrees off the floor's normal, toward each of +-u and +-v, beside it.
  for (int k = 0; k < 20000; ++k) {
    const glm::dvec3 side = (k % 4 < 2 ? kU : kV) * (k % 2 ? 0.1 : -0.1);
    const glm::dvec3 t = glm::normalize(side + kN);
    const glm::dvec3 e = glm::normalize(glm::cross(glm::cross(t, kU), t));
    const glm::dvec3 f = glm::cross(t, e);
    const glm::dvec3 o = at({2.0 + 0.01 * (k % 100), 0.01 * (k / 100)});
    in.push_back(tri(o, o + 0.008 * f, o + 0.008 * e));
  }
  square(in, 0.30005, 0.30005, 0.4, 0.003);
  const std::vector<RgTriangle> out = without_stacked_overlaps(in, 0.005f);
  double floor_area = 0.0, rug_area = 0.0;
  for (const RgTriangle& tr : out) {
    const glm::dvec3 c = (v3(tr.v0) + v3(tr.v1) + v3(tr.v2)) / 3.0;
    const double h = glm::dot(c - kO, kN);
    if (glm::dot(c - kO, kU) > 1.5) continue;  // a tilted face
    (h > 0.001 ? rug_area : floor_area) += area(tr);
  }
  EXPECT_NEAR(rug_area, 0.16, 1e-6);
  EXPECT_NEAR(floor_area, 1.0 - 0.16, 1e-6);
}

TEST(StackedSurfaces, WhatNothingOverlapsComesBackBitForBit) {
  std::vector<RgTriangle> in;
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 4; ++x) square(in, 0.25 * x, 0.25 * y, 0.25);      // shared edges
  square(in, 0.1, 0.1, 0.5, 0.0, true);                                    // facing the other way
  square(in, 0.1, 0.1, 0.5, 0.05);                                         // beyond the slab
  in.push_back(tri(at({0.2, 0.2}), at({0.8, 0.2}, 0.2), at({0.2, 0.8})));  // tilted, 11 degrees
  in.push_back(tri(at({0, 0}), at({1, 0}), at({2, 0})));                   // no area
  const std::vector<RgTriangle> out = without_stacked_overlaps(in, 0.01f);
  ASSERT_EQ(out.size(), in.size());
  for (std::size_t i = 0; i < in.size(); ++i) EXPECT_TRUE(same_bits(out[i], in[i])) << i;
}

}  // namespace
}  // namespace rg
