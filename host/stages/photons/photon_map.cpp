// Photon passes: allotment per light, launches, sorting, kd-trees.
#include "host/stages/photons/photon_map.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <glm/glm.hpp>
#include <map>
#include <numbers>

#include "host/base/error.h"
#include "host/base/trace.h"
#include "host/scene/kd_tree.h"

namespace rg {
namespace {

glm::vec3 vec(const float* v) {
  return {v[0], v[1], v[2]};
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Photons per light in proportion to power (largest remainder), at least one for
// every light that has power, so each light's photons carry exactly its power.
std::vector<RgPhotonLight> allot(const Scene& scene, const SceneArrays& a, unsigned total,
                                 bool aimed) {
  const std::size_t nl = a.lights.size();
  if (total < nl)
    throw Error("--photons " + std::to_string(total) + " is fewer than the " + std::to_string(nl) +
                " emissive triangles: every light needs at least one photon");
  double sum = 0.0;
  for (const RgLight& l : a.lights) sum += l.power;
  std::vector<unsigned> count(nl);
  std::vector<std::pair<double, std::size_t>> rem(nl);
  unsigned used = 0;
  for (std::size_t i = 0; i < nl; ++i) {
    double want = static_cast<double>(total - nl) * a.lights[i].power / sum;
    count[i] = 1 + static_cast<unsigned>(std::floor(want));
    rem[i] = {want - std::floor(want), i};
    used += count[i];
  }
  std::sort(rem.begin(), rem.end(), [](auto& x, auto& y) {
    return x.first > y.first || (x.first == y.first && x.second < y.second);
  });
  for (std::size_t r = 0; used < total; ++r, ++used) ++count[rem[r % nl].second];
  std::vector<RgPhotonLight> out(nl);
  unsigned first = 0;
  for (std::size_t i = 0; i < nl; ++i) {
    const RgLight& l = a.lights[i];
    const RgMaterial& m = scene.materials[a.tri_material[l.triangle]];
    RgPhotonLight& p = out[i];
    p.triangle = l.triangle;
    p.first = first;
    p.count = count[i];
    p.area = l.area;
    // Global: Le * area * pi / count (cosine emission). Aimed: Le * area / count, the
    // kernel multiplies by cos / pdf of the aimed direction.
    const double scale = static_cast<double>(l.area) * (aimed ? 1.0 : std::numbers::pi) / count[i];
    for (int c = 0; c < 3; ++c) p.power[c] = static_cast<float>(m.emission[c] * scale);
    first += count[i];
  }
  return out;
}

struct PassResult {
  std::vector<RgPhoton> photons;
  std::vector<RgPhotonLight> lights;  // the allotment the pass emitted
  std::vector<cl_int> back_hits;      // per BVH-order triangle: photons met its back (the
                                      // global pass: only its photons make the lattice)
  PhotonPassStats stats;
};

PassResult run_pass(const ClContext& cl, const ClScene& cs, const Scene& scene, unsigned photons,
                    const std::vector<RgSphere>& spheres, const PhotonStageSettings& s,
                    unsigned seed, unsigned pass) {
  PassResult res;
  res.stats.emitted = photons;
  const bool aimed = !spheres.empty();
  res.lights = allot(scene, cs.arrays, photons, aimed);
  const std::vector<RgPhotonLight>& plights = res.lights;
  ClProgram prog = cl.build("photon_trace.cl");
  ClKernel k = make_kernel(prog, "trace_photons");
  ClMem pl = cl.upload(plights), sph = cl.upload(spheres);
  ClMem counter = cl.buffer(sizeof(cl_uint), CL_MEM_READ_WRITE);
  res.back_hits.assign(cs.arrays.tris.size(), 0);
  RgPhotonParams prm{};
  prm.seed = seed;
  prm.num_photons = photons;
  prm.max_depth = s.max_depth;
  prm.ray_epsilon = cs.arrays.ray_epsilon;
  prm.num_lights = static_cast<int>(plights.size());
  prm.num_spheres = static_cast<int>(spheres.size());
  prm.pass = pass;
  // Traced in batches, each into a buffer of its own, so that the stores' buffer does
  // not grow with the photon count (30M photons used to allocate 5.8 GB for it, beside
  // the stored photons themselves). A batch's items keep the ids they have in one
  // launch, so the photons are the same however they are split.
  const std::size_t batch = std::max(1u, s.trace_batch);
  ClMem back = cl.upload(res.back_hits, CL_MEM_READ_WRITE);
  for (std::size_t b0 = 0; b0 < photons; b0 += batch) {
    const std::size_t count = std::min<std::size_t>(batch, photons - b0);
    // A first guess at the stores; if the count comes back larger, grow and trace the
    // batch again (the same photons, so the same result): nothing is silently dropped.
    std::size_t capacity = count * (aimed ? 1 : 3) + 1024;
    for (;;) {
      ++res.stats.tries;
      if (capacity > 0xffffffffu) throw Error("photon map too large: more than 4G stored photons");
      prm.capacity = static_cast<rg_u32>(capacity);
      ClMem out = cl.buffer(capacity * sizeof(RgPhoton), CL_MEM_WRITE_ONLY);
      ClMem prm_buf = cl.buffer(sizeof prm, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, &prm);
      const cl_uint zero = 0;
      CL_CHECK(clEnqueueWriteBuffer(cl.queue(), counter.get(), CL_TRUE, 0, sizeof zero, &zero, 0,
                                    nullptr, nullptr));
      set_args(k, cs.tris, cs.nodes, cs.tri_material, cs.materials, pl, sph, prm_buf, out, counter,
               back);
      res.stats.trace_seconds += cl.run(k, count, b0);
      cl_uint stored = 0;
      cl.read(counter, &stored, sizeof stored);
      if (stored > capacity) {
        capacity = stored + stored / 16 + 1024;
        continue;
      }
      // The first batch's stores per photon size the whole map's storage once.
      if (b0 == 0 && count < photons)
        res.photons.reserve(
            static_cast<std::size_t>(1.05 * stored / static_cast<double>(count) * photons) + 1024);
      const std::size_t before = res.photons.size();
      res.photons.resize(before + stored);
      if (stored) cl.read(out, res.photons.data() + before, stored * sizeof(RgPhoton));
      break;
    }
  }
  if (!aimed) cl.read(back, res.back_hits.data(), res.back_hits.size() * sizeof(cl_int));
  auto t = std::chrono::steady_clock::now();
  {
    trace::Scope scope("sort photons");
    std::sort(res.photons.begin(), res.photons.end(),
              [](const RgPhoton& a, const RgPhoton& b) { return a.key < b.key; });
  }
  res.stats.sort_seconds = seconds_since(t);
  return res;
}

}  // namespace

std::vector<RgSphere> specular_bounding_spheres(const Scene& scene) {
  std::map<int, std::pair<glm::vec3, glm::vec3>> boxes;  // object -> bounds
  for (std::size_t i = 0; i < scene.triangles.size(); ++i) {
    if (scene.materials[scene.tri_material[i]].type == RG_MAT_DIFFUSE) continue;
    const int obj = scene.tri_object.empty() ? 0 : scene.tri_object[i];
    auto [it, fresh] = boxes.try_emplace(obj, glm::vec3(INFINITY), glm::vec3(-INFINITY));
    for (const float* v : {scene.triangles[i].v0, scene.triangles[i].v1, scene.triangles[i].v2}) {
      it->second.first = glm::min(it->second.first, vec(v));
      it->second.second = glm::max(it->second.second, vec(v));
    }
  }
  std::vector<RgSphere> out;
  for (const auto& [obj, b] : boxes) {
    glm::vec3 c = 0.5f * (b.first + b.second);
    float r = 0.0f;
    for (std::size_t i = 0; i < scene.triangles.size(); ++i) {
      if ((scene.tri_object.empty() ? 0 : scene.tri_object[i]) != obj ||
          scene.materials[scene.tri_material[i]].type == RG_MAT_DIFFUSE)
        continue;
      for (const float* v : {scene.triangles[i].v0, scene.triangles[i].v1, scene.triangles[i].v2})
        r = std::max(r, glm::length(vec(v) - c));
    }
    RgSphere s{};
    for (int k = 0; k < 3; ++k) s.centre[k] = c[k];
    s.radius = r * 1.001f + 1e-6f * glm::length(c);  // a margin for rounding
    out.push_back(s);
  }
  return out;
}

PhotonMaps trace_photon_maps(const ClContext& cl, const ClScene& cs, const Scene& scene,
                             const PhotonStageSettings& s, unsigned seed) {
  if (s.global_photons == 0) throw Error("--photons must be at least 1");
  if (s.global_photons == kPhotonsFromScene || s.caustic_photons == kPhotonsFromScene)
    throw Error(
        "trace_photon_maps: photon counts left to the scene (plan them first: photon_budget.h)");
  PhotonMaps maps;
  for (const RgLight& l : cs.arrays.lights) {
    const RgMaterial& m = scene.materials[cs.arrays.tri_material[l.triangle]];
    for (int c = 0; c < 3; ++c)
      maps.light_power[c] += static_cast<double>(m.emission[c]) * l.area * std::numbers::pi;
  }

  PassResult g = run_pass(cl, cs, scene, s.global_photons, {}, s, seed, 0);
  for (const RgPhotonLight& l : g.lights)
    for (int c = 0; c < 3; ++c) maps.emitted_power[c] += static_cast<double>(l.power[c]) * l.count;
  maps.global_stats = g.stats;
  // The global pass's photons are the ones the lattice is estimated from.
  maps.back_lit.assign(scene.triangles.size(), 0);
  for (std::size_t i = 0; i < g.back_hits.size(); ++i)
    if (g.back_hits[i]) maps.back_lit[cs.arrays.bvh.prim_index[i]] = 1;
  maps.specular_spheres = specular_bounding_spheres(scene);
  maps.has_caustic_map = !maps.specular_spheres.empty() && s.caustic_photons > 0;
  if (maps.has_caustic_map) {
    PassResult c = run_pass(cl, cs, scene, s.caustic_photons, maps.specular_spheres, s, seed, 1);
    maps.caustic_stats = c.stats;
    maps.caustic = std::move(c.photons);
    // Paths with a diffuse bounce before their last specular chain (L ..D S+ D) are
    // caustic paths the aimed pass cannot produce; the global pass carries them.
    for (const RgPhoton& p : g.photons)
      if (p.prev == RG_PREV_SPECULAR && !p.caustic_path) maps.caustic_via_diffuse.push_back(p);
  }
  maps.global = std::move(g.photons);
  auto t = std::chrono::steady_clock::now();
  {
    trace::Scope scope("kd-tree (global map)");
    build_kd_tree(maps.global);
  }
  maps.global_stats.tree_seconds = seconds_since(t);
  maps.global_stats.stored = maps.global.size();
  if (maps.has_caustic_map) {
    t = std::chrono::steady_clock::now();
    trace::Scope scope("kd-trees (caustic maps)");
    build_kd_tree(maps.caustic);
    build_kd_tree(maps.caustic_via_diffuse);
    maps.caustic_stats.tree_seconds = seconds_since(t);
    maps.caustic_stats.stored = maps.caustic.size() + maps.caustic_via_diffuse.size();
  }
  return maps;
}

}  // namespace rg
