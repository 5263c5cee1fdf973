// The diffuse surface as the density estimate's area must see it: each point of the
// tangent plane counted once. Two same-facing triangles that overlap, in one plane (a
// decal, coplanar quads on a floor) or stacked closer than the photons' slab (a rug on
// the floor), hold one layer of photons between them: the top one takes them, and the
// photon test accepts both planes. Summing both triangles' areas inside a search ball
// counts the overlap twice and darkens it (coplanar-quads: indirect mean 4 to 7% low,
// the whole room darkened by its floor; the Cornell ceiling beside its light, 0.1 mm
// under it). So each triangle loses, for the area, the part that a triangle above it
// (or, in one plane, an earlier one) covers. That takes the covered part to be dark, in
// the shadow of the one above: a covered surface that itself emits into the gap would
// put a second layer of photons there, which this does not see.
#pragma once

#include <vector>

#include "cl/shared_types.h"

namespace rg {

// Triangles that no same-facing triangle overlaps come back unchanged, bit for bit and
// in their order; an overlapped one is replaced by the convex pieces (fans, its winding
// kept) of what is left of it, in its own plane. Triangles overlap when their normals
// are within about 0.8 degrees, the other's vertices are within `slab` of the plane
// (or within 1e-5 of their size, for `slab` 0) and their projections onto it
// share area. `slab` is the photon search's half-thickness (RG_SLAB_FRACTION times the
// search radius).
std::vector<RgTriangle> without_stacked_overlaps(const std::vector<RgTriangle>& tris, float slab);

}  // namespace rg
