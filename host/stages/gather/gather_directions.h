// The final gather's directions: D points of a spherical Fibonacci set (near-uniform
// over the sphere for any D), rotated at random per render, each with a random
// sub-texel offset for its orthographic grid, so that the directions' and the texels'
// discreteness both turn into soft, unstructured banding instead of fixed patterns.
#pragma once

#include <glm/glm.hpp>
#include <vector>

namespace rg {

struct GatherDir {
  glm::vec3 dir;     // unit
  glm::vec2 jitter;  // in [0, 1): the grid's sub-texel offset
};

std::vector<GatherDir> gather_directions(unsigned count, unsigned seed);

}  // namespace rg
