// Discontinuity detection on the G-buffer and the camera sample list.
#include "host/stages/primary/selective_aa.h"

#include <cmath>
#include <glm/glm.hpp>

namespace rg {
namespace {

struct Texel {
  bool hit = false;
  int material = -1, object = -1;
  bool specular = false;
  glm::vec3 p{0.0f}, n{0.0f};
};

Texel texel_at(const Scene& s, const RgPrimaryHit& h) {
  Texel t;
  if (h.triangle == RG_NO_TRIANGLE) return t;
  const RgTriangle& tr = s.triangles[h.triangle];
  const glm::vec3 v0(tr.v0[0], tr.v0[1], tr.v0[2]),
      e1 = glm::vec3(tr.v1[0], tr.v1[1], tr.v1[2]) - v0,
      e2 = glm::vec3(tr.v2[0], tr.v2[1], tr.v2[2]) - v0;
  t.hit = true;
  t.material = s.tri_material[h.triangle];
  t.object = s.tri_object.empty() ? 0 : s.tri_object[h.triangle];
  t.specular = s.materials[t.material].type != RG_MAT_DIFFUSE;
  t.p = v0 + h.b1 * e1 + h.b2 * e2;
  const glm::vec3 c = glm::cross(e1, e2);
  const float len = glm::length(c);
  t.n = len > 0.0f ? c / len : glm::vec3(0.0f);
  return t;
}

bool continuous(const Texel& a, const Texel& b, const AaSettings& st) {
  if (a.hit != b.hit) return false;
  if (!a.hit) return true;
  if (a.material != b.material || a.object != b.object) return false;
  // Either side of a thin two-faced object: the geometric normals are compared as
  // lines, the plane test below separates the faces.
  if (std::fabs(glm::dot(a.n, b.n)) < st.normal_cos) return false;
  const glm::vec3 d = b.p - a.p;
  const float dist = glm::length(d);
  return std::fabs(glm::dot(d, a.n)) <= st.plane_ratio * dist;
}

}  // namespace

std::vector<std::uint8_t> discontinuity_mask(const Scene& scene,
                                             const std::vector<RgPrimaryHit>& texels, int w, int h,
                                             const AaSettings& st) {
  std::vector<std::uint8_t> mask(static_cast<std::size_t>(w) * h, 0);
  if (st.extra == 0) return mask;
  std::vector<Texel> t(mask.size());
  for (std::size_t i = 0; i < t.size(); ++i) t[i] = texel_at(scene, texels[i]);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * w + x;
      bool flag = t[i].specular;
      // The right and lower neighbours; a discontinuity flags both sides.
      if (x + 1 < w && !continuous(t[i], t[i + 1], st)) {
        flag = true;
        mask[i + 1] = 1;
      }
      if (y + 1 < h && !continuous(t[i], t[i + w], st)) {
        flag = true;
        mask[i + w] = 1;
      }
      if (flag) mask[i] = 1;
    }
  return mask;
}

std::vector<RgCameraSample> camera_samples(const std::vector<float>& jitter,
                                           const std::vector<float>& extra_jitter,
                                           const std::vector<std::uint8_t>& mask, int w, int h) {
  const std::size_t pixels = static_cast<std::size_t>(w) * h;
  const std::size_t passes = jitter.size() / 2, extra = extra_jitter.size() / 2;
  std::vector<RgCameraSample> out;
  out.reserve(pixels * passes);
  for (std::size_t s = 0; s < passes; ++s)
    for (std::size_t p = 0; p < pixels; ++p) {
      const bool more = extra > 0 && mask[p];
      out.push_back({static_cast<rg_i32>(p), jitter[2 * s], jitter[2 * s + 1],
                     1.0f / static_cast<float>(more ? passes + extra : passes)});
    }
  if (extra == 0) return out;
  const float wt = 1.0f / static_cast<float>(passes + extra);
  for (std::size_t p = 0; p < pixels; ++p) {
    if (!mask[p]) continue;
    for (std::size_t k = 0; k < extra; ++k)
      out.push_back({static_cast<rg_i32>(p), extra_jitter[2 * k], extra_jitter[2 * k + 1], wt});
  }
  return out;
}

}  // namespace rg
