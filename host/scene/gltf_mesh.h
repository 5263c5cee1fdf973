// glTF 2.0 (.gltf with its buffers, and .glb) through tinygltf: the meshes of the
// default scene's node hierarchy, in world space, its first perspective camera, and
// its materials mapped onto what we model (gltf_mesh.cpp says how, and warns about
// every approximation).
#pragma once

#include <optional>
#include <string>

#include "host/scene/load_log.h"
#include "host/scene/mesh.h"
#include "host/scene/scene.h"
#include "host/scene/scene_files.h"

namespace rg {

struct GltfCamera {
  CameraDesc camera;
  float aspect = 0.0f;  // width / height, 0 where the file does not say
};

struct GltfContent {
  Mesh mesh;                         // world space: node transforms applied
  std::optional<GltfCamera> camera;  // the first perspective camera a node places
};

// `bytes`: the file, read already; buffers it names are read through `files`,
// relative to it. Throws rg::Error naming the file and the object (mesh, accessor,
// buffer view, material) at fault.
GltfContent read_gltf(const SceneFiles& files, const std::string& path, const std::string& bytes,
                      const LoadLog& log);

}  // namespace rg
