// Scene queries and the camera frame.
#include "host/scene/scene.h"

#include <algorithm>
#include <cmath>

namespace rg {

glm::vec3 Scene::bounds_min() const {
  glm::vec3 lo(INFINITY);
  for (const RgTriangle& t : triangles)
    for (const float* v : {t.v0, t.v1, t.v2}) lo = glm::min(lo, glm::vec3(v[0], v[1], v[2]));
  return lo;
}

glm::vec3 Scene::bounds_max() const {
  glm::vec3 hi(-INFINITY);
  for (const RgTriangle& t : triangles)
    for (const float* v : {t.v0, t.v1, t.v2}) hi = glm::max(hi, glm::vec3(v[0], v[1], v[2]));
  return hi;
}

std::vector<float> Scene::diffuse_albedo() const {
  std::vector<float> albedo(3 * triangles.size(), 0.0f);
  for (std::size_t t = 0; t < triangles.size(); ++t) {
    const RgMaterial& m = materials[tri_material[t]];
    if (m.type == RG_MAT_DIFFUSE)
      for (int c = 0; c < 3; ++c) albedo[3 * t + c] = m.color[c];
  }
  return albedo;
}

std::vector<std::uint8_t> Scene::emitter_flags() const {
  std::vector<std::uint8_t> f(tri_material.size());
  for (std::size_t i = 0; i < f.size(); ++i) {
    const float* e = materials[tri_material[i]].emission;
    f[i] = e[0] > 0.0f || e[1] > 0.0f || e[2] > 0.0f;
  }
  return f;
}

std::size_t Scene::num_emissive_triangles() const {
  const std::vector<std::uint8_t> f = emitter_flags();
  return static_cast<std::size_t>(std::count(f.begin(), f.end(), 1));
}

RgCamera make_camera(const CameraDesc& c, int width, int height) {
  // Right-handed look-at: with +y up and looking down +z, image right is -x.
  glm::vec3 f = glm::normalize(c.look_at - c.eye);
  glm::vec3 r = glm::normalize(glm::cross(f, c.up));
  glm::vec3 u = glm::cross(r, f);
  float th = std::tan(glm::radians(c.fov_y_deg) * 0.5f);
  float aspect = static_cast<float>(width) / static_cast<float>(height);
  r *= th * aspect;
  u *= th;
  RgCamera cam{};
  for (int i = 0; i < 3; ++i) {
    cam.eye[i] = c.eye[i];
    cam.forward[i] = f[i];
    cam.right[i] = r[i];
    cam.up[i] = u[i];
  }
  cam.width = width;
  cam.height = height;
  return cam;
}

}  // namespace rg
