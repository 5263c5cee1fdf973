// Lattice layout, the density launch over all samples, and interpolation.
#include "host/stages/photons/irradiance_lattice.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <unordered_map>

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
  DensitySettings dens = density;
  if (settings.spacing <= 0.0f && settings.min_spacing > L.spacing) {
    const double widen = std::pow(double(settings.min_spacing) / L.spacing, 2.0);
    dens.range_count = static_cast<unsigned>(
        std::min<double>(std::ceil(widen * std::max(dens.k, dens.range_count)), double(1u << 24)));
    L.spacing = settings.min_spacing;
  }
  L.range_count = dens.range_count;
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
      std::min<std::uint64_t>(0x7ffffffeu, settings.max_samples ? settings.max_samples : ~0ull);
  if (total > limit)
    throw Error("the irradiance lattice would hold " + std::to_string(total) +
                " samples at spacing " + std::to_string(L.spacing) + " (at most " +
                std::to_string(limit) + " fit" +
                (settings.max_samples ? " one storage buffer of the Vulkan device" : "") +
                "); use a coarser --irradiance-spacing or fewer --photons");
  // `slot` maps each lattice sample to the density estimate it takes its value from.
  // Triangles at level 1 (no longer than the spacing) have only their corners, and a
  // mesh of them, such as a finely tessellated sphere, would spend 3 estimates a
  // triangle on samples closer together than the estimate can tell apart. Their corners
  // are shared instead, by every level-1 triangle meeting at that vertex (bit-identical
  // position) and facing within kShareCos of the first: one estimate per vertex, about
  // T/2 for a closed mesh, and an irradiance continuous across its triangles. A shared
  // sample's normal is the mean of its faces', and it is inset toward the mean of their
  // centroids, in its tangent plane: on an open edge or a crease that points into the
  // surface as before; at a vertex inside a smooth fan the centroids surround it and it
  // hardly moves, as no edge is there to step off. (Unprojected, the mean centroid lies
  // below a convex vertex, and a sample moved toward it would sit inside the solid,
  // where the visibility star's rays meet its faces from behind.)
  constexpr float kShareCos = 0.98f;  // about 11 degrees
  constexpr rg_u32 kShared = 0x80000000u;
  struct Corner {
    glm::vec3 vertex, seed, normal_sum{0.0f}, centroid_sum{0.0f};
    float count = 0.0f;
    rg_u32 next = ~0u;  // the next group at the same vertex
  };
  struct KeyHash {
    std::size_t operator()(const std::array<std::uint32_t, 3>& k) const {
      return (std::size_t(k[0]) * 73856093u) ^ (std::size_t(k[1]) * 19349663u) ^
             (std::size_t(k[2]) * 83492791u);
    }
  };
  std::vector<Corner> corners;
  std::unordered_map<std::array<std::uint32_t, 3>, rg_u32, KeyHash> first_corner;
  auto corner = [&](const glm::vec3& v, const glm::vec3& nrm, const glm::vec3& centroid) {
    std::array<std::uint32_t, 3> key;
    std::memcpy(key.data(), &v[0], sizeof key);
    auto [it, fresh] = first_corner.try_emplace(key, static_cast<rg_u32>(corners.size()));
    rg_u32 g = it->second, last = ~0u;
    if (!fresh)
      for (; g != ~0u && glm::dot(corners[g].seed, nrm) < kShareCos; g = corners[g].next) last = g;
    if (fresh || g == ~0u) {
      g = static_cast<rg_u32>(corners.size());
      if (last != ~0u) corners[last].next = g;
      Corner c;
      c.vertex = v;
      c.seed = nrm;
      corners.push_back(c);
    }
    corners[g].normal_sum += nrm;
    corners[g].centroid_sum += centroid;
    corners[g].count += 1.0f;
    return g | kShared;
  };
  std::vector<RgQuery> queries;
  std::vector<rg_u32> slot;
  slot.reserve(total);
  auto query = [](const glm::vec3& p, const glm::vec3& nrm) {
    RgQuery q{};
    for (int k = 0; k < 3; ++k) {
      q.pos[k] = p[k];
      q.normal[k] = nrm[k];
    }
    return q;
  };
  auto inset = [&](glm::vec3 p, const glm::vec3& centroid) {
    const glm::vec3 to_c = centroid - p;
    const float d = glm::length(to_c);
    if (settings.inset > 0.0f && d > 0.0f) p += std::min(settings.inset, 0.25f * d) / d * to_c;
    return p;
  };
  // Front faces first, then the back faces, so the front layout is the same with or
  // without them; the back faces' corners are grouped apart (their normals are flipped).
  for (int side = 0; side < 2; ++side) {
    const std::size_t first_group = corners.size();
    first_corner.clear();
    for (std::size_t t = 0; t < nt; ++t) {
      const std::size_t n = L.tri_level[t];
      if (n == 0 || (side == 1 && (back_lit.empty() || !back_lit[t]))) continue;
      (side == 0 ? L.tri_first[t] : L.tri_back_first[t]) = static_cast<rg_u32>(slot.size());
      const RgTriangle& tr = scene.triangles[t];
      const glm::vec3 v0 = vec(tr.v0), e1 = vec(tr.v1) - v0, e2 = vec(tr.v2) - v0;
      const glm::vec3 nrm = (side == 0 ? 1.0f : -1.0f) * glm::normalize(glm::cross(e1, e2));
      const glm::vec3 centroid = v0 + (e1 + e2) / 3.0f;
      // A degenerate triangle's normal is NaN, and would poison the corners it shared.
      if (n == 1 && std::isfinite(nrm.x + nrm.y + nrm.z)) {
        // corners (0,0), (0,1), (1,0) in lattice order
        for (const glm::vec3& v : {v0, vec(tr.v2), vec(tr.v1)})
          slot.push_back(corner(v, nrm, centroid));
        continue;
      }
      for (std::size_t i = 0; i <= n; ++i)
        for (std::size_t j = 0; j + i <= n; ++j) {
          const float fn = static_cast<float>(n);
          const glm::vec3 p =
              v0 + (static_cast<float>(i) / fn) * e1 + (static_cast<float>(j) / fn) * e2;
          slot.push_back(static_cast<rg_u32>(queries.size()));
          queries.push_back(query(i == 0 || j == 0 || i + j == n ? inset(p, centroid) : p, nrm));
        }
    }
    // This side's shared corners as estimates of their own, after its other samples.
    const rg_u32 base = static_cast<rg_u32>(queries.size()) - static_cast<rg_u32>(first_group);
    for (std::size_t g = first_group; g < corners.size(); ++g) {
      const Corner& c = corners[g];
      const glm::vec3 nrm = glm::normalize(c.normal_sum);
      glm::vec3 to_c = c.centroid_sum / c.count - c.vertex;
      to_c -= glm::dot(to_c, nrm) * nrm;
      queries.push_back(query(inset(c.vertex, c.vertex + to_c), nrm));
    }
    for (rg_u32& s : slot)
      if ((s & kShared) && (s & ~kShared) >= first_group) s = (s & ~kShared) + base;
  }
  L.estimates = queries.size();
  DensityResult r = global_map.estimate(queries, dens);
  L.irradiance.resize(3 * slot.size());
  for (std::size_t k = 0; k < slot.size(); ++k)
    for (int c = 0; c < 3; ++c)
      L.irradiance[3 * k + c] = r.irradiance[3 * std::size_t(slot[k]) + c];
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
