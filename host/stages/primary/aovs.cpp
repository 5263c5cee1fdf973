// Albedo, normal and depth per pixel from the camera samples' first hits.
#include "host/stages/primary/aovs.h"

#include <glm/glm.hpp>

#include "host/base/error.h"

namespace rg {

Aovs first_hit_aovs(const Scene& scene, const std::vector<RgPrimaryHit>& hits,
                    const std::vector<RgCameraSample>& samples, int width, int height) {
  if (hits.size() != samples.size())
    throw Error("internal error: AOVs need one first hit per camera sample");
  Aovs a{Image(width, height), Image(width, height), Image(width, height)};
  const RgCamera cam = make_camera(scene.camera, width, height);
  const glm::vec3 f(cam.forward[0], cam.forward[1], cam.forward[2]);
  const glm::vec3 r(cam.right[0], cam.right[1], cam.right[2]);
  const glm::vec3 u(cam.up[0], cam.up[1], cam.up[2]);
  for (std::size_t i = 0; i < hits.size(); ++i) {
    const RgPrimaryHit& h = hits[i];
    if (h.triangle == RG_NO_TRIANGLE) continue;
    const RgCameraSample& s = samples[i];
    const float px = static_cast<float>(s.pixel % width) + s.jx;
    const float py = static_cast<float>(s.pixel / width) + s.jy;
    const glm::vec3 dir = f + (2.0f * px / static_cast<float>(width) - 1.0f) * r +
                          (1.0f - 2.0f * py / static_cast<float>(height)) * u;
    const RgTriangle& t = scene.triangles[h.triangle];
    const glm::vec3 v0(t.v0[0], t.v0[1], t.v0[2]);
    glm::vec3 n = glm::cross(glm::vec3(t.v1[0], t.v1[1], t.v1[2]) - v0,
                             glm::vec3(t.v2[0], t.v2[1], t.v2[2]) - v0);
    const float len = glm::length(n);
    n = len > 0.0f ? n / len : glm::vec3(0.0f);
    if (glm::dot(n, dir) > 0.0f) n = -n;
    // From the barycentrics: the G-buffer's t is the depth along the view axis, the
    // traced samples' the distance along the ray.
    const glm::vec3 p = v0 + h.b1 * (glm::vec3(t.v1[0], t.v1[1], t.v1[2]) - v0) +
                        h.b2 * (glm::vec3(t.v2[0], t.v2[1], t.v2[2]) - v0);
    const float distance = glm::length(p - glm::vec3(cam.eye[0], cam.eye[1], cam.eye[2]));
    const RgMaterial& m = scene.materials[scene.tri_material[h.triangle]];
    const std::size_t o = 3 * static_cast<std::size_t>(s.pixel);
    for (int c = 0; c < 3; ++c) {
      a.albedo.rgb[o + c] += s.weight * m.color[c];
      a.normal.rgb[o + c] += s.weight * n[c];
      a.depth.rgb[o + c] += s.weight * distance;
    }
  }
  return a;
}

}  // namespace rg
