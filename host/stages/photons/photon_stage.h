// The whole photon stage as later stages use it: both photon maps, their density
// estimators, and the global map's irradiance precomputed on the model; plus
// `rastergi photons`'s view of it (every pixel's first diffuse hit shaded from the
// precomputed irradiance alone, and a caustic-only image).
#pragma once

#include <memory>

#include "host/base/image.h"
#include "host/opencl/cl_context.h"
#include "host/opencl/cl_scene.h"
#include "host/scene/scene.h"
#include "host/stages/photons/irradiance_lattice.h"
#include "host/stages/photons/photon_density.h"
#include "host/stages/photons/photon_map.h"

namespace rg {

struct PhotonStageSettings {
  PhotonSettings photons;
  unsigned k_global = 100;
  unsigned irradiance_count = 0;  // > k_global: fixed-radius estimate over this many
  unsigned k_caustic = 64;
  float max_radius_global = 0.0f;   // 0: 5% of the scene's diagonal
  float max_radius_caustic = 0.0f;  // 0: 2% of the scene's diagonal
  float lattice_spacing = 0.0f;     // 0: from the photon count
};

struct PhotonStage {
  PhotonMaps maps;
  DensityGeometry geometry;
  std::unique_ptr<PhotonDensity> global, caustic;
  std::unique_ptr<PhotonDensity> caustic_via_diffuse;  // null when the global pass made none
  DensitySettings global_density, caustic_density;
  IrradianceLattice lattice;
};

PhotonStage run_photon_stage(const ClContext& cl, const ClScene& cs, const Scene& scene,
                             const PhotonStageSettings& settings);

struct PhotonView {
  Image irradiance;  // sum over samples of weight * albedo/pi * E (lattice), per pixel mean
  Image caustic;     // the same with the caustic map's cone-filtered estimate
  double hits_seconds = 0.0, caustic_seconds = 0.0;
};

PhotonView render_photon_view(const ClContext& cl, const ClScene& cs, const Scene& scene,
                              const PhotonStage& stage, int width, int height, unsigned spp,
                              unsigned seed);

// The per-sample first diffuse hits that render_photon_view shades (spp per pixel,
// pixel-major), for tests.
std::vector<RgSurfaceHit> first_diffuse_hits(const ClContext& cl, const ClScene& cs,
                                             const Scene& scene, int width, int height,
                                             unsigned spp, unsigned seed, double* seconds);

}  // namespace rg
