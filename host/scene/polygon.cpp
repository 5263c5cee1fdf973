// Ear clipping of polygon.h.
#include "host/scene/polygon.h"

#include <cmath>
#include <numbers>
#include <numeric>

namespace rg {
namespace {

// Beyond this many vertices ear clipping (quadratic to cubic) gives way to the fan.
constexpr std::size_t kMaxEarClipVertices = 4096;

using P = glm::dvec2;

double cross(P a, P b, P c) {
  return (b.x - a.x) * (c.y - b.y) - (b.y - a.y) * (c.x - b.x);
}

// p inside or on the counter-clockwise triangle (a, b, c) (its edges count).
bool inside(P p, P a, P b, P c) {
  const double d0 = (b.x - a.x) * (p.y - a.y) - (b.y - a.y) * (p.x - a.x);
  const double d1 = (c.x - b.x) * (p.y - b.y) - (c.y - b.y) * (p.x - b.x);
  const double d2 = (a.x - c.x) * (p.y - c.y) - (a.y - c.y) * (p.x - c.x);
  return d0 >= 0.0 && d1 >= 0.0 && d2 >= 0.0;
}

// The polygon in the plane of its Newell normal (the plane of the normal's two smaller
// axes), oriented to turn counter-clockwise there; no points when it has no area or
// its normal is not finite.
struct Projected {
  std::vector<P> p;
  bool flat = false;  // no area: every split is as good
  bool finite = true;
};
Projected project(std::span<const glm::vec3> v) {
  const std::size_t n = v.size();
  glm::dvec3 normal(0.0);
  for (std::size_t i = 0; i < n; ++i) {
    const glm::dvec3 a(v[i]), b(v[(i + 1) % n]);
    normal +=
        glm::dvec3((a.y - b.y) * (a.z + b.z), (a.z - b.z) * (a.x + b.x), (a.x - b.x) * (a.y + b.y));
  }
  const glm::dvec3 m = glm::abs(normal);
  const int drop = m.x >= m.y && m.x >= m.z ? 0 : (m.y >= m.z ? 1 : 2);
  Projected out;
  out.finite = std::isfinite(m[drop]);
  out.flat = out.finite && !(m[drop] > 0.0);
  if (!out.finite || out.flat) return out;
  const int ax = (drop + 1) % 3, ay = (drop + 2) % 3;
  const double flip = normal[drop] > 0.0 ? 1.0 : -1.0;
  out.p.resize(n);
  for (std::size_t i = 0; i < n; ++i) out.p[i] = P(v[i][ax], flip * v[i][ay]);
  return out;
}

PolygonTriangles fan(std::size_t n) {
  PolygonTriangles out;
  out.fan = true;
  for (std::size_t i = 1; i + 1 < n; ++i)
    out.triangles.push_back({0, static_cast<int>(i), static_cast<int>(i + 1)});
  return out;
}

}  // namespace

bool is_convex(std::span<const glm::vec3> v) {
  const std::size_t n = v.size();
  if (n <= 3) return true;
  const Projected pr = project(v);
  if (pr.flat) return true;
  if (!pr.finite) return false;
  // Every turn left (or straight), and the turns add up to one full turn.
  double turning = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const P a = pr.p[(i + n - 1) % n], b = pr.p[i], c = pr.p[(i + 1) % n];
    const P e0 = b - a, e1 = c - b;
    const double cr = e0.x * e1.y - e0.y * e1.x;
    if (cr < 0.0) return false;
    turning += std::atan2(cr, e0.x * e1.x + e0.y * e1.y);
  }
  return std::abs(turning - 2.0 * std::numbers::pi) < 1e-6;
}

PolygonTriangles triangulate_polygon(std::span<const glm::vec3> v) {
  const std::size_t n = v.size();
  if (n < 3) return {};
  if (n == 3) return {{{0, 1, 2}}, false};
  const Projected pr = project(v);
  if (!pr.finite || n > kMaxEarClipVertices) return fan(n);
  if (pr.flat) {  // a polygon of no area: any split will do
    PolygonTriangles f = fan(n);
    f.fan = false;
    return f;
  }
  const std::vector<P>& p = pr.p;

  PolygonTriangles out;
  std::vector<int> left(n);
  std::iota(left.begin(), left.end(), 0);
  // Ears at b = left[i], from the second vertex on, so that a convex polygon gives the
  // fan from its first vertex.
  std::size_t i = 1, misses = 0;
  while (left.size() > 3) {
    const std::size_t r = left.size();
    const int a = left[(i + r - 1) % r], b = left[i % r], c = left[(i + 1) % r];
    bool ear = cross(p[a], p[b], p[c]) >= 0.0;
    for (std::size_t k = 0; ear && k < r; ++k) {
      const int q = left[k];
      if (q == a || q == b || q == c || p[q] == p[a] || p[q] == p[b] || p[q] == p[c]) continue;
      ear = !inside(p[q], p[a], p[b], p[c]);
    }
    if (ear) {
      out.triangles.push_back({a, b, c});
      left.erase(left.begin() + static_cast<std::ptrdiff_t>(i % r));
      if (i % r == 0) i = 0;
      misses = 0;
      continue;
    }
    if (++misses > r) {  // no ear left: self-intersecting; the rest as a fan
      out.fan = true;
      for (std::size_t k = 1; k + 1 < r; ++k)
        out.triangles.push_back({left[0], left[k], left[k + 1]});
      return out;
    }
    i = (i + 1) % r;
  }
  out.triangles.push_back({left[0], left[1], left[2]});
  return out;
}

}  // namespace rg
