// Binned SAH build (Wald 2007): 16 bins per axis over the centroid bounds, O(n log n).
#include "host/scene/bvh.h"

#include <algorithm>
#include <array>
#include <glm/glm.hpp>

#include "host/base/error.h"

namespace rg {
namespace {

struct Box {
  glm::vec3 lo{INFINITY}, hi{-INFINITY};
  void grow(glm::vec3 p) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  void grow(const Box& b) {
    lo = glm::min(lo, b.lo);
    hi = glm::max(hi, b.hi);
  }
  float area() const {
    glm::vec3 d = hi - lo;
    if (d.x < 0.0f) return 0.0f;
    return 2.0f * (d.x * d.y + d.y * d.z + d.z * d.x);
  }
};

struct Prim {
  Box box;
  glm::vec3 centroid;
  int index;
};

constexpr int kBins = 16;
constexpr float kTraversalCost = 1.0f;  // relative to one triangle test
constexpr int kMaxLeaf = 8;

class Builder {
 public:
  Builder(std::vector<Prim>& prims, Bvh& bvh) : prims_(prims), bvh_(bvh) {}

  void build(int begin, int end, int depth) {
    const int node = static_cast<int>(bvh_.nodes.size());
    bvh_.nodes.push_back({});
    Box box, cbox;
    for (int i = begin; i < end; ++i) {
      box.grow(prims_[i].box);
      cbox.grow(prims_[i].centroid);
    }
    set_box(node, box);
    bvh_.depth = std::max(bvh_.depth, depth);
    const int count = end - begin;
    int mid = count <= 1 || depth >= Bvh::kMaxDepth ? -1 : split(begin, end, box, cbox);
    if (mid < 0) {
      if (count > kMaxLeaf && depth < Bvh::kMaxDepth)
        mid = begin + count / 2;  // SAH gave up
      else {
        make_leaf(node, begin, count);
        return;
      }
    }
    build(begin, mid, depth + 1);
    bvh_.nodes[node].offset = static_cast<int>(bvh_.nodes.size());
    bvh_.nodes[node].count = 0;
    build(mid, end, depth + 1);
  }

 private:
  void set_box(int node, const Box& b) {
    for (int k = 0; k < 3; ++k) {
      bvh_.nodes[node].bmin[k] = b.lo[k];
      bvh_.nodes[node].bmax[k] = b.hi[k];
    }
  }

  void make_leaf(int node, int begin, int count) {
    bvh_.nodes[node].offset = begin;
    bvh_.nodes[node].count = count;
  }

  // Partitions [begin, end) at the cheapest SAH plane; returns the split point, or
  // -1 when a leaf is cheaper (or the centroids coincide).
  int split(int begin, int end, const Box& box, const Box& cbox) {
    const int count = end - begin;
    float best_cost = INFINITY;
    int best_axis = -1, best_bin = -1;
    for (int axis = 0; axis < 3; ++axis) {
      float lo = cbox.lo[axis], extent = cbox.hi[axis] - lo;
      if (!(extent > 0.0f)) continue;
      std::array<Box, kBins> bins;
      std::array<int, kBins> counts{};
      const float scale = kBins / extent;
      for (int i = begin; i < end; ++i) {
        int b = std::min(kBins - 1, static_cast<int>((prims_[i].centroid[axis] - lo) * scale));
        bins[b].grow(prims_[i].box);
        ++counts[b];
      }
      std::array<float, kBins> right_area{};
      std::array<int, kBins> right_count{};
      Box acc;
      int n = 0;
      for (int b = kBins - 1; b > 0; --b) {
        acc.grow(bins[b]);
        n += counts[b];
        right_area[b] = acc.area();
        right_count[b] = n;
      }
      acc = Box();
      n = 0;
      for (int b = 0; b < kBins - 1; ++b) {
        acc.grow(bins[b]);
        n += counts[b];
        float cost = static_cast<float>(n) * acc.area() +
                     static_cast<float>(right_count[b + 1]) * right_area[b + 1];
        if (n > 0 && right_count[b + 1] > 0 && cost < best_cost) {
          best_cost = cost;
          best_axis = axis;
          best_bin = b;
        }
      }
    }
    if (best_axis < 0) return -1;
    const float leaf_cost = static_cast<float>(count);
    const float split_cost = kTraversalCost + best_cost / std::max(box.area(), 1e-30f);
    if (split_cost >= leaf_cost && count <= kMaxLeaf) return -1;
    const float lo = cbox.lo[best_axis];
    const float scale = kBins / (cbox.hi[best_axis] - lo);
    auto it = std::partition(prims_.begin() + begin, prims_.begin() + end, [&](const Prim& p) {
      int b = std::min(kBins - 1, static_cast<int>((p.centroid[best_axis] - lo) * scale));
      return b <= best_bin;
    });
    int mid = static_cast<int>(it - prims_.begin());
    return (mid == begin || mid == end) ? -1 : mid;
  }

  std::vector<Prim>& prims_;
  Bvh& bvh_;
};

}  // namespace

Bvh build_bvh(const std::vector<RgTriangle>& tris) {
  if (tris.empty()) throw Error("internal error: BVH over no triangles");
  if (tris.size() > 0x7fffffffu / 2) throw Error("scene too large: more than 1G triangles");
  std::vector<Prim> prims(tris.size());
  for (std::size_t i = 0; i < tris.size(); ++i) {
    Prim& p = prims[i];
    for (const float* v : {tris[i].v0, tris[i].v1, tris[i].v2}) p.box.grow({v[0], v[1], v[2]});
    p.centroid = 0.5f * (p.box.lo + p.box.hi);
    p.index = static_cast<int>(i);
  }
  Bvh bvh;
  bvh.nodes.reserve(2 * tris.size());
  Builder(prims, bvh).build(0, static_cast<int>(prims.size()), 0);
  bvh.prim_index.resize(prims.size());
  for (std::size_t i = 0; i < prims.size(); ++i) bvh.prim_index[i] = prims[i].index;
  return bvh;
}

}  // namespace rg
