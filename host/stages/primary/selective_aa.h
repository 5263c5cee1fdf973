// Selective anti-aliasing: the pixels whose G-buffer neighbourhood shows a
// discontinuity (another object or material, a normal turned away, a neighbour off this
// pixel's plane, the sky) or that see a mirror or glass surface (whose reflected image
// has edges the G-buffer cannot show) get K extra camera samples; the rest keep the
// G-buffer's. The extra samples' first hits come from OpenCL primary rays.
#pragma once

#include <cstdint>
#include <vector>

#include "cl/shared_types.h"
#include "host/scene/scene.h"

namespace rg {

struct AaSettings {
  unsigned extra = 8;        // K: extra samples per flagged pixel (0: off)
  float normal_cos = 0.9f;   // neighbours' normals within ~25 degrees are continuous
  float plane_ratio = 0.1f;  // a neighbour this far off the pixel's plane (per unit of
                             // their distance) is across an edge
};

// 1 for every pixel that needs more samples, from one G-buffer pass (row-major).
std::vector<std::uint8_t> discontinuity_mask(const Scene& scene,
                                             const std::vector<RgPrimaryHit>& texels, int width,
                                             int height, const AaSettings& settings);

// The camera samples of a render: `passes` G-buffer passes at `jitter` (2 floats a
// pass) for every pixel, in pass order, then `extra` more in every masked pixel, at the
// same sequence's next positions; each sample weighs 1 / its pixel's count.
std::vector<RgCameraSample> camera_samples(const std::vector<float>& jitter,
                                           const std::vector<float>& extra_jitter,
                                           const std::vector<std::uint8_t>& mask, int width,
                                           int height);

}  // namespace rg
