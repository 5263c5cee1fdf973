// Gather points (cl/gather_points.cl): from the G-buffer's texels, following the
// specular chains of mirror and glass pixels, plus the emitted term met on the way.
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
};

struct GatherSet {
  std::vector<RgGatherPoint> points;  // by texel, then along each texel's chain
  Image emitted;                      // the emitted term, per pixel (mean over samples)
  double count_seconds = 0.0, write_seconds = 0.0;  // device time of the two launches
};

// texels[i] is the first surface camera sample samples[i] sees (from the G-buffer or
// from primary_hits); a pixel's samples' weights sum to 1.
GatherSet make_gather_points(const ClContext& cl, const ClScene& cs, const Scene& scene,
                             const std::vector<RgPrimaryHit>& texels,
                             const std::vector<RgCameraSample>& samples, int width, int height,
                             const GatherSettings& settings);

// The first surface of each camera sample by ray tracing in OpenCL: what a G-buffer
// texel holds, for samples no G-buffer pass rendered (selective anti-aliasing).
std::vector<RgPrimaryHit> primary_hits(const ClContext& cl, const ClScene& cs, const Scene& scene,
                                       const std::vector<RgCameraSample>& samples, int width,
                                       int height, double* seconds = nullptr);

// The sub-pixel offsets of spp passes: a rotated R2 sequence (well spread for any
// count), rotated by `seed`.
std::vector<float> pixel_jitter(unsigned spp, unsigned seed);

}  // namespace rg
