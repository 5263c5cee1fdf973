// A pointerless, balanced kd-tree over photons (Jensen's photon map layout, built by
// recursive median splits): the photons are reordered so that the median of every
// range is its node, with its split axis stored in the photon. O(n log n).
// cl/knn.h traverses it; kd_tree_test.cpp checks it against brute force.
#pragma once

#include <vector>

#include "cl/photon_types.h"

namespace rg {

// Reorders `photons` into tree order and sets each one's `axis`.
void build_kd_tree(std::vector<RgPhoton>& photons);

// The bounding boxes of the top RG_KD_BOUND_LEVELS levels' nodes of a tree that
// build_kd_tree made, RG_KD_BOUNDED_NODES of them numbered as RgKdBounds says: the
// search (cl/knn.h) skips a node whose photons all lie out of its reach.
std::vector<RgKdBounds> kd_tree_bounds(const std::vector<RgPhoton>& photons);

}  // namespace rg
