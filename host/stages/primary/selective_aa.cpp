// Discontinuity detection on the G-buffer and the camera sample list.
#include "host/stages/primary/selective_aa.h"

#include <cmath>
#include <cstdint>
#include <glm/glm.hpp>
#include <utility>

#include "host/stages/primary/r2_sequence.h"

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

namespace {

// SplitMix64's finaliser: a well-mixed 64-bit hash.
std::uint64_t mix(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

// Two uniform numbers in [0, 1) for the key.
std::pair<double, double> uniform_pair(std::uint64_t key) {
  const std::uint64_t h = mix(key), g = mix(h ^ 0x9e3779b97f4a7c15ull);
  return {static_cast<double>(h >> 11) * 0x1.0p-53, static_cast<double>(g >> 11) * 0x1.0p-53};
}

// A pixel's n samples: two halves, each an R2 run from its own start.
void append_halves(std::vector<float>& out, unsigned n, std::uint64_t key) {
  for (unsigned half = 0; half < 2; ++half) {
    const auto [s1, s2] = uniform_pair(mix(key) + half);
    append_r2_run(out, s1, s2, half == 0 ? (n + 1) / 2 : n / 2);
  }
}

}  // namespace

std::vector<float> pass_jitter(unsigned passes, unsigned seed) {
  std::vector<float> j;
  if (passes == 1)
    append_r2_run(j, 0.5, 0.5, 1);
  else
    append_halves(j, passes, 0x5851f42d4c957f2dull ^ seed);
  return j;
}

std::vector<RgCameraSample> camera_samples(const std::vector<float>& jitter, unsigned extra,
                                           const std::vector<std::uint8_t>& mask, int w, int h,
                                           unsigned seed, std::size_t& gbuffer_samples) {
  const std::size_t pixels = static_cast<std::size_t>(w) * h;
  const unsigned passes = static_cast<unsigned>(jitter.size() / 2);
  auto more = [&](std::size_t p) { return extra > 0 && mask[p] != 0; };
  std::vector<RgCameraSample> out;
  out.reserve(pixels * passes);
  for (unsigned s = 0; s < passes; ++s)
    for (std::size_t p = 0; p < pixels; ++p)
      if (!more(p))
        out.push_back({static_cast<rg_i32>(p), jitter[2 * s], jitter[2 * s + 1],
                       1.0f / static_cast<float>(passes)});
  gbuffer_samples = out.size();
  const unsigned n = passes + extra;
  const float wt = 1.0f / static_cast<float>(n);
  std::vector<float> j;
  for (std::size_t p = 0; p < pixels; ++p) {
    if (!more(p)) continue;
    j.clear();
    append_halves(j, n, mix(0x243f6a8885a308d3ull ^ seed) + p);
    for (unsigned k = 0; k < n; ++k)
      out.push_back({static_cast<rg_i32>(p), j[2 * k], j[2 * k + 1], wt});
  }
  return out;
}

}  // namespace rg
