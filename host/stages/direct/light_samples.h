// The direct term's point samples of the area lights: S samples, stratified over the
// lights in proportion to their power and, within each light, a rotated Halton set,
// so the estimate's error shows as soft banding in the penumbrae, never as speckle.
#pragma once

#include <vector>

#include "cl/shared_types.h"
#include "host/opencl/cl_scene.h"
#include "host/scene/scene.h"
#include "host/stages/direct/direct_light.h"

namespace rg {

// `count` samples for `seed` (a different seed rotates the whole set). Their powers sum
// to an unbiased estimate of each light's power, whatever the count.
std::vector<RgLightSample> light_samples(const Scene& scene, const SceneArrays& arrays,
                                         unsigned count, unsigned seed);

// The emissive triangles the samples are drawn on, for the direct term's exact
// unshadowed irradiance; empty where there are more than `max_count`, when the
// per-point sum over them would cost more than the samples it makes exact.
std::vector<DirectEmitter> direct_emitters(const Scene& scene, const SceneArrays& arrays,
                                           std::size_t max_count);

}  // namespace rg
