// `rastergi render`: the whole estimator of DESIGN.md on one scene. G-buffer and
// direct light in Vulkan, photon maps, gather points and caustics in OpenCL, then the
// composite: emitted + direct + caustic + indirect, each term its own image. Until the
// rasterized final gather exists, the indirect term is read from the global photon
// map at the gather points (its photons whose previous vertex was diffuse only), and
// is named provisional wherever it is written.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "cl_context.h"
#include "gather_points.h"
#include "image.h"
#include "photon_map.h"
#include "scene.h"
#include "selective_aa.h"
#include "vk_context.h"

namespace rg {

struct RenderOptions {
  int width = 0, height = 0;    // 0: the scene's
  unsigned spp = 1;             // G-buffer passes (sub-pixel positions) per pixel
  unsigned light_samples = 64;  // relMSE of direct ~1e-4 on both Cornell scenes (note)
  unsigned shadow_res = 512;    // per cube face
  PhotonSettings photons;       // global and caustic photon counts, seed
  unsigned k_caustic = 64, k_indirect = 128;
  GatherSettings gather;
  AaSettings aa;
  unsigned seed = 1;
  bool serial = false;  // caustics after the Vulkan passes instead of beside them
  bool progress = false;
};

struct StageTime {
  std::string name;
  double host_seconds = 0.0;    // wall time on the host clock
  double device_seconds = 0.0;  // the devices' own time (OpenCL events, Vulkan timestamps)
};

struct RenderResult {
  std::array<Image, RG_NUM_TERMS> terms;  // emitted, direct, caustic, indirect (provisional)
  Image total;
  std::vector<StageTime> stages;
  std::size_t gather_points = 0, light_samples = 0, aa_pixels = 0;
  std::vector<std::uint8_t> aa_mask;  // the pixels selective AA gave extra samples
  double overlap_seconds = 0.0;       // wall time from the caustics' start to both finishing
  std::size_t global_photons = 0, caustic_photons = 0, indirect_photons = 0;
  double seconds = 0.0;  // wall time of the whole render
};

RenderResult render(vk::Context& vk, const ClContext& cl, const Scene& scene,
                    const RenderOptions& options);

// Writes total.{exr,png}, one EXR per term (the indirect one as
// indirect_provisional.exr) and render.json with the settings and stage times.
void write_render(const std::string& dir, const Scene& scene, const RenderResult& r,
                  const RenderOptions& options, const std::string& command, float exposure);

}  // namespace rg
