// Gather points (cl/gather_points.cl): from the G-buffer's texels, following the
// specular chains of mirror and glass pixels, plus the emitted term met on the way.
#pragma once

#include <vector>

#include "cl/shared_types.h"
#include "cl_context.h"
#include "cl_scene.h"
#include "image.h"
#include "scene.h"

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

// `texels` holds spp G-buffer passes one after another (texel = sample * w * h +
// pixel); `jitter` the sub-pixel offset of each pass (2 floats a pass, in [0, 1)).
GatherSet make_gather_points(const ClContext& cl, const ClScene& cs, const Scene& scene,
                             const std::vector<RgPrimaryHit>& texels,
                             const std::vector<float>& jitter, int width, int height,
                             const GatherSettings& settings);

// The sub-pixel offsets of spp passes: a rotated R2 sequence (well spread for any
// count), rotated by `seed`.
std::vector<float> pixel_jitter(unsigned spp, unsigned seed);

}  // namespace rg
