// Median-split kd-tree build: each range [lo, hi) puts its median (by the axis of
// largest extent) at mid = (lo + hi) / 2, smaller coordinates before it, larger after;
// the top levels' halves on threads of their own. And the top levels' bounding boxes.
#include "host/scene/kd_tree.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <thread>
#include <utility>

namespace rg {
namespace {

// Ranges at least this large have their halves built on two threads, `spawn` levels
// deep: the halves are disjoint, and each is built as it would be on one thread, so
// the tree is the same.
constexpr std::size_t kParallelMin = std::size_t{1} << 16;

int spawn_levels() {
  const unsigned n = std::max(1u, std::thread::hardware_concurrency());
  int levels = 0;
  while ((1u << levels) < n && levels < 4) ++levels;
  return levels;
}

// Runs `a` on another thread and `b` on this one when `parallel`, else one after the other.
template <class A, class B>
void both(bool parallel, A&& a, B&& b) {
  if (!parallel) {
    a();
    b();
    return;
  }
  std::thread t(std::forward<A>(a));
  b();
  t.join();
}

void build(std::vector<RgPhoton>& p, std::size_t lo, std::size_t hi, int spawn) {
  while (hi - lo > 1) {
    float mn[3] = {INFINITY, INFINITY, INFINITY}, mx[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (std::size_t i = lo; i < hi; ++i)
      for (int k = 0; k < 3; ++k) {
        mn[k] = std::min(mn[k], p[i].pos[k]);
        mx[k] = std::max(mx[k], p[i].pos[k]);
      }
    int axis = 0;
    for (int k = 1; k < 3; ++k)
      if (mx[k] - mn[k] > mx[axis] - mn[axis]) axis = k;
    const std::size_t mid = lo + (hi - lo) / 2;
    std::nth_element(p.begin() + lo, p.begin() + mid, p.begin() + hi,
                     [axis](const RgPhoton& a, const RgPhoton& b) {
                       // Ties broken by key, so the tree is a function of the set alone.
                       return a.pos[axis] < b.pos[axis] ||
                              (a.pos[axis] == b.pos[axis] && a.key < b.key);
                     });
    p[mid].axis = axis;
    if (spawn > 0 && hi - lo >= kParallelMin) {
      both(
          true, [&p, lo, mid, spawn] { build(p, lo, mid, spawn - 1); },
          [&p, mid, hi, spawn] { build(p, mid + 1, hi, spawn - 1); });
      return;
    }
    build(p, lo, mid, 0);
    lo = mid + 1;  // the right half in this loop: recursion depth stays log n
  }
  if (hi - lo == 1) p[lo].axis = 3;
}

RgKdBounds empty_bounds() {
  RgKdBounds b{};
  for (int k = 0; k < 3; ++k) {
    b.lo[k] = b.normal_lo[k] = INFINITY;
    b.hi[k] = b.normal_hi[k] = -INFINITY;
  }
  return b;
}

void grow(RgKdBounds& b, const RgKdBounds& o) {
  for (int k = 0; k < 3; ++k) {
    b.lo[k] = std::min(b.lo[k], o.lo[k]);
    b.hi[k] = std::max(b.hi[k], o.hi[k]);
    b.normal_lo[k] = std::min(b.normal_lo[k], o.normal_lo[k]);
    b.normal_hi[k] = std::max(b.normal_hi[k], o.normal_hi[k]);
  }
}

void grow(RgKdBounds& b, const RgPhoton& p) {
  RgKdBounds one{};
  for (int k = 0; k < 3; ++k) {
    one.lo[k] = one.hi[k] = p.pos[k];
    one.normal_lo[k] = one.normal_hi[k] = p.normal[k];
  }
  grow(b, one);
}

// Node `id`'s boxes are its range's, made from its children's and its own photon: each
// photon is scanned once, below the bounded levels (min and max are exact, so the boxes
// are those of a scan of every range).
RgKdBounds bound(const std::vector<RgPhoton>& p, std::size_t lo, std::size_t hi, std::uint32_t id,
                 std::vector<RgKdBounds>& out, int spawn) {
  RgKdBounds b = empty_bounds();
  if (lo >= hi) return b;
  if (id >= RG_KD_BOUNDED_NODES) {
    for (std::size_t i = lo; i < hi; ++i) grow(b, p[i]);
    return b;
  }
  const std::size_t mid = lo + (hi - lo) / 2;
  RgKdBounds l, r;
  both(
      spawn > 0 && hi - lo >= kParallelMin,
      [&, spawn] { l = bound(p, lo, mid, 2 * id, out, spawn - 1); },
      [&, spawn] { r = bound(p, mid + 1, hi, 2 * id + 1, out, spawn - 1); });
  grow(b, l);
  grow(b, r);
  grow(b, p[mid]);
  out[id] = b;
  return b;
}

}  // namespace

std::vector<RgKdBounds> kd_tree_bounds(const std::vector<RgPhoton>& photons) {
  std::vector<RgKdBounds> out(RG_KD_BOUNDED_NODES, empty_bounds());
  bound(photons, 0, photons.size(), 1, out, spawn_levels());
  return out;
}

void build_kd_tree(std::vector<RgPhoton>& photons) {
  build(photons, 0, photons.size(), spawn_levels());
}

}  // namespace rg
