// Lattice layout, the density launch over all samples, and interpolation.
#include "host/stages/photons/irradiance_lattice.h"

#include <algorithm>
#include <cmath>

#include "host/base/error.h"

namespace rg {
namespace {

glm::vec3 vec(const float* v) {
  return {v[0], v[1], v[2]};
}

std::size_t lattice_size(std::size_t n) {
  return (n + 1) * (n + 2) / 2;
}
// Row i (along v1) holds n + 1 - i samples.
std::size_t lattice_index(std::size_t n, std::size_t i, std::size_t j) {
  return i * (n + 1) - i * (i - 1) / 2 + j;
}

}  // namespace

double diffuse_area(const Scene& scene) {
  double a = 0.0;
  for (std::size_t t = 0; t < scene.triangles.size(); ++t) {
    if (scene.materials[scene.tri_material[t]].type != RG_MAT_DIFFUSE) continue;
    const RgTriangle& tr = scene.triangles[t];
    a += 0.5 * glm::length(glm::cross(vec(tr.v1) - vec(tr.v0), vec(tr.v2) - vec(tr.v0)));
  }
  return a;
}

std::vector<RgTriangle> diffuse_triangles(const Scene& scene) {
  std::vector<RgTriangle> out;
  for (std::size_t t = 0; t < scene.triangles.size(); ++t)
    if (scene.materials[scene.tri_material[t]].type == RG_MAT_DIFFUSE)
      out.push_back(scene.triangles[t]);
  return out;
}

IrradianceLattice precompute_irradiance(const Scene& scene, const PhotonDensity& global_map,
                                        std::size_t photon_count, const DensitySettings& density,
                                        const LatticeSettings& settings,
                                        const std::vector<std::uint8_t>& back_lit) {
  IrradianceLattice L;
  const double area = diffuse_area(scene);
  L.spacing = settings.spacing > 0.0f
                  ? settings.spacing
                  : static_cast<float>(std::sqrt(2.0 * area /
                                                 std::max(1.0, static_cast<double>(photon_count) /
                                                                   settings.photons_per_sample)));
  if (!(L.spacing > 0.0f) || !std::isfinite(L.spacing))
    throw Error("irradiance sample spacing must be positive");
  const std::size_t nt = scene.triangles.size();
  L.tri_first.assign(nt, 0);
  L.tri_level.assign(nt, 0);
  L.tri_back_first.assign(nt, IrradianceLattice::kNoBack);
  if (!back_lit.empty() && back_lit.size() != nt)
    throw Error("internal error: back_lit is not one per triangle");
  // The levels and the total first, so that a lattice too large is refused before
  // anything is allocated for it.
  std::uint64_t total = 0;
  for (std::size_t t = 0; t < nt; ++t) {
    if (scene.materials[scene.tri_material[t]].type != RG_MAT_DIFFUSE) continue;
    const RgTriangle& tr = scene.triangles[t];
    const glm::vec3 v0 = vec(tr.v0), e1 = vec(tr.v1) - v0, e2 = vec(tr.v2) - v0;
    const float longest = std::max({glm::length(e1), glm::length(e2), glm::length(e2 - e1)});
    const std::size_t n = std::clamp<std::size_t>(
        static_cast<std::size_t>(std::ceil(longest / L.spacing)), 1, settings.max_level);
    L.tri_level[t] = static_cast<rg_u32>(n);
    total += lattice_size(n) * (!back_lit.empty() && back_lit[t] ? 2 : 1);
  }
  const std::uint64_t limit =
      std::min<std::uint64_t>(0xfffffffeu, settings.max_samples ? settings.max_samples : ~0ull);
  if (total > limit)
    throw Error("the irradiance lattice would hold " + std::to_string(total) +
                " samples at spacing " + std::to_string(L.spacing) + " (at most " +
                std::to_string(limit) + " fit" +
                (settings.max_samples ? " one storage buffer of the Vulkan device" : "") +
                "); use a coarser --irradiance-spacing or fewer --photons");
  std::vector<RgQuery> queries;
  queries.reserve(total);
  for (std::size_t t = 0; t < nt; ++t) {
    L.tri_first[t] = static_cast<rg_u32>(queries.size());
    const std::size_t n = L.tri_level[t];
    if (n == 0) continue;
    const RgTriangle& tr = scene.triangles[t];
    const glm::vec3 v0 = vec(tr.v0), e1 = vec(tr.v1) - v0, e2 = vec(tr.v2) - v0;
    const glm::vec3 nrm = glm::normalize(glm::cross(e1, e2));
    const glm::vec3 centroid = v0 + (e1 + e2) / 3.0f;
    for (std::size_t i = 0; i <= n; ++i)
      for (std::size_t j = 0; j + i <= n; ++j) {
        const float fn = static_cast<float>(n);
        glm::vec3 p = v0 + (static_cast<float>(i) / fn) * e1 + (static_cast<float>(j) / fn) * e2;
        if (settings.inset > 0.0f && (i == 0 || j == 0 || i + j == n)) {
          const glm::vec3 to_c = centroid - p;
          const float d = glm::length(to_c);
          if (d > 0.0f) p += std::min(settings.inset, 0.25f * d) / d * to_c;
        }
        RgQuery q{};
        for (int k = 0; k < 3; ++k) {
          q.pos[k] = p[k];
          q.normal[k] = nrm[k];
        }
        queries.push_back(q);
      }
  }
  // Back faces after all front ones, so the front layout is the same with or without.
  for (std::size_t t = 0; t < nt; ++t) {
    if (back_lit.empty() || !back_lit[t] || L.tri_level[t] == 0) continue;
    const std::size_t first = L.tri_first[t], count = lattice_size(L.tri_level[t]);
    L.tri_back_first[t] = static_cast<rg_u32>(queries.size());
    for (std::size_t k = 0; k < count; ++k) {
      RgQuery q = queries[first + k];
      for (float& c : q.normal) c = -c;
      queries.push_back(q);
    }
  }
  DensityResult r = global_map.estimate(queries, density);
  L.irradiance = std::move(r.irradiance);
  L.seconds = r.kernel_seconds;
  return L;
}

glm::vec3 IrradianceLattice::at(int tri, float b1, float b2, bool back) const {
  const std::size_t n = tri_level[tri];
  if (n == 0 || (back && tri_back_first[tri] == kNoBack)) return glm::vec3(0.0f);
  const float* e =
      irradiance.data() + 3 * static_cast<std::size_t>(back ? tri_back_first[tri] : tri_first[tri]);
  // Position in lattice units, and the sub-triangle that holds it.
  const float fn = static_cast<float>(n);
  const float x = std::clamp(b1, 0.0f, 1.0f) * fn, y = std::clamp(b2, 0.0f, 1.0f) * fn;
  std::size_t i = std::min<std::size_t>(static_cast<std::size_t>(x), n - 1);
  std::size_t j = std::min<std::size_t>(static_cast<std::size_t>(y), n - 1 - i);
  const float fx = x - static_cast<float>(i), fy = y - static_cast<float>(j);
  auto E = [&](std::size_t a, std::size_t b) {
    const float* p = e + 3 * lattice_index(n, a, b);
    return glm::vec3(p[0], p[1], p[2]);
  };
  // Lower sub-triangle (i,j) (i+1,j) (i,j+1). On the last row fx + fy can pass 1 by
  // rounding: the weight of (i,j) held at 0 keeps the irradiance from going negative.
  if (fx + fy <= 1.0f || i + j + 1 >= n)
    return std::max(1.0f - fx - fy, 0.0f) * E(i, j) + fx * E(i + 1, j) + fy * E(i, j + 1);
  // upper sub-triangle (i+1,j+1) (i,j+1) (i+1,j)
  return (fx + fy - 1.0f) * E(i + 1, j + 1) + (1.0f - fx) * E(i, j + 1) + (1.0f - fy) * E(i + 1, j);
}

}  // namespace rg
