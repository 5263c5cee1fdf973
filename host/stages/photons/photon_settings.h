// The photon stage's settings, one struct for every command that runs the stage
// (`render`, `photons`, the bench): the photon counts, the density estimates' neighbour
// counts and radii, and the irradiance lattice's spacing and size cap.
#pragma once

#include <cstdint>

namespace rg {

// A photon count the scene decides (photon_budget.h).
inline constexpr unsigned kPhotonsFromScene = 0xffffffffu;

struct PhotonStageSettings {
  unsigned global_photons = kPhotonsFromScene;
  unsigned caustic_photons = kPhotonsFromScene;  // 0: no caustic map; ignored without mirror/glass
  unsigned max_depth = 64;                       // bounces per photon path, specular ones included
  unsigned trace_batch = 1u << 20;  // photons a trace launch (the maps do not depend on it)
  unsigned k_global = 100;          // neighbours per irradiance sample on the model
  unsigned irradiance_count = 0;    // > k_global: fixed-radius estimate over this many
  // Neighbours per caustic estimate: the most the heap holds (RG_KNN_MAX). The caustic
  // term's error was the k-NN estimate's noise, not its blur: at 64, tir-slab's caustic
  // relMSE stayed at 0.0046 with 4x the photons and fell to 0.0022 at 128; every scene
  // with a caustic was better at 128 (cornell-caustics' caustic 4.1e-4 -> 3.0e-4).
  unsigned k_caustic = 128;
  // > k_caustic: each estimate may widen its k-NN radius as far as one expected to hold
  // this many photons (cone-filtered: less noise for more blur) ...
  unsigned caustic_count = 1024;
  // ... as far as its estimate stays within this many standard deviations of the
  // narrower radii's (the intersection of confidence intervals, cl/photon_density.cl): a
  // flat caustic takes the widest, a sharp one stops where the blur shows. 0: always the
  // widest. Widened to 512 photons without it, cornell-caustics' sharp caustic at 256x256
  // blurred to twice its error (caustic relMSE 3.0e-4 -> 5.9e-4) and was held at 3.0e-4
  // only by capping the radius at two pixels' footprint, which kept the gain from
  // mirror-mirror (caustic 0.0047); with the rule, 2.65e-4 and 0.0027. From 1.5 to 3
  // standard deviations, the caustic errors moved by under 3%.
  float caustic_ici_gamma = 2.0f;
  float max_radius_global = 0.0f;   // 0: 5% of the scene's diagonal
  float max_radius_caustic = 0.0f;  // 0: 2% of the scene's diagonal
  float lattice_spacing = 0.0f;     // 0: from the photon count ...
  // ... so that each lattice sample has about this many photons; 0: a quarter of what
  // one irradiance estimate takes (max(k_global, irradiance_count)), see precompute_lattice.
  float photons_per_sample = 0.0f;
  // The derived spacing's floor (the render: from the pixel footprint); where it binds,
  // each estimate widens to cover its larger share of the photons. 0: none.
  float min_lattice_spacing = 0.0f;
  // The most lattice samples the lattice's consumer can hold (the render: what one
  // storage buffer of the Vulkan device holds); 0: no limit but the 32-bit indices.
  std::uint64_t max_lattice_samples = 0;
};

}  // namespace rg
