// The scene on the OpenCL device: the arrays of scene_arrays.h and the materials,
// uploaded once and read by every OpenCL stage.
#pragma once

#include <vector>

#include "host/opencl/cl_context.h"
#include "host/scene/scene.h"
#include "host/scene/scene_arrays.h"

namespace rg {

struct ClScene {
  ClScene(const ClContext& cl, const Scene& scene);

  SceneArrays arrays;
  ClMem tris, nodes, prim_index, scene_to_bvh, tri_material, tri_light_pdf, materials, lights;
};

}  // namespace rg
