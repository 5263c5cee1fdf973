// Edge closure for the final gather's plane-only hits (closed_edges.h).
#include "host/stages/gather/closed_edges.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cstddef>
#include <glm/glm.hpp>

#include "host/scene/bvh.h"

namespace rg {
namespace {

struct Tri {
  glm::dvec3 v[3];
  glm::dvec3 n;  // unit normal of cross(v1 - v0, v2 - v0)
  bool ok = false;
};

Tri tri_of(const RgTriangle& t) {
  Tri r;
  const float* p[3] = {t.v0, t.v1, t.v2};
  for (int k = 0; k < 3; ++k) r.v[k] = glm::dvec3(p[k][0], p[k][1], p[k][2]);
  const glm::dvec3 c = glm::cross(r.v[1] - r.v[0], r.v[2] - r.v[0]);
  const double l = glm::length(c);
  r.ok = l > 0.0 && std::isfinite(l);
  if (r.ok) r.n = c / l;
  return r;
}

// Which sides of t's plane u, touching t's edge k, closes it on (bit 0 front, bit 1
// back): the sides it reaches; when it lies in t's plane, both where it continues t
// past the edge and neither where it overlaps t (a light laid just under the ceiling,
// a decal): beyond the light's edge the ceiling's own hit is the one to take.
uint32_t sides(const Tri& t, int k, const Tri& u, double eps) {
  double lo = 0.0, hi = 0.0;
  for (const glm::dvec3& v : u.v) {
    const double d = glm::dot(t.n, v - t.v[0]);
    lo = std::min(lo, d);
    hi = std::max(hi, d);
  }
  const uint32_t s = (hi > eps ? 1u : 0u) | (lo < -eps ? 2u : 0u);
  if (s != 0u) return s;
  const glm::dvec3 a = t.v[(k + 1) % 3], b = t.v[(k + 2) % 3];
  glm::dvec3 in = glm::cross(t.n, b - a);  // in t's plane, across edge k
  in /= glm::length(in);
  if (glm::dot(in, t.v[k] - a) < 0.0) in = -in;  // toward t
  for (const glm::dvec3& v : u.v)
    if (glm::dot(in, v - a) > eps) return 0u;
  return 3u;
}

// The closure bits edge k of t gets from a triangle reaching `s` sides.
uint32_t edge_bits(int k, uint32_t s) {
  return ((s & 1u) ? 1u << k : 0u) | ((s & 2u) ? 8u << k : 0u);
}

// Squared distance from p to triangle u (Ericson, Real-Time Collision Detection 5.1.5).
double dist2(const glm::dvec3& p, const Tri& u) {
  const glm::dvec3 a = u.v[0], b = u.v[1], c = u.v[2];
  const glm::dvec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = glm::dot(ab, ap), d2 = glm::dot(ac, ap);
  auto sq = [&](const glm::dvec3& q) { return glm::dot(p - q, p - q); };
  if (d1 <= 0.0 && d2 <= 0.0) return sq(a);
  const glm::dvec3 bp = p - b;
  const double d3 = glm::dot(ab, bp), d4 = glm::dot(ac, bp);
  if (d3 >= 0.0 && d4 <= d3) return sq(b);
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) return sq(a + (d1 / (d1 - d3)) * ab);
  const glm::dvec3 cp = p - c;
  const double d5 = glm::dot(ab, cp), d6 = glm::dot(ac, cp);
  if (d6 >= 0.0 && d5 <= d6) return sq(c);
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) return sq(a + (d2 / (d2 - d6)) * ac);
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0)
    return sq(b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b));
  const double den = 1.0 / (va + vb + vc);
  return sq(a + ab * (vb * den) + ac * (vc * den));
}

// An edge by its two end points' float bits, the smaller first, so the two triangles
// sharing it give the same key whichever way they run along it.
struct EdgeKey {
  std::array<uint32_t, 6> bits;
  uint32_t tri;
  int edge;  // opposite vertex
};

std::array<uint32_t, 3> point_bits(const float* p) {
  // + 0.0f makes -0 and +0 one key.
  return {std::bit_cast<uint32_t>(p[0] + 0.0f), std::bit_cast<uint32_t>(p[1] + 0.0f),
          std::bit_cast<uint32_t>(p[2] + 0.0f)};
}

}  // namespace

std::vector<uint32_t> closed_edges(std::span<const RgTriangle> tris, double eps) {
  const std::size_t n = tris.size();
  // Triangles are rebuilt in double where needed rather than kept: a million of them
  // would hold another 96 MB through the render's peak.
  const auto t = [&](std::size_t i) { return tri_of(tris[i]); };
  std::vector<uint32_t> bits(n, 0u);
  std::vector<EdgeKey> keys;
  keys.reserve(3 * n);
  for (std::size_t i = 0; i < n; ++i) {
    if (!t(i).ok) {
      bits[i] = kAllEdgesClosed;
      continue;
    }
    const float* p[3] = {tris[i].v0, tris[i].v1, tris[i].v2};
    for (int k = 0; k < 3; ++k) {
      std::array<uint32_t, 3> a = point_bits(p[(k + 1) % 3]), b = point_bits(p[(k + 2) % 3]);
      if (b < a) std::swap(a, b);
      keys.push_back({{a[0], a[1], a[2], b[0], b[1], b[2]}, static_cast<uint32_t>(i), k});
    }
  }
  std::sort(keys.begin(), keys.end(),
            [](const EdgeKey& x, const EdgeKey& y) { return x.bits < y.bits; });

  // Shared edges close each other. Those left open on a side (boundaries, and folds
  // such as a box's edges, where a floor under the box may close the other side) go to
  // the distance test; a smooth mesh's edges, closed on both sides, do not.
  std::vector<EdgeKey> rest;
  for (std::size_t e = 0; e < keys.size();) {
    std::size_t f = e + 1;
    while (f < keys.size() && keys[f].bits == keys[e].bits) ++f;
    for (std::size_t a = e; a < f; ++a)
      for (std::size_t b = e; b < f; ++b)
        if (keys[a].tri != keys[b].tri)
          bits[keys[a].tri] |=
              edge_bits(keys[a].edge, sides(t(keys[a].tri), keys[a].edge, t(keys[b].tri), eps));
    for (std::size_t a = e; a < f; ++a) {
      const uint32_t both = edge_bits(keys[a].edge, 3u);
      if ((bits[keys[a].tri] & both) != both) rest.push_back(keys[a]);
    }
    e = f;
  }
  std::vector<EdgeKey>().swap(keys);
  if (rest.empty()) return bits;

  // Every triangle meets the edges still open near its box through a BVH over them (as
  // triangles of no area), so a scene with few such edges pays little for them.
  std::vector<RgTriangle> segs(rest.size());
  std::vector<std::array<glm::dvec3, 3>> samples(rest.size());
  for (std::size_t s = 0; s < rest.size(); ++s) {
    const Tri o = t(rest[s].tri);
    const glm::dvec3 a = o.v[(rest[s].edge + 1) % 3], b = o.v[(rest[s].edge + 2) % 3];
    for (int j = 0; j < 3; ++j) samples[s][j] = a + (0.25 * (j + 1)) * (b - a);
    for (int c = 0; c < 3; ++c) {
      segs[s].v0[c] = static_cast<float>(a[c]);
      segs[s].v1[c] = static_cast<float>(b[c]);
      segs[s].v2[c] = static_cast<float>(b[c]);
    }
  }
  const Bvh bvh = build_bvh(segs);
  const double eps2 = eps * eps;
  for (std::size_t u = 0; u < n; ++u) {
    const Tri tu = t(u);
    if (!tu.ok) continue;
    const glm::dvec3 lo = glm::min(tu.v[0], glm::min(tu.v[1], tu.v[2])) - eps;
    const glm::dvec3 hi = glm::max(tu.v[0], glm::max(tu.v[1], tu.v[2])) + eps;
    for_each_near(bvh, lo, hi, [&](int s) {
      const EdgeKey& k = rest[static_cast<std::size_t>(s)];
      if (k.tri == u) return;
      for (const glm::dvec3& p : samples[static_cast<std::size_t>(s)])
        if (dist2(p, tu) <= eps2) {
          bits[k.tri] |= edge_bits(k.edge, sides(t(k.tri), k.edge, tu, eps));
          return;
        }
    });
  }
  return bits;
}

}  // namespace rg
