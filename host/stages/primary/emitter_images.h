// The emitted term of emitters seen directly or by one planar reflection (a mirror, or
// glass's reflected branch), exact in expectation at any emitter size. A pixel's
// emitted value is Le times the part of its area whose camera rays reach the emitter,
// so sampling it at a few points per pixel, as the G-buffer does, loses any light
// smaller than a pixel. Instead each emissive triangle (or its mirror image in a
// reflector's plane, clipped to the reflector) is projected onto the image plane and
// clipped against every pixel it touches; what hides part of a piece is found by rays
// to points spread over it (cl/emitter_images.cl). Longer chains (refraction, two or
// more reflections) stay with the gather points' walk, which skips the paths counted
// here.
#pragma once

#include <cstddef>

#include "host/base/image.h"
#include "host/opencl/cl_context.h"
#include "host/opencl/cl_scene.h"
#include "host/scene/scene.h"

namespace rg {

struct EmitterImageSettings {
  unsigned samples_per_piece = 4;  // visibility rays per (pixel, emitter image) piece
  bool reflections = true;         // images in mirrors and glass (off: chains of depth 0)
};

struct EmitterImages {
  Image emitted;              // per pixel: the mean radiance of these paths
  std::size_t images = 0;     // (emitter, reflector or none) pairs that reach the image
  std::size_t pieces = 0;     // their pieces, one per pixel each covers
  double device_seconds = 0;  // the visibility launches
};

EmitterImages emitter_images(const ClContext& cl, const ClScene& cs, const Scene& scene, int width,
                             int height, unsigned seed, const EmitterImageSettings& settings = {});

}  // namespace rg
