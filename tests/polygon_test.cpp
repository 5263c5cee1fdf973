// Polygon triangulation (host/scene/polygon.h) against what any triangulation of a
// simple polygon must be: n - 2 triangles, each turning the polygon's way, their areas
// adding up to the polygon's (shoelace, in double) and their centroids inside it (an
// even-odd test); a convex polygon gives the fan from its first vertex. On convex,
// concave (star and comb) and collinear polygons, in tilted planes, both windings.
#include "host/scene/polygon.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

namespace rg {
namespace {

// A 2D outline placed in a tilted plane through `origin`.
std::vector<glm::vec3> placed(const std::vector<glm::dvec2>& outline, glm::dvec3 origin) {
  const glm::dvec3 u = glm::normalize(glm::dvec3(1.0, 0.3, -0.2));
  const glm::dvec3 v = glm::normalize(glm::cross(glm::dvec3(0.1, 1.0, 0.4), u));
  std::vector<glm::vec3> out;
  for (const glm::dvec2& p : outline) out.emplace_back(origin + p.x * u + p.y * v);
  return out;
}

double shoelace(const std::vector<glm::dvec2>& p) {
  double a = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const glm::dvec2 &q = p[i], &r = p[(i + 1) % p.size()];
    a += q.x * r.y - r.x * q.y;
  }
  return 0.5 * a;
}

bool inside(const std::vector<glm::dvec2>& p, glm::dvec2 x) {
  bool in = false;
  for (std::size_t i = 0, j = p.size() - 1; i < p.size(); j = i++)
    if ((p[i].y > x.y) != (p[j].y > x.y) &&
        x.x < (p[j].x - p[i].x) * (x.y - p[i].y) / (p[j].y - p[i].y) + p[i].x)
      in = !in;
  return in;
}

// Checks the triangulation of `outline` (2D, either winding) placed in 3D.
void expect_valid(const std::vector<glm::dvec2>& outline, const char* what) {
  const std::vector<glm::vec3> v = placed(outline, {3.0, -2.0, 7.0});
  const PolygonTriangles t = triangulate_polygon(v);
  ASSERT_EQ(t.triangles.size(), outline.size() - 2) << what;
  EXPECT_FALSE(t.fan) << what;
  const double want = shoelace(outline);
  double sum = 0.0;
  for (const auto& tri : t.triangles) {
    const std::vector<glm::dvec2> p = {outline[tri[0]], outline[tri[1]], outline[tri[2]]};
    const double a = shoelace(p);
    EXPECT_GE(a * want, 0.0) << what << ": a triangle turns the other way";
    sum += a;
    if (std::abs(a) > 1e-12) {
      const glm::dvec2 c = (p[0] + p[1] + p[2]) / 3.0;
      EXPECT_TRUE(inside(outline, c)) << what << ": a triangle outside the polygon";
    }
  }
  EXPECT_NEAR(sum, want, 1e-9 * std::abs(want)) << what;
}

std::vector<glm::dvec2> reversed(std::vector<glm::dvec2> p) {
  return {p.rbegin(), p.rend()};
}

TEST(Polygon, ConvexPolygonsGiveTheFanFromTheirFirstVertex) {
  for (int n = 3; n <= 12; ++n) {
    std::vector<glm::dvec2> p;
    for (int i = 0; i < n; ++i) {
      const double a = 2.0 * std::numbers::pi * i / n + 0.3;
      p.push_back({std::cos(a), std::sin(a)});
    }
    for (const auto& outline : {p, reversed(p)}) {
      expect_valid(outline, "convex");
      const PolygonTriangles t = triangulate_polygon(placed(outline, {0, 0, 0}));
      for (std::size_t k = 0; k < t.triangles.size(); ++k) {
        EXPECT_EQ(t.triangles[k][0], 0);
        EXPECT_EQ(t.triangles[k][1], static_cast<int>(k + 1));
        EXPECT_EQ(t.triangles[k][2], static_cast<int>(k + 2));
      }
    }
  }
}

TEST(Polygon, ConcavePolygonsAreCoveredExactly) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0.2, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    // A star: radii at random, so many vertices are reflex.
    const int n = 5 + trial;
    std::vector<glm::dvec2> star;
    for (int i = 0; i < n; ++i) {
      const double a = 2.0 * std::numbers::pi * i / n;
      const double r = (i % 2 ? 0.3 : 1.0) * u(rng);
      star.push_back({r * std::cos(a), r * std::sin(a)});
    }
    expect_valid(star, "star");
    expect_valid(reversed(star), "star, clockwise");
  }
  // A comb: teeth of width 1 and depth 5 along a spine, 4n + 4 vertices.
  std::vector<glm::dvec2> comb = {{0, 0}, {9, 0}};
  for (int i = 4; i >= 0; --i) {
    comb.push_back({2.0 * i + 1, 6});
    comb.push_back({2.0 * i, 6});
    if (i > 0) {
      comb.push_back({2.0 * i, 1});
      comb.push_back({2.0 * i - 1, 1});
    }
  }
  expect_valid(comb, "comb");
  expect_valid(reversed(comb), "comb, clockwise");
  // Collinear vertices along the edges: zero-area ears are fine, the area adds up.
  expect_valid({{0, 0}, {1, 0}, {2, 0}, {2, 1}, {2, 2}, {1, 2}, {0, 2}, {0, 1}}, "collinear");
}

// What the loader leaves to tinyobjloader: convex polygons (one turn, all left or
// straight), and polygons of no area.
TEST(Polygon, ConvexOnlyWhereItTurnsOneWayOnce) {
  const std::vector<glm::dvec2> square = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  EXPECT_TRUE(is_convex(placed(square, {})));
  EXPECT_TRUE(is_convex(placed(reversed(square), {})));
  EXPECT_TRUE(is_convex(placed({{0, 0}, {1, 0}, {2, 0}, {2, 2}, {0, 2}}, {})));   // collinear
  EXPECT_FALSE(is_convex(placed({{0, 0}, {2, 0}, {2, 2}, {1, 1}, {0, 2}}, {})));  // a notch
  std::vector<glm::dvec2> twice = square;
  twice.insert(twice.end(), square.begin(), square.end());
  EXPECT_FALSE(is_convex(placed(twice, {})));  // winds around twice (box_longline.obj)
  EXPECT_TRUE(is_convex(placed({{0, 0}, {1, 0}, {2, 0}, {3, 0}}, {})));  // no area
}

TEST(Polygon, SelfIntersectingPolygonFallsBackToTheFan) {
  // A bow tie: no ear clipping is valid; n - 2 triangles all the same.
  const PolygonTriangles t =
      triangulate_polygon(placed({{0, 0}, {2, 2}, {2, 0}, {0, 2}, {-1, 1}}, {0, 0, 0}));
  EXPECT_EQ(t.triangles.size(), 3u);
  // A polygon of no area (all on one line) splits as a fan without complaint.
  const PolygonTriangles line = triangulate_polygon(placed({{0, 0}, {1, 0}, {2, 0}, {3, 0}}, {}));
  EXPECT_EQ(line.triangles.size(), 2u);
  EXPECT_FALSE(line.fan);
}

}  // namespace
}  // namespace rg
