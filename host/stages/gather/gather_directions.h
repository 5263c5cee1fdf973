// The final gather's directions: D points of a spherical Fibonacci set (near-uniform
// over the sphere for any D), rotated at random per render, each with a random
// sub-texel offset for its orthographic grid, so that the directions' and the texels'
// discreteness both turn into soft, unstructured banding instead of fixed patterns.
#pragma once

#include <vector>

namespace rg {

// The layout the final gather reads (its frames are built from it).
struct GatherDirection {
  float dir[4];     // xyz: unit direction w (normalised again on use); w: 0
  float jitter[4];  // x, y: sub-texel offset of the texel grid, in [0, 1); z, w: 0
};
static_assert(sizeof(GatherDirection) == 32);

std::vector<GatherDirection> gather_directions(unsigned count, unsigned seed);

}  // namespace rg
