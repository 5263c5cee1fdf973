// A binned-SAH bounding volume hierarchy over the scene's triangles, built on the
// host and flattened into the node array the OpenCL kernels traverse
// (cl/bvh_traverse.h).
#pragma once

#include <vector>

#include <glm/glm.hpp>

#include "cl/shared_types.h"

namespace rg {

struct Bvh {
  std::vector<RgBvhNode> nodes;
  std::vector<int> prim_index;  // BVH order -> scene triangle index
  int depth = 0;                // deepest leaf; at most kMaxDepth

  static constexpr int kMaxDepth = 60;  // below the kernels' traversal stack of 64

  // `v` (per scene triangle) rearranged into BVH order.
  template <class T>
  std::vector<T> reorder(const std::vector<T>& v) const {
    std::vector<T> out(prim_index.size());
    for (std::size_t i = 0; i < prim_index.size(); ++i) out[i] = v[prim_index[i]];
    return out;
  }
};

Bvh build_bvh(const std::vector<RgTriangle>& tris);

// Calls f(i) for every primitive i (its index in what the BVH was built over) whose
// leaf's box meets [lo, hi]: a superset of the primitives whose own boxes meet it.
template <class F>
void for_each_near(const Bvh& bvh, glm::dvec3 lo, glm::dvec3 hi, F&& f) {
  if (bvh.nodes.empty()) return;
  int stack[Bvh::kMaxDepth + 4];
  int sp = 0, node = 0;
  for (;;) {
    const RgBvhNode& nd = bvh.nodes[static_cast<std::size_t>(node)];
    const bool meets = nd.bmin[0] <= hi.x && nd.bmax[0] >= lo.x && nd.bmin[1] <= hi.y &&
                       nd.bmax[1] >= lo.y && nd.bmin[2] <= hi.z && nd.bmax[2] >= lo.z;
    if (meets && nd.count == 0) {
      stack[sp++] = nd.offset;
      node = node + 1;
      continue;
    }
    if (meets)
      for (int k = 0; k < nd.count; ++k) f(bvh.prim_index[static_cast<std::size_t>(nd.offset + k)]);
    if (sp == 0) return;
    node = stack[--sp];
  }
}

}  // namespace rg
