// Light point sampling for the shadow-map direct term.
#include "host/stages/direct/light_samples.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <glm/glm.hpp>
#include <random>

#include "host/base/error.h"

namespace rg {
namespace {

double radical_inverse(unsigned i, unsigned base) {
  double inv = 1.0 / base, f = inv, r = 0.0;
  for (; i > 0; i /= base, f *= inv) r += f * (i % base);
  return r;
}

glm::vec3 vec(const float* v) {
  return {v[0], v[1], v[2]};
}

// How far off its light a sample sits, for a point whose largest coordinate is `extent`.
float sample_offset(float ray_epsilon, float extent) {
  return ray_epsilon + 4e-6f * extent;
}

}  // namespace

std::vector<RgLightSample> light_samples(const Scene& scene, const SceneArrays& a, unsigned count,
                                         unsigned seed) {
  if (count == 0) throw Error("--light-samples must be at least 1");
  if (a.lights.empty()) return {};
  // Per-render random offsets: one for the stratified light choice (Cranley-Patterson
  // rotation of j / count) and two for the Halton points on each triangle.
  std::mt19937_64 rng(0x9e3779b97f4a7c15ull ^ seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const double pick_shift = u01(rng), sx = u01(rng), sy = u01(rng);
  // The exact pick probabilities the thresholds define (see RgLight).
  std::vector<double> cdf(a.lights.size());
  for (std::size_t i = 0; i < a.lights.size(); ++i)
    cdf[i] = (static_cast<double>(a.lights[i].threshold) + 1.0) / 4294967296.0;
  // Each sample's light (stratified: u increasing in j walks the cdf once).
  std::vector<std::size_t> light_of(count);
  for (std::size_t j = 0, l = 0; j < count; ++j) {
    const double u = (static_cast<double>(j) + pick_shift) / count;
    while (l + 1 < a.lights.size() && u > cdf[l]) ++l;
    light_of[j] = l;
  }
  // The samples of even and of odd index are the halves the direct term's noise is
  // measured by (direct_light.comp), so each must be a well-spread set of its own: on
  // each light, the even ones take the first run of its Halton points and the odd ones
  // the run after (either run of a Halton sequence is about as well spread as the
  // other), not alternate points, which base 2 would split into the triangle's halves.
  std::vector<std::array<unsigned, 2>> next(a.lights.size(), {0, 0});
  for (unsigned j = 0; j < count; j += 2) ++next[light_of[j]][1];  // the odd run's start
  std::vector<RgLightSample> out;
  out.reserve(count);
  for (unsigned j = 0; j < count; ++j) {
    const std::size_t li = light_of[j];
    const RgLight& l = a.lights[li];
    const double p = cdf[li] - (li == 0 ? 0.0 : cdf[li - 1]);
    const RgTriangle& t = a.tris[l.triangle];
    const unsigned k = next[li][j % 2]++;
    double h1 = radical_inverse(k + 1, 2) + sx, h2 = radical_inverse(k + 1, 3) + sy;
    h1 -= std::floor(h1);
    h2 -= std::floor(h2);
    // Uniform over the triangle (the square-root warp, as cl/sampling.h).
    const double su = std::sqrt(h1);
    const float b0 = static_cast<float>(1.0 - su), b1 = static_cast<float>(h2 * su);
    const glm::vec3 v0 = vec(t.v0), v1 = vec(t.v1), v2 = vec(t.v2);
    const glm::vec3 n = glm::normalize(glm::cross(v1 - v0, v2 - v0));
    // Just off the light's surface, as the path tracer's shadow rays start: rounded to
    // float far from the origin, the point would sit a few ulps on either side of its
    // own triangle's plane, and the shadow test would see the light occlude itself.
    const glm::vec3 on = b0 * v0 + b1 * v1 + (1.0f - b0 - b1) * v2;
    const float eps =
        sample_offset(a.ray_epsilon, std::max({std::fabs(on.x), std::fabs(on.y), std::fabs(on.z)}));
    const glm::vec3 y = on + n * eps;
    const RgMaterial& m = scene.materials[a.tri_material[l.triangle]];
    // Radiance over the sample's area pdf (p / area) and the sample count.
    const double scale = l.area / (p * count);
    RgLightSample s{};
    for (int c = 0; c < 3; ++c) {
      s.pos[c] = y[c];
      s.normal[c] = n[c];
      s.power[c] = static_cast<float>(m.emission[c] * scale);
    }
    out.push_back(s);
  }
  return out;
}

std::vector<DirectEmitter> direct_emitters(const Scene& scene, const SceneArrays& a,
                                           std::size_t max_count) {
  if (a.lights.size() > max_count) return {};
  std::vector<DirectEmitter> out;
  out.reserve(a.lights.size());
  for (const RgLight& l : a.lights) {
    const RgTriangle& t = a.tris[l.triangle];
    const RgMaterial& m = scene.materials[a.tri_material[l.triangle]];
    DirectEmitter e{};
    float extent = 0.0f;
    for (int c = 0; c < 3; ++c) {
      e.v0[c] = t.v0[c];
      e.v1[c] = t.v1[c];
      e.v2[c] = t.v2[c];
      e.radiance[c] = m.emission[c];
      extent = std::max({extent, std::fabs(t.v0[c]), std::fabs(t.v1[c]), std::fabs(t.v2[c])});
    }
    // The largest offset light_samples gives a point on this triangle.
    e.v0[3] = sample_offset(a.ray_epsilon, extent);
    out.push_back(e);
  }
  return out;
}

}  // namespace rg
