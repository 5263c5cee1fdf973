// A scene as every stage sees it: triangles with a material each, the emissive
// triangles, the camera and the render settings. Loaded from a scene JSON that names
// an OBJ/MTL pair (host/scene/scene_loader.cpp), or from the embedded Cornell box.
#pragma once

#include <glm/glm.hpp>
#include <string>
#include <vector>

#include "cl/shared_types.h"
#include "host/scene/load_log.h"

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
  // RGB per triangle: the Lambertian albedo of a diffuse triangle, 0 for mirror and
  // glass (what the final gather's hits reflect).
  std::vector<float> diffuse_albedo() const;
};

// `path` is a scene JSON, or a folder holding scene.json.
Scene load_scene(const std::string& path, const LoadOptions& options = {});
// The Cornell box compiled into the binary.
Scene load_default_scene();
// A scene from in-memory texts (what both of the above use; tests use it directly).
// `dir` resolves the OBJ path when the JSON names one; `read` reads any file it names.
struct SceneFiles {
  virtual ~SceneFiles() = default;
  virtual std::string read(const std::string& path) const = 0;  // throws rg::Error
  virtual std::string join(const std::string& dir, const std::string& name) const = 0;
};
Scene load_scene_from(const SceneFiles& files, const std::string& json_path,
                      const LoadOptions& options = {});

RgCamera make_camera(const CameraDesc& c, int width, int height);

}  // namespace rg
