// The global photon map's irradiance precomputed on the model: every diffuse triangle
// carries a barycentric lattice of sample points, level n (n+1)(n+2)/2 samples spaced
// at most `spacing` apart along its edges; a point's irradiance interpolates the three
// lattice samples of the sub-triangle holding it. Lattice points on a shared edge sit at
// the same positions in both triangles, so coplanar neighbours agree there and no
// gutters are needed (unlike a texel atlas). Outgoing radiance is albedo/pi * E.
#pragma once

#include <glm/glm.hpp>
#include <vector>

#include "cl/photon_types.h"
#include "photon_density.h"
#include "scene.h"

namespace rg {

struct IrradianceLattice {
  float spacing = 0.0f;
  std::vector<rg_u32> tri_first;  // per scene triangle: index of its first sample
  std::vector<rg_u32> tri_level;  // per scene triangle: n, or 0 for a non-diffuse one
  std::vector<float> irradiance;  // RGB per sample
  std::size_t samples() const { return irradiance.size() / 3; }
  double seconds = 0.0;  // density kernel device time

  // E at barycentrics (b1, b2) of scene triangle `tri` (b0 = 1 - b1 - b2).
  glm::vec3 at(int tri, float b1, float b2) const;
};

struct LatticeSettings {
  float spacing = 0.0f;             // 0: derived from the photon count
  float photons_per_sample = 4.0f;  // ... so that each sample has about this many
  unsigned max_level = 512;
};

IrradianceLattice precompute_irradiance(const Scene& scene, const PhotonDensity& global_map,
                                        std::size_t photon_count, const DensitySettings& density,
                                        const LatticeSettings& settings);

// Total area of the diffuse triangles.
double diffuse_area(const Scene& scene);
// The diffuse triangles: the surfaces photons are stored on.
std::vector<RgTriangle> diffuse_triangles(const Scene& scene);

}  // namespace rg
