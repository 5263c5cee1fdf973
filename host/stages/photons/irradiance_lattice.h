// The global photon map's irradiance precomputed on the model: every diffuse triangle
// carries a barycentric lattice of sample points, level n (n+1)(n+2)/2 samples spaced
// at most `spacing` apart along its edges; a point's irradiance interpolates the three
// lattice samples of the sub-triangle holding it. Lattice points on a shared edge sit at
// the same positions in both triangles (to the inset below, a few ray epsilons), so
// coplanar neighbours agree there and no gutters are needed (unlike a texel atlas).
// Outgoing radiance is albedo/pi * E.
// Diffuse surfaces are two-sided: a triangle that photons reached from behind gets a
// second lattice for its back face.
#pragma once

#include <cstdint>
#include <glm/glm.hpp>
#include <vector>

#include "cl/photon_types.h"
#include "host/scene/scene.h"
#include "host/stages/photons/photon_density.h"

namespace rg {

struct IrradianceLattice {
  float spacing = 0.0f;
  unsigned range_count = 0;       // the estimates' DensitySettings::range_count, as used
  std::vector<rg_u32> tri_first;  // per scene triangle: index of its first sample
  std::vector<rg_u32> tri_level;  // per scene triangle: n, or 0 for a non-diffuse one
  // Per scene triangle: index of the first sample of its back face's lattice (the same
  // level and layout), or kNoBack where no photon reached its back.
  std::vector<rg_u32> tri_back_first;
  static constexpr rg_u32 kNoBack = RG_NO_LATTICE;
  std::vector<float> irradiance;  // RGB per sample
  std::size_t samples() const { return irradiance.size() / 3; }
  // Density estimates run: fewer than samples() where level-1 triangles share corners.
  std::size_t estimates = 0;
  double seconds = 0.0;  // density kernel device time

  // E at barycentrics (b1, b2) of scene triangle `tri` (b0 = 1 - b1 - b2), on its front
  // face or its back (0 where the back has no lattice).
  glm::vec3 at(int tri, float b1, float b2, bool back = false) const;
};

// The inset the renderer uses, in ray epsilons (SceneArrays::ray_epsilon).
constexpr float kInsetRayEpsilons = 4.0f;

struct LatticeSettings {
  float spacing = 0.0f;             // 0: derived from the photon count
  float photons_per_sample = 4.0f;  // ... so that each sample has about this many
  // A floor on the derived spacing. Where it binds, the estimates' fixed-radius count
  // (DensitySettings::range_count) grows by the samples' area ratio, so that the photons
  // a coarser sample stands for are all used: the lattice's size stops growing with
  // the photon count, and its noise still falls with it.
  float min_spacing = 0.0f;
  unsigned max_level = 512;
  // Samples on a triangle's edges and corners are moved this far (at most a quarter of
  // the way) toward its centroid: an edge where the surface meets a wall then lies
  // strictly ahead of them, and the visibility star's rays (cl/visibility_star.h) stop
  // there instead of starting on it. Scene units: kInsetRayEpsilons ray epsilons.
  float inset = 0.0f;
  std::uint64_t max_samples = 0;  // 0: no limit but the 32-bit indices
};

// `back_lit` (per scene triangle, or empty): the triangles that also get a lattice on
// their back face (PhotonMaps::back_lit).
IrradianceLattice precompute_irradiance(const Scene& scene, const PhotonDensity& global_map,
                                        std::size_t photon_count, const DensitySettings& density,
                                        const LatticeSettings& settings,
                                        const std::vector<std::uint8_t>& back_lit = {});

// Total area of the diffuse triangles.
double diffuse_area(const Scene& scene);
// The diffuse triangles: the surfaces photons are stored on.
std::vector<RgTriangle> diffuse_triangles(const Scene& scene);

}  // namespace rg
