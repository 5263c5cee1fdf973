// The two gather-point launches, and the emission along specular chains.
#include "host/stages/primary/gather_points.h"

#include <cmath>
#include <cstdint>
#include <random>

#include "host/base/error.h"

namespace rg {

std::vector<float> pixel_jitter(unsigned spp, unsigned seed, bool centred) {
  // R2 (Roberts 2018): the plastic number's powers give the best-spread 2D Kronecker
  // sequence for any count.
  const double a1 = 0.7548776662466927, a2 = 0.5698402909980532;
  std::mt19937_64 rng(0x5851f42d4c957f2dull ^ seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  centred = centred || spp == 1;
  const double s1 = centred ? 0.5 : u01(rng), s2 = centred ? 0.5 : u01(rng);
  std::vector<float> j(2 * static_cast<std::size_t>(spp));
  for (unsigned i = 0; i < spp; ++i) {
    double x = s1 + a1 * i, y = s2 + a2 * i;
    j[2 * i] = static_cast<float>(x - std::floor(x));
    j[2 * i + 1] = static_cast<float>(y - std::floor(y));
  }
  return j;
}

namespace {

RgGatherParams gather_params(const ClScene& cs, std::size_t n, int width, int height,
                             const GatherSettings& gs) {
  if (gs.max_depth >= 32) throw Error("specular chain depth must be below 32");
  if (n > 0xffffffffu) throw Error("too many camera samples (over 2^32)");
  RgGatherParams p{};
  p.width = static_cast<rg_u32>(width);
  p.height = static_cast<rg_u32>(height);
  p.num_samples = static_cast<rg_u32>(n);
  p.max_depth = gs.max_depth;
  p.min_weight = gs.min_weight;
  p.ray_epsilon = cs.arrays.ray_epsilon;
  return p;
}

}  // namespace

std::vector<RgPrimaryHit> primary_hits(const ClContext& cl, const ClScene& cs, const Scene& scene,
                                       const std::vector<RgCameraSample>& samples, int width,
                                       int height, double* seconds) {
  std::vector<RgPrimaryHit> hits(samples.size());
  if (samples.empty()) return hits;
  const RgCamera cam = make_camera(scene.camera, width, height);
  const RgGatherParams p = gather_params(cs, samples.size(), width, height, GatherSettings());
  ClProgram prog = cl.build("gather_points.cl");
  ClKernel k = make_kernel(prog, "primary_hits");
  ClMem cam_buf = cl.buffer(sizeof cam, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, &cam);
  ClMem prm = cl.buffer(sizeof p, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, &p);
  ClMem smp = cl.upload(samples);
  ClMem out = cl.buffer(hits.size() * sizeof(RgPrimaryHit), CL_MEM_WRITE_ONLY);
  set_args(k, cs.tris, cs.nodes, cs.prim_index, cam_buf, prm, smp, out);
  const double t = cl.run(k, samples.size());
  if (seconds) *seconds = t;
  cl.read(out, hits.data(), hits.size() * sizeof(RgPrimaryHit));
  return hits;
}

GatherSet make_gather_points(const ClContext& cl, const ClScene& cs, const Scene& scene,
                             const std::vector<RgPrimaryHit>& texels,
                             const std::vector<RgCameraSample>& samples, int width, int height,
                             const GatherSettings& gs) {
  if (texels.size() != samples.size())
    throw Error("internal error: gather points need one texel per camera sample");
  GatherSet out;
  if (samples.empty()) return out;
  const RgCamera cam = make_camera(scene.camera, width, height);
  const RgGatherParams p = gather_params(cs, samples.size(), width, height, gs);

  ClProgram prog = cl.build("gather_points.cl");
  ClMem cam_buf = cl.buffer(sizeof cam, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, &cam);
  ClMem prm = cl.buffer(sizeof p, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, &p);
  ClMem tex = cl.upload(texels);
  ClMem smp = cl.upload(samples);
  const std::size_t n = texels.size();

  ClKernel kc = make_kernel(prog, "gather_count");
  ClMem counts = cl.buffer(n * sizeof(rg_u32), CL_MEM_WRITE_ONLY);
  set_args(kc, cs.tris, cs.nodes, cs.prim_index, cs.scene_to_bvh, cs.tri_material, cs.materials,
           cam_buf, prm, tex, smp, counts);
  out.count_seconds = cl.run(kc, n);
  std::vector<rg_u32> offsets(n);
  cl.read(counts, offsets.data(), n * sizeof(rg_u32));
  std::size_t total = 0;
  for (rg_u32& c : offsets) {
    const std::size_t k = c;
    if (total > 0xffffffffu - k) throw Error("too many gather points (over 2^32)");
    c = static_cast<rg_u32>(total);
    total += k;
  }
  out.points.resize(total);
  ClKernel kw = make_kernel(prog, "gather_write");
  ClMem off = cl.upload(offsets);
  ClMem pts = cl.buffer(std::max<std::size_t>(total, 1) * sizeof(RgGatherPoint), CL_MEM_WRITE_ONLY);
  set_args(kw, cs.tris, cs.nodes, cs.prim_index, cs.scene_to_bvh, cs.tri_material, cs.materials,
           cam_buf, prm, tex, smp, off, pts);
  out.write_seconds = cl.run(kw, n);
  if (total) cl.read(pts, out.points.data(), total * sizeof(RgGatherPoint));
  out.first_point = std::move(offsets);
  return out;
}

ChainEmission chain_emission(const ClContext& cl, const ClScene& cs, const Scene& scene,
                             const std::vector<RgPrimaryHit>& texels,
                             const std::vector<RgCameraSample>& samples, int width, int height,
                             const GatherSettings& gs, unsigned seed) {
  if (texels.size() != samples.size())
    throw Error("internal error: chain emission needs one texel per camera sample");
  ChainEmission out;
  out.emitted = Image(width, height);
  out.noise = Image(width, height);
  const std::size_t npx = static_cast<std::size_t>(width) * height;
  std::vector<std::uint8_t> specular(npx, 0);
  for (std::size_t i = 0; i < texels.size(); ++i) {
    const rg_u32 t = texels[i].triangle;
    if (t == RG_NO_TRIANGLE) continue;
    if (scene.materials[scene.tri_material[t]].type != RG_MAT_DIFFUSE)
      specular[static_cast<std::size_t>(samples[i].pixel)] = 1;
  }
  // The pixels within one of a specular sample's (gather_points.h). glass-pane's light
  // is seen through the pane's 1 cm front face in a row of pixels that no sample saw as
  // glass: its emitted term lost that row (relMSE 0.0040, 0.00018 estimated).
  std::vector<rg_u32> pixels;
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      bool near = false;
      for (int dy = -1; dy <= 1 && !near; ++dy)
        for (int dx = -1; dx <= 1 && !near; ++dx) {
          const int nx = x + dx, ny = y + dy;
          near = nx >= 0 && ny >= 0 && nx < width && ny < height &&
                 specular[static_cast<std::size_t>(ny) * width + nx];
        }
      if (near) pixels.push_back(static_cast<rg_u32>(static_cast<std::size_t>(y) * width + x));
    }
  out.pixels = pixels.size();
  if (pixels.empty() || gs.emission_samples == 0 || gs.max_depth == 0) return out;
  const RgCamera cam = make_camera(scene.camera, width, height);
  const RgGatherParams p = gather_params(cs, pixels.size(), width, height, gs);
  ClProgram prog = cl.build("gather_points.cl");
  ClKernel k = make_kernel(prog, "chain_emission");
  ClMem cam_buf = cl.buffer(sizeof cam, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, &cam);
  ClMem prm = cl.buffer(sizeof p, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, &p);
  ClMem px = cl.upload(pixels);
  ClMem jit = cl.upload(pixel_jitter(gs.emission_samples, seed ^ 0x5eedu));
  ClMem em = cl.buffer(pixels.size() * 8 * sizeof(float), CL_MEM_WRITE_ONLY);
  const rg_u32 spp = gs.emission_samples;
  const rg_u32 aimed = gs.aim_emission ? static_cast<rg_u32>(cs.arrays.lights.size()) : 0u;
  set_args(k, cs.tris, cs.nodes, cs.prim_index, cs.scene_to_bvh, cs.tri_material, cs.materials,
           cam_buf, prm, px, jit, spp, static_cast<rg_u32>(seed), cs.lights, aimed, em);
  out.device_seconds = cl.run(k, pixels.size());
  std::vector<float> e(8 * pixels.size());
  cl.read(em, e.data(), e.size() * sizeof(float));
  for (std::size_t i = 0; i < pixels.size(); ++i)
    for (int c = 0; c < 3; ++c) {
      out.emitted.rgb[3 * static_cast<std::size_t>(pixels[i]) + c] = e[8 * i + c];
      out.noise.rgb[3 * static_cast<std::size_t>(pixels[i]) + c] = e[8 * i + 4 + c];
    }
  return out;
}

}  // namespace rg
