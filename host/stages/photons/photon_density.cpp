// Launches of the density kernels.
#include "host/stages/photons/photon_density.h"

#include <utility>

#include "host/base/error.h"
#include "host/base/trace.h"
#include "host/opencl/cl_scene.h"
#include "host/scene/bvh.h"
#include "host/scene/kd_tree.h"
#include "host/stages/photons/irradiance_lattice.h"
#include "host/stages/photons/stacked_surfaces.h"

namespace rg {
namespace {

RgDensityParams params(std::size_t queries, std::size_t photons, std::size_t surfaces,
                       std::size_t occluders, float ray_epsilon, const DensitySettings& s) {
  if (s.k < 1 || s.k > RG_KNN_MAX)
    throw Error("k (neighbours) must be in [1, " + std::to_string(RG_KNN_MAX) + "], got " +
                std::to_string(s.k));
  if (!(s.max_radius > 0.0f)) throw Error("internal error: density search radius must be > 0");
  RgDensityParams p{};
  p.num_queries = static_cast<rg_u32>(queries);
  p.num_photons = static_cast<rg_u32>(photons);
  p.k = s.k;
  p.cone = s.cone ? 1 : 0;
  p.max_radius = s.max_radius;
  p.cone_k = s.cone_k;
  p.range_count = s.range_count;
  p.ici_gamma = s.ici_gamma;
  p.num_surface_tris = static_cast<rg_u32>(surfaces);
  p.num_occluders = static_cast<rg_u32>(occluders);
  p.ray_epsilon = ray_epsilon;
  return p;
}

// Kernel arguments cannot be null buffers: one unread element instead.
template <class T>
ClMem upload_or_dummy(const ClContext& cl, const std::vector<T>& v) {
  return v.empty() ? cl.upload(std::vector<T>(1)) : cl.upload(v);
}

}  // namespace

DensityGeometry density_geometry(const Scene& scene, const SceneArrays& arrays, float max_radius,
                                 const std::vector<std::uint8_t>& back_lit) {
  trace::Scope scope("surface BVH");
  DensityGeometry g;
  std::vector<RgTriangle> surfaces = diffuse_triangles(scene);
  for (std::size_t t = 0; t < back_lit.size() && t < scene.triangles.size(); ++t)
    if (back_lit[t] && scene.materials[scene.tri_material[t]].type == RG_MAT_DIFFUSE) {
      RgTriangle r = scene.triangles[t];
      std::swap(r.v1, r.v2);
      surfaces.push_back(r);
    }
  surfaces = without_stacked_overlaps(surfaces, RG_SLAB_FRACTION * max_radius);
  if (!surfaces.empty()) {
    const Bvh bvh = build_bvh(surfaces);
    g.surface_tris = bvh.reorder(surfaces);
    g.surface_nodes = bvh.nodes;
  }
  g.occluder_tris = arrays.tris;
  g.occluder_nodes = arrays.bvh.nodes;
  g.ray_epsilon = arrays.ray_epsilon;
  return g;
}

PhotonDensity::PhotonDensity(const ClContext& cl, const std::vector<RgPhoton>& photons,
                             const DensityGeometry* geometry)
    : cl_(cl),
      count_(photons.size()),
      // On the host's own memory where the device can use it (PoCL on the CPU does): a
      // copy of a large map doubled the stage's peak memory (30M photons: 55.8M stored,
      // 3.6 GB a copy).
      photons_(photons.empty() ? cl.upload(photons)
                               : cl.buffer(photons.size() * sizeof(RgPhoton),
                                           CL_MEM_READ_ONLY | CL_MEM_USE_HOST_PTR, photons.data())),
      bounds_(cl.upload(kd_tree_bounds(photons))),
      program_(cl.build("photon_density.cl")) {
  const DensityGeometry none;
  const DensityGeometry& g = geometry ? *geometry : none;
  surface_count_ = g.surface_tris.size();
  occluder_count_ = g.occluder_tris.size();
  ray_epsilon_ = g.ray_epsilon;
  surface_tris_ = upload_or_dummy(cl, g.surface_tris);
  surface_nodes_ = upload_or_dummy(cl, g.surface_nodes);
  occluder_tris_ = upload_or_dummy(cl, g.occluder_tris);
  occluder_nodes_ = upload_or_dummy(cl, g.occluder_nodes);
}

DensityResult PhotonDensity::estimate(const std::vector<RgQuery>& queries,
                                      const DensitySettings& s) const {
  DensityResult r;
  r.irradiance.assign(queries.size() * 3, 0.0f);
  r.noise.assign(queries.size() * 3, 0.0f);
  r.blur.assign(queries.size() * 3, 0.0f);
  r.blur_noise.assign(queries.size() * 3, 0.0f);
  r.found.assign(queries.size(), 0);
  if (queries.empty() || count_ == 0) return r;
  RgDensityParams p =
      params(queries.size(), count_, surface_count_, occluder_count_, ray_epsilon_, s);
  ClKernel k = make_kernel(program_, "density_estimate");
  ClMem q = cl_.upload(queries);
  ClMem prm = cl_.buffer(sizeof p, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, &p);
  ClMem out = cl_.buffer(queries.size() * 16 * sizeof(float), CL_MEM_WRITE_ONLY);
  set_args(k, photons_, bounds_, q, prm, surface_tris_, surface_nodes_, occluder_tris_,
           occluder_nodes_, out);
  r.kernel_seconds = cl_.run(k, queries.size());
  std::vector<float> host(queries.size() * 16);
  cl_.read(out, host.data(), host.size() * sizeof(float));
  for (std::size_t i = 0; i < queries.size(); ++i) {
    for (int c = 0; c < 3; ++c) {
      r.irradiance[3 * i + c] = host[16 * i + c];
      r.noise[3 * i + c] = host[16 * i + 4 + c];
      r.blur[3 * i + c] = host[16 * i + 8 + c];
      r.blur_noise[3 * i + c] = host[16 * i + 12 + c];
    }
    r.found[i] = static_cast<int>(host[16 * i + 3]);
  }
  return r;
}

std::vector<int> PhotonDensity::neighbours(const std::vector<RgQuery>& queries,
                                           const DensitySettings& s) const {
  std::vector<int> out(queries.size() * s.k, -1);
  if (queries.empty() || count_ == 0) return out;
  RgDensityParams p = params(queries.size(), count_, 0, 0, 0.0f, s);
  ClKernel k = make_kernel(program_, "knn_indices");
  ClMem q = cl_.upload(queries);
  ClMem prm = cl_.buffer(sizeof p, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, &p);
  ClMem o = cl_.buffer(out.size() * sizeof(int), CL_MEM_WRITE_ONLY);
  set_args(k, photons_, bounds_, q, prm, o);
  cl_.run(k, queries.size());
  cl_.read(o, out.data(), out.size() * sizeof(int));
  return out;
}

}  // namespace rg
