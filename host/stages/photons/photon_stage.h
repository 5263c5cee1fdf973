// The whole photon stage as later stages use it: both photon maps with what their
// density estimates need (their settings and the geometry they consult), the global
// map's irradiance precomputed on the model, and the caustic estimate at any points.
// `render` and `photons` run the same stage with the same settings.
#pragma once

#include <vector>

#include "cl/photon_types.h"
#include "cl/shared_types.h"
#include "host/opencl/cl_context.h"
#include "host/opencl/cl_scene.h"
#include "host/scene/scene.h"
#include "host/stages/photons/irradiance_lattice.h"
#include "host/stages/photons/photon_budget.h"
#include "host/stages/photons/photon_density.h"
#include "host/stages/photons/photon_map.h"
#include "host/stages/photons/photon_settings.h"

namespace rg {

struct PhotonStage {
  PhotonMaps maps;
  DensityGeometry geometry;
  DensitySettings global_density, caustic_density;
  IrradianceLattice lattice;  // empty until precompute_lattice()
  PhotonBudget budget;        // the counts traced, planned where the settings leave them
};

// The first half: both photon maps, with the counts the settings leave to the scene
// planned first (photon_budget.h), the density settings (radii from the scene's size
// where the settings leave them 0) and the geometry the estimates consult.
PhotonStage trace_photons(const ClContext& cl, const ClScene& cs, const Scene& scene,
                          const PhotonStageSettings& settings, unsigned seed);

// The second half: the global map's irradiance on the model (stage.lattice), estimated
// on `cl` by an estimator that lives as long as this call.
void precompute_lattice(const ClContext& cl, const ClScene& cs, const Scene& scene,
                        const PhotonStageSettings& settings, PhotonStage& stage);

// PhotonStageSettings::min_lattice_spacing for an image `height` pixels tall through
// the scene's camera: a quarter of a pixel's footprint at the distance from the eye to
// the scene's centre (0 where that is not finite).
float lattice_spacing_floor(const Scene& scene, int height);

// Both halves.
PhotonStage run_photon_stage(const ClContext& cl, const ClScene& cs, const Scene& scene,
                             const PhotonStageSettings& settings, unsigned seed);

struct CausticEstimate {
  std::vector<float> irradiance;        // RGB per query; empty when the scene has no caustic map
  std::vector<float> noise;             // RGB per query: the estimates' (DensityResult's), summed
  std::vector<float> blur, blur_noise;  // RGB per query: likewise
  double device_seconds = 0.0;
};

// The caustic term's irradiance at each query: the aimed photons and the global pass's
// caustic photons each estimated on its own (photon_map.h says why) and summed. The
// estimators are built on `cl`, so a caller on another thread passes a context of its
// own (the render's caustics have their own queue).
CausticEstimate caustic_irradiance(const ClContext& cl, const PhotonStage& stage,
                                   const std::vector<RgQuery>& queries);
// The same at gather points (their positions and normals).
CausticEstimate caustic_irradiance(const ClContext& cl, const PhotonStage& stage,
                                   const std::vector<RgGatherPoint>& points);

}  // namespace rg
