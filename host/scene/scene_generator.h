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

}  // namespace rg
