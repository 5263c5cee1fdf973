// `rastergi photons`'s view of the photon stage: every pixel's first diffuse hit (seen
// directly or through mirror and glass) shaded from the precomputed irradiance alone,
// and a caustic-only image.
#pragma once

#include <vector>

#include "cl/photon_types.h"
#include "host/base/image.h"
#include "host/opencl/cl_context.h"
#include "host/opencl/cl_scene.h"
#include "host/scene/scene.h"
#include "host/stages/photons/photon_stage.h"

namespace rg {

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
