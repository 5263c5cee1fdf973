// The auxiliary images (AOVs) denoisers and compositors take, from each camera sample's
// first surface (the G-buffer and the anti-aliasing samples), averaged over the pixel's
// samples with the weights the colour uses: albedo (the material's colour: Lambertian
// albedo, mirror reflectance or glass transmittance), the geometric normal in world
// space facing the camera (the shading normal: triangles are flat), and the distance
// from the camera. A sample that sees nothing adds 0 to each.
#pragma once

#include <vector>

#include "cl/shared_types.h"
#include "host/base/image.h"
#include "host/scene/scene.h"

namespace rg {

struct Aovs {
  Image albedo, normal, depth;  // depth: the distance in all three channels
};

Aovs first_hit_aovs(const Scene& scene, const std::vector<RgPrimaryHit>& hits,
                    const std::vector<RgCameraSample>& samples, int width, int height);

}  // namespace rg
