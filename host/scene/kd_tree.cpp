// Median-split kd-tree build: each range [lo, hi) puts its median (by the axis of
// largest extent) at mid = (lo + hi) / 2, smaller coordinates before it, larger after.
#include "host/scene/kd_tree.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace rg {
namespace {

void build(std::vector<RgPhoton>& p, std::size_t lo, std::size_t hi) {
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
    build(p, lo, mid);
    lo = mid + 1;  // the right half in this loop: recursion depth stays log n
  }
  if (hi - lo == 1) p[lo].axis = 3;
}

// Node `id`'s boxes are its range's: each level scans every photon once.
void bound(const std::vector<RgPhoton>& p, std::size_t lo, std::size_t hi, std::uint32_t id,
           std::vector<RgKdBounds>& out) {
  if (lo >= hi || id >= RG_KD_BOUNDED_NODES) return;
  RgKdBounds& b = out[id];  // starts empty (kd_tree_bounds)
  for (std::size_t i = lo; i < hi; ++i)
    for (int k = 0; k < 3; ++k) {
      b.lo[k] = std::min(b.lo[k], p[i].pos[k]);
      b.hi[k] = std::max(b.hi[k], p[i].pos[k]);
      b.normal_lo[k] = std::min(b.normal_lo[k], p[i].normal[k]);
      b.normal_hi[k] = std::max(b.normal_hi[k], p[i].normal[k]);
    }
  const std::size_t mid = lo + (hi - lo) / 2;
  bound(p, lo, mid, 2 * id, out);
  bound(p, mid + 1, hi, 2 * id + 1, out);
}

}  // namespace

std::vector<RgKdBounds> kd_tree_bounds(const std::vector<RgPhoton>& photons) {
  RgKdBounds empty{};
  for (int k = 0; k < 3; ++k) {
    empty.lo[k] = empty.normal_lo[k] = INFINITY;
    empty.hi[k] = empty.normal_hi[k] = -INFINITY;
  }
  std::vector<RgKdBounds> out(RG_KD_BOUNDED_NODES, empty);
  bound(photons, 0, photons.size(), 1, out);
  return out;
}

void build_kd_tree(std::vector<RgPhoton>& photons) {
  build(photons, 0, photons.size());
}

}  // namespace rg
