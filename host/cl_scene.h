// The scene on the OpenCL device: triangles and per-triangle data in BVH order, the
// BVH nodes, materials and the light list with its power cdf. Built once, read by
// every OpenCL stage.
#pragma once

#include <vector>

#include "bvh.h"
#include "cl_context.h"
#include "scene.h"

namespace rg {

// Host-side arrays in the layouts the kernels read (kept for tests and later stages).
struct SceneArrays {
  Bvh bvh;
  std::vector<RgTriangle> tris;      // BVH order
  std::vector<int> tri_material;     // BVH order
  std::vector<float> tri_light_pdf;  // BVH order: light-sampling pdf per unit area, or 0
  std::vector<RgLight> lights;       // .triangle in BVH order
  float ray_epsilon = 0.0f;          // scaled to the scene, so precision follows its size
};

SceneArrays build_scene_arrays(const Scene& scene);

struct ClScene {
  ClScene(const ClContext& cl, const Scene& scene);

  SceneArrays arrays;
  ClMem tris, nodes, prim_index, tri_material, tri_light_pdf, materials, lights;
};

}  // namespace rg
