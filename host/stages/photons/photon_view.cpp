// `rastergi photons`'s view of the photon stage.
#include "host/stages/photons/photon_view.h"

#include <glm/glm.hpp>
#include <numbers>

namespace rg {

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
  const CausticEstimate r = caustic_irradiance(cl, st, queries);
  v.caustic_seconds = r.device_seconds;
  if (!r.irradiance.empty()) {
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
