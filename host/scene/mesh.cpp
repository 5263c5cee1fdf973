// Meshes into the scene: the shape's transform, the material override, and the checks
// on every triangle.
#include "host/scene/mesh.h"

#include <cmath>

#include "host/base/error.h"

namespace rg {

NamedMaterial default_material() {
  NamedMaterial d;
  d.material.type = RG_MAT_DIFFUSE;
  for (float& c : d.material.color) c = 0.8f;
  d.material.ior = 1.0f;
  d.name = "default";
  return d;
}

void check_material(const RgMaterial& m, const std::string& where) {
  for (int c = 0; c < 3; ++c) {
    if (!std::isfinite(m.color[c]) || m.color[c] < 0.0f)
      throw Error(where + ": colour must be finite and not negative");
    if (m.color[c] > 1.0f)
      throw Error(where + ": colour above 1 reflects more light than it receives");
    if (!std::isfinite(m.emission[c]) || m.emission[c] < 0.0f)
      throw Error(where + ": emission must be finite and not negative");
  }
  if (m.type == RG_MAT_GLASS && !(std::isfinite(m.ior) && m.ior > 1.0f))
    throw Error(where + ": glass needs an index of refraction above 1");
}

void add_mesh(Scene& scene, const Mesh& mesh, const glm::mat4& to_world,
              const std::optional<NamedMaterial>& override, const std::string& where,
              const LoadLog& log) {
  const int object_base = static_cast<int>(scene.object_names.size());
  scene.object_names.insert(scene.object_names.end(), mesh.object_names.begin(),
                            mesh.object_names.end());
  // Materials enter the scene when a triangle first uses them.
  std::vector<int> remap(mesh.materials.size(), -1);
  int override_id = -1, default_id = -1;
  auto add = [&](const NamedMaterial& m) {
    scene.materials.push_back(m.material);
    scene.material_names.push_back(m.name);
    return static_cast<int>(scene.materials.size()) - 1;
  };
  std::size_t degenerate = 0, unassigned = 0;
  for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
    glm::vec3 v[3];
    for (int k = 0; k < 3; ++k) {
      const glm::vec4 p = to_world * glm::vec4(mesh.vertices[3 * t + k], 1.0f);
      v[k] = glm::vec3(p);
      if (!std::isfinite(v[k].x) || !std::isfinite(v[k].y) || !std::isfinite(v[k].z))
        throw Error(where + ": a vertex overflows a float after the shape's transform");
    }
    const float area2 = glm::length(glm::cross(v[1] - v[0], v[2] - v[0]));
    if (area2 == 0.0f) {
      ++degenerate;  // zero area: no ray can hit it and no light leaves it
      continue;
    }
    if (!std::isfinite(area2))
      throw Error(where + ": object '" + mesh.object_names[mesh.tri_object[t]] +
                  "': a triangle's area overflows a float (coordinates too large)");
    int material;
    const int own = mesh.tri_material[t];
    if (override) {
      if (override_id < 0) override_id = add(*override);
      material = override_id;
    } else if (own < 0) {
      if (default_id < 0) default_id = add(default_material());
      material = default_id;
      ++unassigned;
    } else {
      if (remap[own] < 0) remap[own] = add({mesh.materials[own], mesh.material_names[own]});
      material = remap[own];
    }
    RgTriangle tri{};
    for (int c = 0; c < 3; ++c) {
      tri.v0[c] = v[0][c];
      tri.v1[c] = v[1][c];
      tri.v2[c] = v[2][c];
    }
    scene.triangles.push_back(tri);
    scene.tri_material.push_back(material);
    scene.tri_object.push_back(object_base + mesh.tri_object[t]);
  }
  if (unassigned)
    log.warn(where + ": " + std::to_string(unassigned) +
             " triangle(s) without a material get the default (Lambert, albedo 0.8)");
  if (degenerate)
    log.warn(where + ": " + std::to_string(degenerate) + " zero-area triangle(s) skipped");
}

}  // namespace rg
