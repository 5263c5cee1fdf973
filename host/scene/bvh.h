// A binned-SAH bounding volume hierarchy over the scene's triangles, built on the
// host and flattened into the node array the OpenCL kernels traverse
// (cl/bvh_traverse.h).
#pragma once

#include <vector>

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

}  // namespace rg
