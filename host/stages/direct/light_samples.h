// The direct term's point samples of the area lights: S samples, stratified over the
// lights in proportion to their power and, within each light, a rotated Halton set,
// so the estimate's error shows as soft banding in the penumbrae, never as speckle.
#pragma once

#include <vector>

#include "cl/shared_types.h"
#include "host/opencl/cl_scene.h"
#include "host/scene/scene.h"

namespace rg {

// `count` samples for `seed` (a different seed rotates the whole set). Their powers sum
// to an unbiased estimate of each light's power, whatever the count.
std::vector<RgLightSample> light_samples(const Scene& scene, const SceneArrays& arrays,
                                         unsigned count, unsigned seed);

}  // namespace rg
