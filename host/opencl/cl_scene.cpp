// Scene upload to the OpenCL device.
#include "host/opencl/cl_scene.h"

namespace rg {

ClScene::ClScene(const ClContext& cl, const Scene& scene) : arrays(build_scene_arrays(scene)) {
  tris = cl.upload(arrays.tris);
  nodes = cl.upload(arrays.bvh.nodes);
  prim_index = cl.upload(arrays.bvh.prim_index);
  scene_to_bvh = cl.upload(arrays.scene_to_bvh);
  tri_material = cl.upload(arrays.tri_material);
  tri_light_pdf = cl.upload(arrays.tri_light_pdf);
  materials = cl.upload(scene.materials);
  lights = cl.upload(arrays.lights);
}

}  // namespace rg
