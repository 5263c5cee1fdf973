// The disc-triangle clipped area (cl/disc_area.h) that the density estimate divides
// by: closed forms where there are some, a fine grid count elsewhere.
#include "cl/disc_area.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

namespace {

constexpr double kPi = std::numbers::pi;

// Area of disc(c, r) inside triangle p by counting cells of a 2000 x 2000 grid over
// the disc's bounding square (error ~ perimeter * cell ~ 1e-3 relative).
double grid_area(double cx, double cy, double r, const double p[6]) {
  const int n = 2000;
  const double h = 2.0 * r / n;
  auto side = [&](int a, int b, double x, double y) {
    return (p[2 * b] - p[2 * a]) * (y - p[2 * a + 1]) -
           (p[2 * b + 1] - p[2 * a + 1]) * (x - p[2 * a]);
  };
  long count = 0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const double x = cx - r + (i + 0.5) * h, y = cy - r + (j + 0.5) * h;
      if ((x - cx) * (x - cx) + (y - cy) * (y - cy) > r * r) continue;
      const double s0 = side(0, 1, x, y), s1 = side(1, 2, x, y), s2 = side(2, 0, x, y);
      if ((s0 >= 0 && s1 >= 0 && s2 >= 0) || (s0 <= 0 && s1 <= 0 && s2 <= 0)) ++count;
    }
  return static_cast<double>(count) * h * h;
}

float area(float cx, float cy, float r, const float p[6]) {
  return rg_disc_triangle_area(cx, cy, r, p[0], p[1], p[2], p[3], p[4], p[5]);
}

TEST(DiscArea, ClosedForms) {
  // A disc well inside a large triangle, either winding.
  const float big[6] = {-100, -100, 100, -100, 0, 100};
  const float big_cw[6] = {-100, -100, 0, 100, 100, -100};
  EXPECT_NEAR(area(0, 0, 1, big), kPi, 1e-5);
  EXPECT_NEAR(area(0, 0, 1, big_cw), kPi, 1e-5);
  // Centred on an edge: half; on a right-angled corner: a quarter.
  const float right[6] = {0, 0, 100, 0, 0, 100};
  EXPECT_NEAR(area(10, 0, 1, right), kPi / 2, 1e-5);
  EXPECT_NEAR(area(0, 0, 1, right), kPi / 4, 1e-5);
  // A small triangle inside the disc: its own area.
  const float small[6] = {0.1f, 0.1f, 0.3f, 0.1f, 0.1f, 0.4f};
  EXPECT_NEAR(area(0, 0, 1, small), 0.5 * 0.2 * 0.3, 1e-6);
  // Far away: nothing; degenerate triangle: nothing.
  EXPECT_NEAR(area(500, 500, 1, right), 0.0, 1e-6);
  const float needle[6] = {-5, 0, 5, 0, 0, 0};
  EXPECT_NEAR(area(0, 0, 1, needle), 0.0, 1e-6);
  // A circular segment: the edge x = 0.5 cuts the unit disc.
  const float half_plane[6] = {0.5f, -100, 0.5f, 100, -200, 0};
  const double seg = std::acos(0.5) - 0.5 * std::sqrt(0.75);  // area beyond the chord
  EXPECT_NEAR(area(0, 0, 1, half_plane), kPi - seg, 1e-4);
}

TEST(DiscArea, RandomTrianglesMatchAGridCount) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-2.0f, 2.0f);
  for (int t = 0; t < 40; ++t) {
    float p[6];
    for (float& v : p) v = u(rng);
    double pd[6];
    for (int i = 0; i < 6; ++i) pd[i] = p[i];
    const float r = 0.3f + 0.05f * static_cast<float>(t);
    const double ref = grid_area(0.2, -0.1, r, pd);
    EXPECT_NEAR(area(0.2f, -0.1f, r, p), ref, 3e-3 * kPi * r * r) << "triangle " << t;
  }
}

}  // namespace
