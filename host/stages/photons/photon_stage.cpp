// The photon stage's two halves and the caustic estimate.
#include "host/stages/photons/photon_stage.h"

#include <algorithm>
#include <cmath>

#include <glm/glm.hpp>

namespace rg {

PhotonStage trace_photons(const ClContext& cl, const ClScene& cs, const Scene& scene,
                          const PhotonStageSettings& s, unsigned seed) {
  PhotonStage st;
  st.budget = plan_photon_budget(cl, cs, scene, s, seed);
  PhotonStageSettings counted = s;
  counted.global_photons = st.budget.global_photons;
  counted.caustic_photons = st.budget.caustic_photons;
  st.maps = trace_photon_maps(cl, cs, scene, counted, seed);
  const float diag = glm::length(scene.bounds_max() - scene.bounds_min());
  st.global_density.k = s.k_global;
  st.global_density.max_radius = s.max_radius_global > 0 ? s.max_radius_global : 0.05f * diag;
  st.global_density.range_count = s.irradiance_count;
  st.caustic_density.k = s.k_caustic;
  st.caustic_density.max_radius = s.max_radius_caustic > 0 ? s.max_radius_caustic : 0.02f * diag;
  st.caustic_density.cone = true;
  st.caustic_density.range_count = s.caustic_count;
  st.caustic_density.ici_gamma = s.caustic_ici_gamma;
  st.geometry = density_geometry(scene, cs.arrays, st.global_density.max_radius, st.maps.back_lit);
  return st;
}

void precompute_lattice(const ClContext& cl, const ClScene& cs, const Scene& scene,
                        const PhotonStageSettings& s, PhotonStage& st) {
  const PhotonDensity global_map(cl, st.maps.global, &st.geometry);
  LatticeSettings ls;
  ls.spacing = s.lattice_spacing;
  // An estimate spreads over the disc that holds its k photons: at a quarter of them a
  // sample, a disc spans about four samples, so the lattice resolves what the estimate
  // can and no finer. Finer adds samples, not detail: from 4 to 100 photons a sample the
  // indirect relMSE stayed within 3% on every scene with a reference (k = 100), while the
  // lattice's samples fell 25x.
  ls.photons_per_sample =
      s.photons_per_sample > 0.0f
          ? s.photons_per_sample
          : 0.25f * static_cast<float>(std::max(s.k_global, s.irradiance_count));
  ls.min_spacing = s.min_lattice_spacing;
  ls.inset = kInsetRayEpsilons * cs.arrays.ray_epsilon;
  ls.max_samples = s.max_lattice_samples;
  st.lattice = precompute_irradiance(scene, global_map, st.maps.global.size(), st.global_density,
                                     ls, st.maps.back_lit);
}

// The lattice need not resolve what no pixel does. Only the final gather reads it (and
// the photons command's view, pixel by pixel), and the gather's hemisphere integral
// blurs far more than a pixel; the floor binds only where the photons outnumber what the
// image needs (4M photons on cornell-box at 32x32, none of the scenes at their
// references' sizes and the default photon count).
float lattice_spacing_floor(const Scene& scene, int height) {
  const glm::vec3 centre = 0.5f * (scene.bounds_min() + scene.bounds_max());
  const float distance = glm::length(centre - scene.camera.eye);
  const float tan_half = std::tan(0.5f * glm::radians(scene.camera.fov_y_deg));
  const float f = 0.25f * 2.0f * distance * tan_half / static_cast<float>(std::max(height, 1));
  return std::isfinite(f) && f > 0.0f ? f : 0.0f;
}

PhotonStage run_photon_stage(const ClContext& cl, const ClScene& cs, const Scene& scene,
                             const PhotonStageSettings& s, unsigned seed) {
  PhotonStage st = trace_photons(cl, cs, scene, s, seed);
  precompute_lattice(cl, cs, scene, s, st);
  return st;
}

CausticEstimate caustic_irradiance(const ClContext& cl, const PhotonStage& st,
                                   const std::vector<RgQuery>& queries) {
  CausticEstimate out;
  if (!st.maps.has_caustic_map) return out;
  for (const std::vector<RgPhoton>* set : {&st.maps.caustic, &st.maps.caustic_via_diffuse}) {
    if (set->empty()) continue;
    const PhotonDensity map(cl, *set, &st.geometry);
    const DensityResult e = map.estimate(queries, st.caustic_density);
    if (out.irradiance.empty())
      for (std::vector<float>* v : {&out.irradiance, &out.noise, &out.blur, &out.blur_noise})
        v->assign(e.irradiance.size(), 0.0f);
    for (std::size_t i = 0; i < out.irradiance.size(); ++i) {
      out.irradiance[i] += e.irradiance[i];
      out.noise[i] += e.noise[i];
      out.blur[i] += e.blur[i];
      out.blur_noise[i] += e.blur_noise[i];
    }
    out.device_seconds += e.kernel_seconds;
  }
  return out;
}

CausticEstimate caustic_irradiance(const ClContext& cl, const PhotonStage& st,
                                   const std::vector<RgGatherPoint>& points) {
  std::vector<RgQuery> queries(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    for (int c = 0; c < 3; ++c) {
      queries[i].pos[c] = points[i].pos[c];
      queries[i].normal[c] = points[i].normal[c];
    }
  }
  return caustic_irradiance(cl, st, queries);
}

}  // namespace rg
