// `rastergi render`: the whole estimator of DESIGN.md on one scene. G-buffer and
// direct light in Vulkan, photon maps, gather points and caustics in OpenCL, then the
// composite: emitted + direct + caustic + indirect, each term its own image. The
// indirect term is the final gather by rasterization (Vulkan) over the irradiance
// precomputed on the model (OpenCL); the caustic estimate runs on its own thread
// meanwhile.
#pragma once

#include <cstdint>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "cl/shared_types.h"
#include "host/base/image.h"
#include "host/base/output.h"
#include "host/opencl/cl_context.h"
#include "host/render/render_error.h"
#include "host/scene/scene.h"
#include "host/stages/gather/final_gather.h"
#include "host/stages/gather/irradiance_cache.h"
#include "host/stages/photons/photon_budget.h"
#include "host/stages/photons/photon_settings.h"
#include "host/stages/primary/aovs.h"
#include "host/stages/primary/gather_points.h"
#include "host/stages/primary/selective_aa.h"
#include "vk/context.h"

namespace rg {

struct RenderOptions {
  int width = 0, height = 0;    // 0: the scene's
  unsigned spp = 1;             // G-buffer passes (sub-pixel positions) per pixel
  unsigned light_samples = 64;  // relMSE of direct ~1e-4 on both Cornell scenes (note)
  unsigned shadow_res = 512;    // per cube face
  PhotonStageSettings photons;  // photon counts, density estimates, the lattice
  unsigned directions = 256;    // final gather directions D
  unsigned gather_res = 256;    // final gather resolution R
  GatherMethod gather_method = GatherMethod::lists;
  IrradianceCacheSettings gather_cache;  // accuracy 0: every gather point gathers in full
  GatherSettings gather;
  AaSettings aa;
  unsigned seed = 1;    // every stage's random streams
  bool serial = false;  // caustics after the Vulkan passes instead of beside them
  bool progress = false;
};

struct StageTime {
  std::string name;
  double host_seconds = 0.0;    // wall time on the host clock
  double device_seconds = 0.0;  // the devices' own time (OpenCL events, Vulkan timestamps)
};

struct RenderResult {
  TermImages terms;  // emitted, direct, caustic, indirect
  Image total;
  NoiseImages noise;  // what the error estimate is made of (render_error.h)
  ErrorEstimate error_estimate;
  std::vector<StageTime> stages;
  std::size_t gather_points = 0, light_samples = 0, aa_pixels = 0;
  std::size_t direct_exact_emitters = 0;  // emitters made exact in the direct term (0: none)
  std::size_t emitter_pieces = 0;         // pixel pieces of the emitters' images (emitter_images.h)
  std::size_t chain_emission_pixels = 0;  // pixels whose chains' emission was sampled
  std::size_t chain_emission_reused = 0;  // of those, taken from a RenderReuse
  std::vector<std::uint8_t> aa_mask;      // the pixels selective AA gave extra samples
  Aovs aovs;                              // albedo, normal, depth of the first hits
  double overlap_seconds = 0.0;           // wall time from the caustics' start to both finishing
  std::size_t global_photons = 0, caustic_photons = 0, irradiance_samples = 0,
              irradiance_estimates = 0;  // photons: stored
  PhotonBudget photon_budget;            // the counts emitted, and how they were planned
  float irradiance_spacing = 0.0f;       // the lattice's, as used (the option's 0: derived)
  unsigned irradiance_range_count = 0;   // its estimates' fixed-radius count (0: k-NN)
  std::uint32_t gather_layers = 0;
  std::size_t gather_records = 0;  // points the final gather ran for (all of them without cache)
  std::uint64_t gather_peak_bytes = 0;
  std::vector<RgGatherPoint> points;  // the gather points, for tests
  double seconds = 0.0;               // wall time of the whole render
};

// What a render computes that render_to_target's budgets (photons, light samples,
// directions, gather resolution, AA samples) leave unchanged, kept between its rounds:
// the chains' emission per pixel, which depends on the scene, the image size, the seed
// and the GatherSettings alone, and costs a glass scene as much as the final gather
// (cornell-caustics: 0.9 s of a 3.4 s pilot). A pixel the new camera samples add is
// traced; a key that differs (another scene, size, seed or settings) starts it afresh.
struct RenderReuse {
  const Scene* scene = nullptr;  // the key: the same Scene object, unchanged between renders
  int width = 0, height = 0;
  unsigned seed = 0;
  GatherSettings gather;
  ChainEmission chains;  // empty until a render fills it
};

// With `reuse`, the render takes from it what its key allows and leaves its own there:
// the images are the same as without (tests/chain_emission_test.cpp).
RenderResult render(vk::Context& vk, const ClContext& cl, const Scene& scene,
                    const RenderOptions& options, RenderReuse* reuse = nullptr);

// Writes total.{exr,png}, one EXR per term and render.json with the settings, counts
// and stage times, and the fields of `extra` if given.
void write_render(const std::string& dir, const Scene& scene, const RenderResult& r,
                  const RenderOptions& options, const std::string& command, float exposure,
                  const nlohmann::json* extra = nullptr);

}  // namespace rg
