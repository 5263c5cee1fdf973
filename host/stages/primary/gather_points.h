// Gather points (cl/gather_points.cl): from the G-buffer's texels, following the
// specular chains of mirror and glass pixels; and the emission those chains meet
// beyond what the emitters' images count (emitter_images.h), at many sub-pixel samples.
#pragma once

#include <vector>

#include "cl/shared_types.h"
#include "host/base/image.h"
#include "host/opencl/cl_context.h"
#include "host/opencl/cl_scene.h"
#include "host/scene/scene.h"

namespace rg {

struct GatherSettings {
  unsigned max_depth = 16;   // specular bounces along a chain
  float min_weight = 1e-3f;  // branches carrying less than this (of one sample) are cut
  // Sub-pixel samples per pixel of the emission seen along specular chains (through
  // glass, or after two or more reflections), in every pixel where a camera sample
  // sees a mirror or glass first.
  unsigned emission_samples = 64;
  // Half of those aimed, where a light's image through a chain is under a quarter of
  // the pixel, at that image (cl/gather_points.cl); off, all are uniform over the pixel:
  // an estimate of the same mean, noisier for small lights (tests compare both).
  bool aim_emission = true;

  bool operator==(const GatherSettings&) const = default;
};

struct GatherSet {
  std::vector<RgGatherPoint> points;                // by texel, then along each texel's chain
  std::vector<rg_u32> first_point;                  // per camera sample (texel), its first point
  double count_seconds = 0.0, write_seconds = 0.0;  // device time of the two launches
};

struct ChainEmission {
  Image emitted;                      // per pixel: the mean over its sub-pixel samples
  Image noise;                        // per pixel: its halves' half difference (render_error.h)
  std::vector<std::uint8_t> sampled;  // per pixel: 1 where it has its chains' estimate
  std::size_t pixels = 0;             // pixels sampled
  std::size_t reused = 0;             // of those, taken from `known` (chain_emission)
  double device_seconds = 0.0;
};

// texels[i] is the first surface camera sample samples[i] sees (from the G-buffer or
// from primary_hits); a pixel's samples' weights sum to 1.
GatherSet make_gather_points(const ClContext& cl, const ClScene& cs, const Scene& scene,
                             const std::vector<RgPrimaryHit>& texels,
                             const std::vector<RgCameraSample>& samples, int width, int height,
                             const GatherSettings& settings);

// The emitted term along specular chains beyond what the emitters' images count
// (emitter_images.h): `settings.emission_samples` sub-pixel chains in each pixel that a
// mirror or glass face's exact image touches (image_plane.h: a face narrower than a
// pixel, a pane's side, is met by no camera sample of its own) or where one of
// `samples` (with its first surface in `texels`) sees one; half of them aimed at small
// images of lights and at faces that cover little of the pixel (cl/gather_points.cl).
// Chains are walked as make_gather_points walks them, writing no points.
ChainEmission chain_emission(const ClContext& cl, const ClScene& cs, const Scene& scene,
                             const std::vector<RgPrimaryHit>& texels,
                             const std::vector<RgCameraSample>& samples, int width, int height,
                             const GatherSettings& settings, unsigned seed,
                             const ChainEmission* known = nullptr);

// The first surface of each camera sample by ray tracing in OpenCL: what a G-buffer
// texel holds, for samples no G-buffer pass rendered (selective anti-aliasing).
std::vector<RgPrimaryHit> primary_hits(const ClContext& cl, const ClScene& cs, const Scene& scene,
                                       const std::vector<RgCameraSample>& samples, int width,
                                       int height, double* seconds = nullptr);

// The sub-pixel offsets of the chains' spp emission samples: an R2 sequence (well spread
// for any count), rotated by `seed`.
std::vector<float> pixel_jitter(unsigned spp, unsigned seed);

}  // namespace rg
