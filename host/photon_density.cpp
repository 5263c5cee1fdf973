// Launches of the density kernels.
#include "photon_density.h"

#include "error.h"

namespace rg {
namespace {

RgDensityParams params(std::size_t queries, std::size_t photons, const DensitySettings& s) {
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
  return p;
}

}  // namespace

PhotonDensity::PhotonDensity(const ClContext& cl, const std::vector<RgPhoton>& photons)
    : cl_(cl),
      count_(photons.size()),
      photons_(cl.upload(photons)),
      program_(cl.build("photon_density.cl")) {}

DensityResult PhotonDensity::estimate(const std::vector<RgQuery>& queries,
                                      const DensitySettings& s) const {
  DensityResult r;
  r.irradiance.assign(queries.size() * 3, 0.0f);
  r.found.assign(queries.size(), 0);
  if (queries.empty() || count_ == 0) return r;
  RgDensityParams p = params(queries.size(), count_, s);
  ClKernel k = make_kernel(program_, "density_estimate");
  ClMem q = cl_.upload(queries);
  ClMem prm = cl_.buffer(sizeof p, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, &p);
  ClMem out = cl_.buffer(queries.size() * 4 * sizeof(float), CL_MEM_WRITE_ONLY);
  set_args(k, photons_, q, prm, out);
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
  RgDensityParams p = params(queries.size(), count_, s);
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
