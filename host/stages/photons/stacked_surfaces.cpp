// Overlapping same-facing triangles cut apart, for the density estimate's area.
#include "host/stages/photons/stacked_surfaces.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <limits>
#include <thread>
#include <utility>

#include <glm/glm.hpp>

#include "host/scene/bvh.h"

namespace rg {
namespace {

using Poly = std::vector<glm::dvec2>;

// Normals within about 0.8 degrees: a rug on a floor, not a fold of a curved mesh.
constexpr double kParallelCos = 0.9999;
// Overlaps of less than this fraction of the smaller triangle are rounding at a shared
// edge, and pieces smaller than it of their triangle are slivers: neither is cut.
constexpr double kAreaFraction = 1e-6;
// Heights within this fraction of the triangles' size are one plane: well above the
// rounding of float vertices (a few 1e-7 of a coordinate, through the normal over the
// triangle's size), far below any offset a model means (a rug's millimetre).
constexpr double kPlaneFraction = 1e-5;

glm::dvec3 vertex(const float* v) {
  return {v[0], v[1], v[2]};
}

// A triangle's plane: origin at v0, an orthonormal (u, w) with u x w = n, so that
// counter-clockwise in (u, w) is the triangle's own winding.
struct Frame {
  glm::dvec3 o{}, u{}, w{}, n{};
  glm::dvec3 lo{}, hi{};
  double area = 0.0, size = 0.0;
  bool ok = false;
};

Frame frame_of(const RgTriangle& t) {
  Frame f;
  const glm::dvec3 a = vertex(t.v0), b = vertex(t.v1), c = vertex(t.v2);
  const glm::dvec3 ng = glm::cross(b - a, c - a);
  const double len = glm::length(ng), e = glm::length(b - a);
  if (!(len > 0.0) || !(e > 0.0) || !std::isfinite(len)) return f;
  f.o = a;
  f.n = ng / len;
  f.u = (b - a) / e;
  f.w = glm::cross(f.n, f.u);
  f.area = 0.5 * len;
  f.size = std::max({e, glm::length(c - a), glm::length(c - b)});
  f.lo = glm::min(a, glm::min(b, c));
  f.hi = glm::max(a, glm::max(b, c));
  f.ok = true;
  return f;
}

glm::dvec2 in_plane(const Frame& f, const glm::dvec3& p) {
  return {glm::dot(p - f.o, f.u), glm::dot(p - f.o, f.w)};
}

double cross2(glm::dvec2 a, glm::dvec2 b) {
  return a.x * b.y - a.y * b.x;
}

double area(const Poly& p) {
  double s = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) s += cross2(p[i], p[(i + 1) % p.size()]);
  return 0.5 * s;
}

// The part of convex `p` on one side of the line a -> b: its left (side +1) or its
// right (side -1), the line itself included.
Poly clip(const Poly& p, glm::dvec2 a, glm::dvec2 b, double side) {
  Poly out;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const glm::dvec2 c = p[i], d = p[(i + 1) % p.size()];
    const double fc = side * cross2(b - a, c - a), fd = side * cross2(b - a, d - a);
    if (fc >= 0.0) out.push_back(c);
    if ((fc > 0.0 && fd < 0.0) || (fc < 0.0 && fd > 0.0))
      out.push_back(c + (d - c) * (fc / (fc - fd)));
  }
  return out;
}

// `p` (convex) minus the counter-clockwise triangle q: up to three convex pieces, one
// outside each of q's edges in turn.
void subtract(const Poly& p, const Poly& q, double min_area, std::vector<Poly>& out) {
  Poly rest = p;
  for (int k = 0; k < 3 && rest.size() >= 3; ++k) {
    Poly outside = clip(rest, q[k], q[(k + 1) % 3], -1.0);
    if (outside.size() >= 3 && area(outside) > min_area) out.push_back(std::move(outside));
    rest = clip(rest, q[k], q[(k + 1) % 3], 1.0);
  }
}

// Whether an edge line of one of the counter-clockwise triangles p and q has the other
// wholly outside it or on it (within `eps` of its length times the distance): then they
// share no area. Neighbours meeting at an edge or a vertex are told apart this way,
// without clipping.
bool separated(const Poly& p, const Poly& q, double eps) {
  for (const auto& [a, b] : {std::pair{&p, &q}, std::pair{&q, &p}})
    for (int k = 0; k < 3; ++k) {
      const glm::dvec2 e = (*a)[(k + 1) % 3] - (*a)[k];
      const double tol = eps * glm::length(e);
      bool all_out = true;
      for (int m = 0; m < 3 && all_out; ++m) all_out = cross2(e, (*b)[m] - (*a)[k]) <= tol;
      if (all_out) return true;
    }
  return false;
}

double overlap(const Poly& p, const Poly& q) {
  Poly r = p;
  for (int k = 0; k < 3 && r.size() >= 3; ++k) r = clip(r, q[k], q[(k + 1) % 3], 1.0);
  return r.size() >= 3 ? area(r) : 0.0;
}

RgTriangle lifted(const Frame& f, glm::dvec2 a, glm::dvec2 b, glm::dvec2 c) {
  RgTriangle t{};
  float* out[3] = {t.v0, t.v1, t.v2};
  const glm::dvec2 p[3] = {a, b, c};
  for (int k = 0; k < 3; ++k) {
    const glm::dvec3 v = f.o + p[k].x * f.u + p[k].y * f.w;
    out[k][0] = static_cast<float>(v.x);
    out[k][1] = static_cast<float>(v.y);
    out[k][2] = static_cast<float>(v.z);
  }
  return t;
}

}  // namespace

std::vector<RgTriangle> without_stacked_overlaps(const std::vector<RgTriangle>& tris, float slab) {
  const std::size_t n = tris.size();
  if (n < 2) return tris;
  std::vector<Frame> frames(n);
  glm::dvec3 lo(std::numeric_limits<double>::max()), hi(-std::numeric_limits<double>::max());
  for (std::size_t i = 0; i < n; ++i) {
    frames[i] = frame_of(tris[i]);
    if (!frames[i].ok) continue;
    lo = glm::min(lo, frames[i].lo);
    hi = glm::max(hi, frames[i].hi);
  }
  if (!(lo.x <= hi.x)) return tris;
  const glm::dvec3 centre = 0.5 * (lo + hi);

  // Which triangle covers which (i, j: j covers part of i), found per cell of a grid
  // over normal space: each normal enters the cells its ball of half the parallel
  // tolerance touches, so two normals within it share a cell. A cell's triangles get a
  // BVH in the cell's own frame, nearly aligned with their normals, so that a box grown
  // by the slab along a triangle's normal holds every triangle stacked over it and
  // little else: a fine flat mesh looks at its neighbours, a fine curved one at the few
  // facing within the tolerance.
  const double tol = std::sqrt(2.0 * (1.0 - kParallelCos));  // chord between normals
  const double cell = 8.0 * tol;
  std::vector<std::pair<std::uint64_t, std::uint32_t>> entries;  // (cell, triangle)
  entries.reserve(n + n / 2);
  for (std::size_t i = 0; i < n; ++i) {
    if (!frames[i].ok) continue;
    const glm::dvec3 c0 = glm::floor((frames[i].n - 0.5 * tol) / cell);
    const glm::dvec3 c1 = glm::floor((frames[i].n + 0.5 * tol) / cell);
    const auto k = [](double v) { return static_cast<std::uint64_t>(v + 1024.0) & 0x1fffff; };
    for (double x = c0.x; x <= c1.x; ++x)
      for (double y = c0.y; y <= c1.y; ++y)
        for (double z = c0.z; z <= c1.z; ++z)
          entries.emplace_back(k(x) | k(y) << 21 | k(z) << 42, static_cast<std::uint32_t>(i));
  }
  std::sort(entries.begin(), entries.end());
  std::vector<std::pair<std::size_t, std::size_t>> groups;  // [first, last) of entries
  for (std::size_t e = 0; e < entries.size();) {
    std::size_t f = e;
    while (e < entries.size() && entries[e].first == entries[f].first) ++e;
    if (e - f >= 2) groups.emplace_back(f, e);
  }

  // One cell's pairs (i, j: j covers part of i) into `covered`.
  auto cell_pairs = [&](std::size_t first, std::size_t last, std::vector<RgTriangle>& local,
                        std::vector<std::pair<std::uint32_t, std::uint32_t>>& covered) {
    const std::size_t count = last - first;
    auto member = [&](std::size_t m) {
      return static_cast<std::size_t>(entries[first + m].second);
    };
    glm::dvec3 gn(0.0);
    for (std::size_t m = 0; m < count; ++m) gn += frames[member(m)].n;
    gn = glm::normalize(gn);
    const glm::dvec3 ax = std::abs(gn.x) > 0.9 ? glm::dvec3(0, 1, 0) : glm::dvec3(1, 0, 0);
    const glm::dvec3 gu = glm::normalize(glm::cross(ax, gn)), gw = glm::cross(gn, gu);
    double largest = 0.0;
    local.resize(count);
    for (std::size_t m = 0; m < count; ++m) {
      const RgTriangle& t = tris[member(m)];
      largest = std::max(largest, frames[member(m)].size);
      for (auto [src, dst] : {std::pair{t.v0, local[m].v0}, std::pair{t.v1, local[m].v1},
                              std::pair{t.v2, local[m].v2}}) {
        const glm::dvec3 d = vertex(src) - centre;
        dst[0] = static_cast<float>(glm::dot(d, gu));
        dst[1] = static_cast<float>(glm::dot(d, gw));
        dst[2] = static_cast<float>(glm::dot(d, gn));
      }
    }
    const Bvh bvh = build_bvh(local);
    // A point of j over one of i lies at most `reach` along i's normal from it: i's box
    // grows by that offset's parts in the cell's frame (i's normal is tilted in it), and
    // by the rounding of the rotated floats.
    const double reach = std::max(static_cast<double>(slab), kPlaneFraction * largest);
    const double pad = 1e-6 * (glm::length(hi - lo) + largest) + kPlaneFraction * largest;
    for (std::size_t m = 0; m < count; ++m) {
      const std::size_t i = member(m);
      const Frame& fi = frames[i];
      const RgTriangle& t = local[m];
      const glm::dvec3 grow(reach * std::abs(glm::dot(fi.n, gu)) + pad,
                            reach * std::abs(glm::dot(fi.n, gw)) + pad,
                            reach * std::abs(glm::dot(fi.n, gn)) + pad);
      const glm::dvec3 a0 = vertex(t.v0), a1 = vertex(t.v1), a2 = vertex(t.v2);
      const Poly p = {
          {0.0, 0.0}, in_plane(fi, vertex(tris[i].v1)), in_plane(fi, vertex(tris[i].v2))};
      for_each_near(bvh, glm::min(a0, glm::min(a1, a2)) - grow,
                    glm::max(a0, glm::max(a1, a2)) + grow, [&](int jj) {
                      const std::size_t j = member(static_cast<std::size_t>(jj));
                      const Frame& fj = frames[j];
                      if (j == i || glm::dot(fi.n, fj.n) < kParallelCos) return;
                      // Heights in the plane of the larger triangle, whose normal rounding tilts
                      // least, so that the pair is judged the same way from either side.
                      const bool i_larger = fi.area > fj.area || (fi.area == fj.area && i < j);
                      const Frame& base = i_larger ? fi : fj;
                      const RgTriangle& other = tris[i_larger ? j : i];
                      const double tie = kPlaneFraction * std::max(fi.size, fj.size);
                      const double limit = std::max(static_cast<double>(slab), tie);
                      double h = 0.0;  // of j above i
                      for (const float* x : {other.v0, other.v1, other.v2}) {
                        const double d = glm::dot(vertex(x) - base.o, base.n);
                        if (std::abs(d) > limit) return;
                        h += (i_larger ? d : -d) / 3.0;
                      }
                      // The one above takes the photons; in one plane, the earlier one.
                      if (h < -tie || (h <= tie && j > i)) return;
                      Poly q = {in_plane(fi, vertex(tris[j].v0)), in_plane(fi, vertex(tris[j].v1)),
                                in_plane(fi, vertex(tris[j].v2))};
                      if (area(q) < 0.0) std::swap(q[1], q[2]);
                      if (!separated(p, q, kPlaneFraction * std::max(fi.size, fj.size)) &&
                          overlap(p, q) > kAreaFraction * std::min(fi.area, fj.area))
                        covered.emplace_back(static_cast<std::uint32_t>(i),
                                             static_cast<std::uint32_t>(j));
                    });
    }
  };
  // The cells on every core; each thread keeps its own pairs.
  const unsigned threads =
      static_cast<unsigned>(std::min<std::size_t>(std::max(1u, std::thread::hardware_concurrency()),
                                                  std::max<std::size_t>(1, entries.size() / 4096)));
  std::vector<std::vector<std::pair<std::uint32_t, std::uint32_t>>> found(threads);
  std::atomic<std::size_t> next_group{0};
  std::vector<std::exception_ptr> failed(threads);
  auto worker = [&](unsigned w) {
    try {
      std::vector<RgTriangle> local;
      for (std::size_t g; (g = next_group.fetch_add(1)) < groups.size();)
        cell_pairs(groups[g].first, groups[g].second, local, found[w]);
    } catch (...) {  // out of memory: reported by the caller's thread, not std::terminate
      failed[w] = std::current_exception();
      next_group = groups.size();
    }
  };
  std::vector<std::thread> pool;
  for (unsigned w = 1; w < threads; ++w) pool.emplace_back(worker, w);
  worker(0);
  for (std::thread& t : pool) t.join();
  for (const std::exception_ptr& e : failed)
    if (e) std::rethrow_exception(e);
  std::vector<std::pair<std::uint32_t, std::uint32_t>> covered;
  for (const auto& f : found) covered.insert(covered.end(), f.begin(), f.end());
  // A pair whose normals share several cells is found in each.
  std::sort(covered.begin(), covered.end());
  covered.erase(std::unique(covered.begin(), covered.end()), covered.end());

  std::vector<RgTriangle> out;
  out.reserve(n + covered.size());
  std::vector<Poly> pieces, next;
  auto c = covered.begin();
  for (std::size_t i = 0; i < n; ++i) {
    if (c == covered.end() || c->first != i) {
      out.push_back(tris[i]);
      continue;
    }
    const Frame& fi = frames[i];
    const double min_area = kAreaFraction * fi.area;
    pieces.assign(1,
                  {{0.0, 0.0}, in_plane(fi, vertex(tris[i].v1)), in_plane(fi, vertex(tris[i].v2))});
    for (; c != covered.end() && c->first == i; ++c) {
      const RgTriangle& tj = tris[c->second];
      Poly q = {in_plane(fi, vertex(tj.v0)), in_plane(fi, vertex(tj.v1)),
                in_plane(fi, vertex(tj.v2))};
      if (area(q) < 0.0) std::swap(q[1], q[2]);
      next.clear();
      // Only the pieces q overlaps are cut: its edge lines would split the others too.
      for (const Poly& piece : pieces)
        if (overlap(piece, q) > min_area)
          subtract(piece, q, min_area, next);
        else
          next.push_back(piece);
      pieces.swap(next);
    }
    // A clipped polygon keeps collinear vertices where its edges were cut: their fan
    // triangles have no area and are left out.
    for (const Poly& piece : pieces)
      for (std::size_t k = 1; k + 1 < piece.size(); ++k)
        if (area({piece[0], piece[k], piece[k + 1]}) > min_area)
          out.push_back(lifted(fi, piece[0], piece[k], piece[k + 1]));
  }
  return out;
}

}  // namespace rg
