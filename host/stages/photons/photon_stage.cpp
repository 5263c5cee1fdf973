// Photon stage orchestration and its view.
#include "host/stages/photons/photon_stage.h"

#include <glm/glm.hpp>
#include <numbers>

#include "host/base/error.h"

namespace rg {

PhotonStage run_photon_stage(const ClContext& cl, const ClScene& cs, const Scene& scene,
                             const PhotonStageSettings& s) {
  PhotonStage st;
  st.maps = trace_photon_maps(cl, cs, scene, s.photons);
  const float diag = glm::length(scene.bounds_max() - scene.bounds_min());
  st.global_density.k = s.k_global;
  st.global_density.max_radius = s.max_radius_global > 0 ? s.max_radius_global : 0.05f * diag;
  st.global_density.range_count = s.irradiance_count;
  st.caustic_density.k = s.k_caustic;
  st.caustic_density.max_radius = s.max_radius_caustic > 0 ? s.max_radius_caustic : 0.02f * diag;
  st.caustic_density.cone = true;
  st.geometry = density_geometry(scene, cs.arrays, st.maps.back_lit);
  st.global = std::make_unique<PhotonDensity>(cl, st.maps.global, &st.geometry);
  if (st.maps.has_caustic_map)
    st.caustic = std::make_unique<PhotonDensity>(cl, st.maps.caustic, &st.geometry);
  if (!st.maps.caustic_via_diffuse.empty())
    st.caustic_via_diffuse =
        std::make_unique<PhotonDensity>(cl, st.maps.caustic_via_diffuse, &st.geometry);
  LatticeSettings ls;
  ls.spacing = s.lattice_spacing;
  ls.inset = kInsetRayEpsilons * cs.arrays.ray_epsilon;
  st.lattice = precompute_irradiance(scene, *st.global, st.maps.global.size(), st.global_density,
                                     ls, st.maps.back_lit);
  return st;
}

std::vector<RgSurfaceHit> first_diffuse_hits(const ClContext& cl, const ClScene& cs,
                                             const Scene& scene, int w, int h, unsigned spp,
                                             unsigned seed, double* seconds) {
  const std::size_t n = static_cast<std::size_t>(w) * h * spp;
  ClProgram prog = cl.build("first_diffuse.cl");
  ClKernel k = make_kernel(prog, "first_diffuse");
  RgCamera cam = make_camera(scene.camera, w, h);
  RgTraceParams p{};
  p.seed = seed;
  p.samples = spp;
  p.max_depth = scene.settings.max_depth;
  p.ray_epsilon = cs.arrays.ray_epsilon;
  ClMem cam_buf = cl.buffer(sizeof cam, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, &cam);
  ClMem prm = cl.buffer(sizeof p, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, &p);
  ClMem out = cl.buffer(n * sizeof(RgSurfaceHit), CL_MEM_WRITE_ONLY);
  set_args(k, cs.tris, cs.nodes, cs.prim_index, cs.tri_material, cs.materials, cam_buf, prm, out);
  const double t = cl.run(k, n);
  if (seconds) *seconds = t;
  std::vector<RgSurfaceHit> hits(n);
  cl.read(out, hits.data(), n * sizeof(RgSurfaceHit));
  return hits;
}

PhotonView render_photon_view(const ClContext& cl, const ClScene& cs, const Scene& scene,
                              const PhotonStage& st, int w, int h, unsigned spp, unsigned seed) {
  PhotonView v;
  std::vector<RgSurfaceHit> hits =
      first_diffuse_hits(cl, cs, scene, w, h, spp, seed, &v.hits_seconds);
  v.irradiance = Image(w, h);
  v.caustic = Image(w, h);
  std::vector<RgQuery> queries;
  std::vector<std::size_t> owner;
  const float inv = 1.0f / static_cast<float>(spp);
  for (std::size_t i = 0; i < hits.size(); ++i) {
    const RgSurfaceHit& hit = hits[i];
    if (hit.triangle < 0) continue;
    const RgMaterial& m = scene.materials[scene.tri_material[hit.triangle]];
    const glm::vec3 albedo(m.color[0], m.color[1], m.color[2]);
    const glm::vec3 wgt(hit.weight[0], hit.weight[1], hit.weight[2]);
    const RgTriangle& tr = scene.triangles[hit.triangle];
    const glm::vec3 v0(tr.v0[0], tr.v0[1], tr.v0[2]);
    const glm::vec3 ng = glm::cross(glm::vec3(tr.v1[0], tr.v1[1], tr.v1[2]) - v0,
                                    glm::vec3(tr.v2[0], tr.v2[1], tr.v2[2]) - v0);
    const bool back = glm::dot(ng, glm::vec3(hit.normal[0], hit.normal[1], hit.normal[2])) < 0.0f;
    const glm::vec3 L = wgt * albedo / std::numbers::pi_v<float> *
                        st.lattice.at(hit.triangle, hit.b1, hit.b2, back);
    float* px = v.irradiance.rgb.data() + 3 * (i / spp);
    for (int c = 0; c < 3; ++c) px[c] += L[c] * inv;
    RgQuery q{};
    for (int c = 0; c < 3; ++c) {
      q.pos[c] = hit.pos[c];
      q.normal[c] = hit.normal[c];
    }
    queries.push_back(q);
    owner.push_back(i);
  }
  if (st.caustic) {
    DensityResult r = st.caustic->estimate(queries, st.caustic_density);
    v.caustic_seconds = r.kernel_seconds;
    if (st.caustic_via_diffuse) {
      const DensityResult r2 = st.caustic_via_diffuse->estimate(queries, st.caustic_density);
      for (std::size_t i = 0; i < r.irradiance.size(); ++i) r.irradiance[i] += r2.irradiance[i];
      v.caustic_seconds += r2.kernel_seconds;
    }
    for (std::size_t j = 0; j < owner.size(); ++j) {
      const RgSurfaceHit& hit = hits[owner[j]];
      const RgMaterial& m = scene.materials[scene.tri_material[hit.triangle]];
      float* px = v.caustic.rgb.data() + 3 * (owner[j] / spp);
      for (int c = 0; c < 3; ++c)
        px[c] +=
            hit.weight[c] * m.color[c] / std::numbers::pi_v<float> * r.irradiance[3 * j + c] * inv;
    }
  }
  return v;
}

}  // namespace rg
