// The BVH-ordered arrays and the light list with its power cdf.
#include "host/scene/scene_arrays.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <glm/glm.hpp>
#include <numbers>

#include "host/base/error.h"

namespace rg {

SceneArrays build_scene_arrays(const Scene& scene) {
  SceneArrays a;
  a.bvh = build_bvh(scene.triangles);
  a.tris = a.bvh.reorder(scene.triangles);
  a.tri_material = a.bvh.reorder(scene.tri_material);
  a.scene_to_bvh.resize(a.bvh.prim_index.size());
  for (std::size_t i = 0; i < a.scene_to_bvh.size(); ++i)
    a.scene_to_bvh[a.bvh.prim_index[i]] = static_cast<int>(i);
  const std::vector<std::uint8_t> emits = a.bvh.reorder(scene.emitter_flags());
  for (std::size_t i = 0; i < a.tris.size(); ++i)
    if (emits[i]) a.tris[i].v0[3] = a.tris[i].v1[3] = a.tris[i].v2[3] = 1.0f;
  a.tri_light_pdf.assign(a.tris.size(), 0.0f);
  double total = 0.0;
  for (std::size_t i = 0; i < a.tris.size(); ++i) {
    const RgMaterial& m = scene.materials[a.tri_material[i]];
    const float le = (m.emission[0] + m.emission[1] + m.emission[2]) / 3.0f;
    if (le <= 0.0f) continue;
    const RgTriangle& t = a.tris[i];
    glm::vec3 v0(t.v0[0], t.v0[1], t.v0[2]), v1(t.v1[0], t.v1[1], t.v1[2]),
        v2(t.v2[0], t.v2[1], t.v2[2]);
    const float area = 0.5f * glm::length(glm::cross(v1 - v0, v2 - v0));
    if (!(area > 0.0f)) continue;
    RgLight l{};
    l.triangle = static_cast<int>(i);
    l.area = area;
    l.power = area * std::numbers::pi_v<float> * le;
    total += l.power;
    a.lights.push_back(l);
  }
  if (a.lights.empty() || !(total > 0.0) || !std::isfinite(total))
    throw Error(scene.source + ": scene has no emitter with positive area and finite power");
  // Integer thresholds (see RgLight); the pdf is derived from them, not from the
  // powers, so it is exactly the probability with which the kernel picks the light.
  // A light too weak to get any share is dropped: NEE can never pick it, and with a
  // pdf of 0 the cosine-sampled paths that hit it keep their full weight.
  double run = 0.0;
  std::uint64_t prev = 0;  // threshold of the previous light + 1
  std::vector<RgLight> kept;
  for (std::size_t i = 0; i < a.lights.size(); ++i) {
    RgLight l = a.lights[i];
    run += l.power;
    const std::uint64_t full = std::uint64_t(1) << 32;
    const std::uint64_t end =
        i + 1 == a.lights.size()
            ? full
            : std::clamp<std::uint64_t>(
                  static_cast<std::uint64_t>(std::llround(run / total * 4294967296.0)), prev, full);
    if (end == prev) continue;
    l.threshold = static_cast<rg_u32>(end - 1);
    a.tri_light_pdf[l.triangle] =
        static_cast<float>(static_cast<double>(end - prev) / 4294967296.0 / l.area);
    kept.push_back(l);
    prev = end;
  }
  a.lights = std::move(kept);
  const glm::vec3 diag = scene.bounds_max() - scene.bounds_min();
  a.ray_epsilon = 1e-5f * glm::length(diag);
  return a;
}

}  // namespace rg
