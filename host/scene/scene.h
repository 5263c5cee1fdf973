// A scene as every stage sees it: triangles with a material each, the emissive
// triangles, the camera and the render settings. Loaded from a scene JSON that names
// mesh files (OBJ/MTL, PLY, glTF) placed by transforms (host/scene/scene_loader.cpp), a
// glTF file, a Mitsuba 3 XML scene (host/scene/mitsuba_scene.cpp), or the embedded
// Cornell box.
#pragma once

#include <cstdint>
#include <glm/glm.hpp>
#include <string>
#include <vector>

#include "cl/shared_types.h"
#include "host/scene/load_log.h"
#include "host/scene/scene_files.h"

namespace rg {

struct CameraDesc {
  glm::vec3 eye{0.0f};
  glm::vec3 look_at{0.0f, 0.0f, 1.0f};
  glm::vec3 up{0.0f, 1.0f, 0.0f};
  float fov_y_deg = 45.0f;
};

struct RenderSettings {
  int width = 256;
  int height = 256;
  unsigned spp = 64;         // samples per pixel for the reference path tracer
  unsigned max_depth = 256;  // bounce cap; Russian roulette ends paths long before
  unsigned seed = 1;
};

struct Scene {
  std::string name;    // e.g. "cornell-box"
  std::string source;  // the scene JSON's path, or "<embedded>/..." for the default
  std::vector<RgTriangle> triangles;
  std::vector<int> tri_material;  // index into materials, per triangle
  std::vector<int> tri_object;    // index into object_names, per triangle
  std::vector<std::string> object_names;
  std::vector<RgMaterial> materials;
  std::vector<std::string> material_names;
  std::vector<std::string> warnings;  // printed once by the front end
  CameraDesc camera;
  RenderSettings settings;

  glm::vec3 bounds_min() const;
  glm::vec3 bounds_max() const;
  std::size_t num_emissive_triangles() const;
  // Per triangle, 1 where its material emits: the triangles that win depth ties
  // (RgTriangle's w components on the devices).
  std::vector<std::uint8_t> emitter_flags() const;
  // RGB per triangle: the Lambertian albedo of a diffuse triangle, 0 for mirror and
  // glass (what the final gather's hits reflect).
  std::vector<float> diffuse_albedo() const;
};

// `path` is a scene JSON, a folder holding scene.json, a glTF file (.gltf, .glb) or a
// Mitsuba 3 scene (.xml); the format follows the extension (anything else is JSON).
Scene load_scene(const std::string& path, const LoadOptions& options = {});
// The Cornell box compiled into the binary.
Scene load_default_scene();
// A scene from files read through `files` (what both of the above use; tests use it
// directly with files in memory).
Scene load_scene_from(const SceneFiles& files, const std::string& path,
                      const LoadOptions& options = {});

RgCamera make_camera(const CameraDesc& c, int width, int height);

}  // namespace rg
