// The tessellated room of scene_generator.h.
#include "host/scene/scene_generator.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "host/base/error.h"

namespace rg {

void add_uv_sphere(Scene& s, const glm::dvec3& centre, double radius, unsigned triangles,
                   int material, int object) {
  // n rings by 2n segments: 4n^2 - 4n triangles once the poles' slivers are dropped.
  const unsigned n = std::max(
      2u, static_cast<unsigned>(std::lround(0.5 + 0.5 * std::sqrt(1.0 + double(triangles)))));
  auto point = [&](unsigned i, unsigned j) {
    const double theta = std::numbers::pi * i / n, phi = std::numbers::pi * j / n;
    return centre + radius * glm::dvec3(std::sin(theta) * std::cos(phi), std::cos(theta),
                                        std::sin(theta) * std::sin(phi));
  };
  auto add = [&](glm::dvec3 a, glm::dvec3 b, glm::dvec3 c) {
    const glm::dvec3 nrm = glm::cross(b - a, c - a);
    if (glm::length(nrm) <= 1e-12 * radius * radius) return;  // a pole's sliver
    if (glm::dot(nrm, (a + b + c) / 3.0 - centre) < 0.0) std::swap(b, c);
    RgTriangle t{};
    for (int k = 0; k < 3; ++k) {
      t.v0[k] = static_cast<float>(a[k]);
      t.v1[k] = static_cast<float>(b[k]);
      t.v2[k] = static_cast<float>(c[k]);
    }
    s.triangles.push_back(t);
    s.tri_material.push_back(material);
    s.tri_object.push_back(object);
  };
  s.triangles.reserve(s.triangles.size() + 4ull * n * n);
  for (unsigned i = 0; i < n; ++i)
    for (unsigned j = 0; j < 2 * n; ++j) {
      const glm::dvec3 p00 = point(i, j), p10 = point(i + 1, j), p11 = point(i + 1, j + 1),
                       p01 = point(i, j + 1);
      add(p00, p10, p11);
      add(p00, p11, p01);
    }
}

Scene tessellated_room(unsigned sphere_triangles) {
  Scene s = load_default_scene();
  const auto white = std::find(s.material_names.begin(), s.material_names.end(), "white");
  if (white == s.material_names.end()) throw Error("the embedded Cornell box has no 'white'");
  const int mat = static_cast<int>(s.materials.size());
  s.materials.push_back(s.materials[white - s.material_names.begin()]);
  s.material_names.push_back("sphere");
  const int obj = static_cast<int>(s.object_names.size());
  s.object_names.push_back("sphere");

  add_uv_sphere(s, {420.0, 80.0, 130.0}, 75.0, sphere_triangles, mat, obj);
  s.name = "cornell-sphere-" + std::to_string(s.triangles.size());
  s.source = "<generated>/" + s.name;
  return s;
}

}  // namespace rg
