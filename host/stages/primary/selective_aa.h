// Selective anti-aliasing: the pixels whose G-buffer neighbourhood shows a
// discontinuity (another object or material, a normal turned away, a neighbour off this
// pixel's plane, the sky) or that see a mirror or glass surface (whose reflected image
// has edges the G-buffer cannot show) get K extra camera samples; the rest keep the
// G-buffer's. The flagged pixels' samples, all of them, are traced as OpenCL primary rays.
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

// Where a pixel's camera samples lie. Each pixel's samples are two halves, the first
// ceil(n/2) and the rest in the pixel's order, each a run of the R2 sequence from a start
// of its own, so that the halves are independent estimates of the pixel and the error
// estimate's D^2 is an unbiased estimate of the pixel's variance (render_error.h). One
// run of n would be better spread, but its halves interleave: at 9 samples the even
// ranks all lie in the pixel's upper half and the odd ones in its lower half, and along a
// horizontal edge their difference overstated the error 7-fold (wide-strip). Two runs of
// n/2 from random starts miss an edge's area by about as much as one run of n up to 17
// samples (a straight edge's mean squared miss, over its positions: 0.0085 against
// 0.0079 at 9, 0.0040 against 0.0039 at 17), 3x more at 65.

// The G-buffer passes' sub-pixel offsets, shared by every pixel: one pass at the pixel
// centre (each pixel that gets no AA samples has it as its only sample, and at one
// seeded offset shared by the whole image its error would not average out over the
// pixels: a term's image mean moved by up to 1.6% with the seed at 64x64); more passes
// in two halves from two seeded starts.
std::vector<float> pass_jitter(unsigned passes, unsigned seed);

// The camera samples of a render, first those the G-buffer's texels are (in pass order,
// the masked pixels' left out), then those to trace: `passes` + `extra` samples in each
// masked pixel (when extra > 0), its halves from starts of its own (a hash of `seed` and
// the pixel). Each sample weighs 1 / its pixel's count. `gbuffer_samples` is set to the
// count of the first kind.
std::vector<RgCameraSample> camera_samples(const std::vector<float>& jitter, unsigned extra,
                                           const std::vector<std::uint8_t>& mask, int width,
                                           int height, unsigned seed, std::size_t& gbuffer_samples);

}  // namespace rg
