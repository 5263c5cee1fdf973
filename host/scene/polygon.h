// Triangulation of one planar polygon (an OBJ face of more than three vertices) by ear
// clipping in the plane of its Newell normal. tinyobjloader's own ear clipping tests
// convexity against the origin instead of the polygon's orientation and gives up on
// many concave polygons, silently dropping part of the face (20 of the 64 triangles of
// assimp's concave_polygon.obj), so the loader triangulates those itself. On a convex
// polygon tinyobjloader always completes (some vertex passes its test at every step),
// and the loader leaves those to it, so that the triangles of the quads every scene
// is made of stay the ones they always were.
#pragma once

#include <array>
#include <glm/glm.hpp>
#include <span>
#include <vector>

namespace rg {

struct PolygonTriangles {
  std::vector<std::array<int, 3>> triangles;  // indices into the polygon, its winding kept
  bool fan = false;  // no ear clipping was possible (self-intersecting, too many vertices)
};

// True when the polygon turns one way at every vertex (collinear vertices allowed) and
// winds around once, or has no area: what tinyobjloader triangulates completely.
bool is_convex(std::span<const glm::vec3> vertices);

// n - 2 triangles for n >= 3 vertices. A convex polygon gives the fan from its first
// vertex: (0 1 2), (0 2 3), ... Collinear and repeated vertices give zero-area
// triangles (which the loader skips).
PolygonTriangles triangulate_polygon(std::span<const glm::vec3> vertices);

}  // namespace rg
