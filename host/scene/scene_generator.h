// Scenes made in code for the scaling bench: the Cornell box with a tessellated
// diffuse sphere, so the room, its light and its image stay the same while the
// triangle count grows to a million and more.
#pragma once

#include "host/scene/scene.h"

namespace rg {

// The embedded Cornell box plus a white sphere (radius 75, resting near the front
// right corner) of about `sphere_triangles` triangles (at least 8): a UV sphere, wound
// counter-clockwise seen from outside.
Scene tessellated_room(unsigned sphere_triangles);

// Appends a UV sphere of about `triangles` triangles (at least 8), wound
// counter-clockwise seen from outside, with the given material and object indices.
// Its vertices are shared bit for bit by the triangles that meet there, but on the seam
// (phi = 0 and 2 pi round differently).
void add_uv_sphere(Scene& s, const glm::dvec3& centre, double radius, unsigned triangles,
                   int material, int object);

}  // namespace rg
