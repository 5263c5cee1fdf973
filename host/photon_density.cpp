// Launches of the density kernels.
#include "photon_density.h"

#include "bvh.h"
#include "error.h"
#include "trace.h"

namespace rg {
namespace {

RgDensityParams params(std::size_t queries, std::size_t photons, std::size_t surfaces,
                       const DensitySettings& s) {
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
  p.num_surface_tris = static_cast<rg_u32>(surfaces);
  return p;
}

}  // namespace

PhotonDensity::PhotonDensity(const ClContext& cl, const std::vector<RgPhoton>& photons,
                             const std::vector<RgTriangle>& surfaces)
    : cl_(cl),
      count_(photons.size()),
      surface_count_(surfaces.size()),
      photons_(cl.upload(photons)),
      program_(cl.build("photon_density.cl")) {
  if (surfaces.empty()) {
    // Kernel arguments cannot be null buffers: one unread element each.
    surface_tris_ = cl.upload(std::vector<RgTriangle>(1));
    surface_nodes_ = cl.upload(std::vector<RgBvhNode>(1));
    return;
  }
  trace::Scope scope("surface BVH");
  const Bvh bvh = build_bvh(surfaces);
  surface_tris_ = cl.upload(bvh.reorder(surfaces));
  surface_nodes_ = cl.upload(bvh.nodes);
}

DensityResult PhotonDensity::estimate(const std::vector<RgQuery>& queries,
                                      const DensitySettings& s) const {
  DensityResult r;
  r.irradiance.assign(queries.size() * 3, 0.0f);
  r.found.assign(queries.size(), 0);
  if (queries.empty() || count_ == 0) return r;
  RgDensityParams p = params(queries.size(), count_, surface_count_, s);
  ClKernel k = make_kernel(program_, "density_estimate");
  ClMem q = cl_.upload(queries);
  ClMem prm = cl_.buffer(sizeof p, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, &p);
  ClMem out = cl_.buffer(queries.size() * 4 * sizeof(float), CL_MEM_WRITE_ONLY);
  set_args(k, photons_, q, prm, surface_tris_, surface_nodes_, out);
  r.kernel_seconds = cl_.run(k, queries.size());
  std::vector<float> host(queries.size() * 4);
  cl_.read(out, host.data(), host.size() * sizeof(float));
  for (std::size_t i = 0; i < queries.size(); ++i) {
    for (int c = 0; c < 3; ++c) r.irradiance[3 * i + c] = host[4 * i + c];
    r.found[i] = static_cast<int>(host[4 * i + 3]);
  }
  return r;
}

std::vector<int> PhotonDensity::neighbours(const std::vector<RgQuery>& queries,
                                           const DensitySettings& s) const {
  std::vector<int> out(queries.size() * s.k, -1);
  if (queries.empty() || count_ == 0) return out;
  RgDensityParams p = params(queries.size(), count_, surface_count_, s);
  ClKernel k = make_kernel(program_, "knn_indices");
  ClMem q = cl_.upload(queries);
  ClMem prm = cl_.buffer(sizeof p, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, &p);
  ClMem o = cl_.buffer(out.size() * sizeof(int), CL_MEM_WRITE_ONLY);
  set_args(k, photons_, q, prm, o);
  cl_.run(k, queries.size());
  cl_.read(o, out.data(), out.size() * sizeof(int));
  return out;
}

}  // namespace rg
