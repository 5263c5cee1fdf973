// A mesh as one file gives it, in the file's own coordinates: triangles with a
// material and an object each. Every format's reader returns one (obj_mesh.h,
// ply_mesh.h, gltf_mesh.h) and add_mesh puts it into the scene through its shape's
// transform, so that the checks on what reaches the stages live in one place.
#pragma once

#include <glm/glm.hpp>
#include <optional>
#include <string>
#include <vector>

#include "cl/shared_types.h"
#include "host/scene/load_log.h"
#include "host/scene/scene.h"

namespace rg {

struct Mesh {
  std::vector<glm::vec3> vertices;  // 3 per triangle, in the winding of the file
  std::vector<int> tri_material;    // into materials; -1 where the file gives none
  std::vector<int> tri_object;      // into object_names
  std::vector<std::string> object_names;
  std::vector<RgMaterial> materials;
  std::vector<std::string> material_names;
  // Material libraries the file names but that could not be read: named in the error
  // when the scene ends up with no emitter.
  std::vector<std::string> unread_libraries;
  std::size_t triangle_count() const { return tri_object.size(); }
};

struct NamedMaterial {
  RgMaterial material{};
  std::string name;
};

// The Lambertian default (albedo 0.8, as other renderers use) for faces no file or
// shape gives a material.
NamedMaterial default_material();

// Appends `mesh` to `scene`, each vertex through `to_world` (affine). With `override`
// every triangle takes that material, else its own, and one the file left without a
// material the default (with a warning). Zero-area triangles are skipped with one
// warning; a vertex or an area that overflows a float is an error. `where` names the
// shape ("scene.json: shapes[2] (walls.ply)").
void add_mesh(Scene& scene, const Mesh& mesh, const glm::mat4& to_world,
              const std::optional<NamedMaterial>& override, const std::string& where,
              const LoadLog& log);

// The checks every format's materials pass: colours in [0, 1] (more would create
// energy), emission finite and not negative, glass IOR above 1. Throws
// rg::Error(where + ": ...").
void check_material(const RgMaterial& m, const std::string& where);

}  // namespace rg
