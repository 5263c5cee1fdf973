// Which triangle edges close a corner, and on which side: the final gather's fallback
// to a triangle's plane met outside it (gather_resolve.comp) is right only there. Within
// a texel of a concave edge (a floor meeting a wall) a ray's texel can hold neither
// triangle inside, and the plane beyond the floor's edge, behind the wall, stands in
// for the wall it meets. Past an edge that nothing else touches (the floor's front edge
// at the Cornell box's open front) or a convex one (a block's top), the ray leaves
// through the opening or passes the solid, and the plane beyond it is void: taken as a
// hit, the lit rim lends its light to what looks out through the opening (the box's
// indirect mean read +0.5..+0.9%).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "cl/shared_types.h"

namespace rg {

// Per triangle, six bits. Bit k (k = 0, 1, 2: the edge opposite vertex k) is set when
// the edge is closed on the triangle's front side (counter-clockwise, the side of
// cross(v1 - v0, v2 - v0)): another triangle touches it, within `eps` of a point a
// quarter, half or three quarters along it, and reaches in front of the plane by more
// than `eps`, or lies within `eps` of the plane and continues the triangle past the
// edge (one overlapping it closes nothing). Bit 3 + k is the same for the back side.
// Triangles of no area get all six (the fallback stays as it was). Edges whose two
// vertices another triangle shares bit for bit are matched without a distance test;
// those left open on a side (T-junctions, separately modelled quads, boundaries, folds)
// go on to the distance test, by a BVH over them.
std::vector<uint32_t> closed_edges(std::span<const RgTriangle> tris, double eps);

constexpr uint32_t kAllEdgesClosed = 0x3fu;

}  // namespace rg
