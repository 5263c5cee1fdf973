// Density estimates from a photon map at arbitrary points (cl/photon_density.cl):
// the irradiance of the global map and the caustic estimate use the same kernel, the
// former with a box filter, the latter with a cone filter.
#pragma once

#include <vector>

#include "cl/photon_types.h"
#include "cl_context.h"

namespace rg {

struct DensitySettings {
  unsigned k = 100;         // neighbours
  float max_radius = 0.0f;  // search radius cap, in scene units (required)
  bool cone = false;        // cone filter (caustics) instead of box
  float cone_k = 1.1f;      // Jensen's cone constant
  // Box filter only: more than k widens the k-NN radius to one expected to hold this
  // many photons and sums them all (less noise, more blur); k or less: plain k-NN.
  unsigned range_count = 0;
};

struct DensityResult {
  std::vector<float> irradiance;  // RGB per query
  std::vector<int> found;         // neighbours used per query
  double kernel_seconds = 0.0;    // device time (OpenCL profiling)
};

class PhotonDensity {
 public:
  // Uploads the map (kd-tree order) once; estimates then run against it. `surfaces` are
  // the triangles photons are stored on (the scene's diffuse ones): the box filter
  // divides by their area inside the search ball. Without them it divides by pi r^2.
  PhotonDensity(const ClContext& cl, const std::vector<RgPhoton>& photons,
                const std::vector<RgTriangle>& surfaces = {});
  DensityResult estimate(const std::vector<RgQuery>& queries, const DensitySettings& s) const;
  // The neighbour sets (tree indices, unordered, -1 padded to k) for tests.
  std::vector<int> neighbours(const std::vector<RgQuery>& queries, const DensitySettings& s) const;

 private:
  const ClContext& cl_;
  std::size_t count_, surface_count_;
  ClMem photons_, surface_tris_, surface_nodes_;
  ClProgram program_;
};

}  // namespace rg
