// The scene in the layouts the OpenCL kernels and the stages read: triangles and
// per-triangle data in BVH order, the BVH nodes, and the light list with its power cdf.
// Built on the host once per render; the device layers upload it as it is.
#pragma once

#include <vector>

#include "cl/shared_types.h"
#include "host/scene/bvh.h"
#include "host/scene/scene.h"

namespace rg {

// Host-side arrays in the layouts the kernels read (kept for tests and later stages).
struct SceneArrays {
  Bvh bvh;
  std::vector<RgTriangle> tris;      // BVH order
  std::vector<int> scene_to_bvh;     // scene order -> BVH order (bvh.prim_index inverted)
  std::vector<int> tri_material;     // BVH order
  std::vector<float> tri_light_pdf;  // BVH order: light-sampling pdf per unit area, or 0
  std::vector<RgLight> lights;       // .triangle in BVH order
  float ray_epsilon = 0.0f;          // scaled to the scene, so precision follows its size
};

SceneArrays build_scene_arrays(const Scene& scene);

}  // namespace rg
