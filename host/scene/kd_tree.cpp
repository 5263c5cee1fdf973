// Median-split kd-tree build: each range [lo, hi) puts its median (by the axis of
// largest extent) at mid = (lo + hi) / 2, smaller coordinates before it, larger after.
#include "host/scene/kd_tree.h"

#include <algorithm>
#include <cmath>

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

}  // namespace

void build_kd_tree(std::vector<RgPhoton>& photons) {
  build(photons, 0, photons.size());
}

}  // namespace rg
