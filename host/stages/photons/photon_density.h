// Density estimates from a photon map at arbitrary points (cl/photon_density.cl):
// the irradiance of the global map and the caustic estimate use the same kernel, the
// former with a box filter, the latter with a cone filter.
#pragma once

#include <cstdint>
#include <vector>

#include "cl/photon_types.h"
#include "host/opencl/cl_context.h"

namespace rg {

struct SceneArrays;
struct Scene;

// The geometry density estimates consult, built once per scene on the host and shared
// by every map (each uploads what it needs to its context). Both BVHs are in BVH order.
struct DensityGeometry {
  // The diffuse triangles photons are stored on: the box filter divides by their area
  // inside the search ball (and the visibility star) instead of pi r^2.
  std::vector<RgTriangle> surface_tris;
  std::vector<RgBvhNode> surface_nodes;
  // Every triangle: what stops the visibility star's rays (cl/visibility_star.h).
  std::vector<RgTriangle> occluder_tris;
  std::vector<RgBvhNode> occluder_nodes;
  float ray_epsilon = 0.0f;
};

// The diffuse triangles' BVH is built here, with a reversed copy of each triangle whose
// back is lit (`back_lit` per scene triangle, or empty), so that estimates on its back
// face find their area too, and with stacked same-facing overlaps cut apart within the
// slab of a search of `max_radius` (stacked_surfaces.h); the occluders are the scene's
// own BVH.
DensityGeometry density_geometry(const Scene& scene, const SceneArrays& arrays, float max_radius,
                                 const std::vector<std::uint8_t>& back_lit = {});

struct DensitySettings {
  unsigned k = 100;         // neighbours
  float max_radius = 0.0f;  // search radius cap, in scene units (required)
  bool cone = false;        // cone filter (caustics) instead of box
  float cone_k = 1.1f;      // Jensen's cone constant
  // More than k widens the k-NN radius to one expected to hold this many photons and
  // sums them all, with the box or the cone filter (less noise, more blur); k or less:
  // plain k-NN.
  unsigned range_count = 0;
  // > 0: each query's radius chosen among the k-NN radius, the widened one and radii
  // between (their discs' areas about 2x apart), by the intersection of confidence
  // intervals of this many standard deviations (cl/photon_density.cl); 0: the widened
  // radius.
  float ici_gamma = 0.0f;
};

struct DensityResult {
  std::vector<float> irradiance;  // RGB per query
  // Its noise, RGB per query: half the difference of the estimates from the map's two
  // halves (its photons of even and of odd path index), at the full estimate's radius
  // and area (host/render/render_error.h).
  std::vector<float> noise;
  // Its blur, RGB per query: the bias of the estimate at its chosen radius, from the
  // estimates at two radii (0 where no radius was chosen, DensitySettings's ici_gamma
  // 0), and the blur's own noise, its halves' half difference (cl/photon_density.cl).
  std::vector<float> blur, blur_noise;
  std::vector<int> found;       // neighbours used per query
  double kernel_seconds = 0.0;  // device time (OpenCL profiling)
};

class PhotonDensity {
 public:
  // Hands the map (kd-tree order) to the device once, in place where the device can
  // read host memory (`photons` must then outlive this object and stay unchanged);
  // estimates then run against it. Without geometry every photon in the ball counts and
  // the box filter divides by pi r^2.
  PhotonDensity(const ClContext& cl, const std::vector<RgPhoton>& photons,
                const DensityGeometry* geometry = nullptr);
  DensityResult estimate(const std::vector<RgQuery>& queries, const DensitySettings& s) const;
  // The neighbour sets (tree indices, unordered, -1 padded to k) for tests.
  std::vector<int> neighbours(const std::vector<RgQuery>& queries, const DensitySettings& s) const;

 private:
  const ClContext& cl_;
  std::size_t count_, surface_count_ = 0, occluder_count_ = 0;
  float ray_epsilon_ = 0.0f;
  ClMem photons_, bounds_, surface_tris_, surface_nodes_, occluder_tris_, occluder_nodes_;
  ClProgram program_;
};

}  // namespace rg
