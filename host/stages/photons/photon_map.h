// The photon stage's first half (cl/photon_trace.cl): emission in proportion to power,
// tracing into a global and a caustic photon map, a deterministic order, and the
// kd-trees the density kernels search.
#pragma once

#include <cstdint>
#include <vector>

#include "cl/photon_types.h"
#include "host/opencl/cl_context.h"
#include "host/opencl/cl_scene.h"
#include "host/scene/scene.h"
#include "host/stages/photons/photon_settings.h"

namespace rg {

struct PhotonPassStats {
  unsigned emitted = 0;      // photons launched
  std::size_t stored = 0;    // photons in the map
  double trace_seconds = 0;  // kernel time (OpenCL profiling), all tries
  double sort_seconds = 0, tree_seconds = 0;
  int tries = 0;  // more than the batches when a store buffer had to grow
};

struct PhotonMaps {
  std::vector<RgPhoton> global;   // kd-tree order
  std::vector<RgPhoton> caustic;  // kd-tree order; empty without mirror/glass
  // The global pass's caustic photons (L ..D S+ D paths, which the aimed pass cannot
  // make), kd-tree order. They carry the global pass's power, often ten times an aimed
  // photon's, so they get a density estimate of their own: mixed into one k-NN, a few of
  // them dominate each estimate, and the more aimed photons, the worse that gets.
  std::vector<RgPhoton> caustic_via_diffuse;
  bool has_caustic_map = false;
  // Per scene triangle: 1 where photons reached a diffuse triangle's back face (a wall
  // wound the wrong way, a free-standing panel lit from behind), which then needs
  // irradiance on that side too (irradiance_lattice.h).
  std::vector<std::uint8_t> back_lit;
  std::vector<RgSphere> specular_spheres;
  double emitted_power[3] = {0, 0, 0};  // sum over the global pass's photons, in double
  double light_power[3] = {0, 0, 0};    // the lights' total power, Le * area * pi
  PhotonPassStats global_stats, caustic_stats;
};

// Bounding spheres of the scene's mirror/glass objects (one per OBJ object).
std::vector<RgSphere> specular_bounding_spheres(const Scene& scene);

// Uses the settings' photon counts (none left to the scene) and depth; `seed` picks the photons'
// random streams.
PhotonMaps trace_photon_maps(const ClContext& cl, const ClScene& cs, const Scene& scene,
                             const PhotonStageSettings& settings, unsigned seed);

}  // namespace rg
