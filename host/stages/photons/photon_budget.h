// How many photons a scene needs, planned from a small pilot pass: each map's k-NN ball,
// measured where the map's photons lie, must be small enough, and its radius falls as
// one over the square root of the photons emitted.
//
//  - The global map and the aimed caustic map: a median radius of at most 1% of the
//    scene's diagonal. Their light is seen at full weight (the global map's through the
//    lattice and the final gather, the caustic map's directly), so they must resolve it.
//  - The global pass's caustic photons (L ..D S+ D, photon_map.h), whose estimate has a
//    search cap (2% of the diagonal): a median radius of at most 90% of the cap, so that
//    most estimates find their k photons. A capped estimate has fewer photons than its k
//    and is noisier than the estimate promises. Their light is a small part of the caustic
//    term, so they need not resolve it finer: on cornell-caustics, the global photons
//    this asks for (1M) against twice as many gave 2.98e-4 against 2.82e-4 in the caustic
//    term for 1.9 s more. Where they carry little of the light (their power under
//    kViaShare of the global map's), their need falls as the square of their share: a
//    capped estimate's variance goes as one over the photons, and its part of the image's
//    relMSE as the square of its share. Unscaled, subpixel-light's caustic photons (0.9%
//    of its light) asked for 7.2M global photons, 13 s against 3.2 s, for no gain.
//
// The counts are those of the pass that meets every need, no more than kMaxPhotons and
// no fewer than a floor: kMinPhotons global (below it the stage's fixed costs dominate)
// and kMinCausticPhotons aimed. The aimed map's light is focused, and where it is focused
// more finely than the median ball shows, a k-NN ball spills it off its surface: at 250k
// aimed photons nested-glass' caustic term lost 1.4% of its light (its image mean 0.986 of
// the reference's; 0.998 at 500k, 0.996 at 1M), camera-in-glass' caustic relMSE was 3.0e-4
// against 2.6e-4 at 500k. The radii do not depend on the image's size: a density
// estimate's bias and noise at a point are the same however finely the image samples it.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "cl/photon_types.h"
#include "host/opencl/cl_context.h"
#include "host/opencl/cl_scene.h"
#include "host/scene/scene.h"
#include "host/stages/photons/photon_settings.h"

namespace rg {

inline constexpr unsigned kPilotPhotons = 1u << 16;
inline constexpr unsigned kMinPhotons = 250000;
inline constexpr unsigned kMinCausticPhotons = 500000;
inline constexpr unsigned kMaxPhotons = 8u << 20;
inline constexpr float kResolvedRadius = 0.01f;  // of the scene's diagonal
inline constexpr float kUncappedShare = 0.9f;    // of the caustic search's cap
inline constexpr double kViaShare = 0.05;        // cornell-caustics' is 7%

// The distance from `p` to the k-th nearest photon of `tree` (build_kd_tree's order);
// infinity where the map holds fewer than k.
float knn_radius(const std::vector<RgPhoton>& tree, const float p[3], unsigned k);

// The median of knn_radius over `samples` of the map's own photons, spread evenly over
// their keys (so over the light's power, which a map spreads evenly over its photons);
// infinity for a map of fewer than k photons.
float median_knn_radius(const std::vector<RgPhoton>& tree, unsigned k, std::size_t samples);

struct PhotonBudget {
  unsigned global_photons = 0, caustic_photons = 0;
  // One line for the log: the pilot's median radii over the scene's diagonal and what
  // they asked for; empty where no pilot ran.
  std::string summary;
};

// The photon counts `settings` leaves to the scene (kPhotonsFromScene), from a pilot
// pass seeded apart from the render's; counts the settings give are kept.
PhotonBudget plan_photon_budget(const ClContext& cl, const ClScene& cs, const Scene& scene,
                                const PhotonStageSettings& settings, unsigned seed);

// `settings` with the counts it leaves to the scene planned (as above); the same
// settings, and no pilot, where it gives both.
PhotonStageSettings with_photon_budget(const ClContext& cl, const ClScene& cs, const Scene& scene,
                                       const PhotonStageSettings& settings, unsigned seed);

}  // namespace rg
