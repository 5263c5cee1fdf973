// The two gather-point launches, and the emission along specular chains.
#include "host/stages/primary/gather_points.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>

#include "host/base/error.h"
#include "host/stages/primary/image_plane.h"
#include "host/stages/primary/r2_sequence.h"

namespace rg {

std::vector<float> pixel_jitter(unsigned spp, unsigned seed) {
  std::mt19937_64 rng(0x5851f42d4c957f2dull ^ seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const double s1 = u01(rng), s2 = u01(rng);
  std::vector<float> j;
  j.reserve(2 * static_cast<std::size_t>(spp));
  append_r2_run(j, s1, s2, spp);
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

namespace {

// The pieces of every mirror and glass face's image (image_plane.h), per pixel: the
// pixels the chain emission runs in, and in those the faces cover little of, the
// largest RG_CHAIN_PIECES pieces for it to sample.
struct SpecularCover {
  std::vector<double> area;  // per pixel: the faces' pieces' summed area (overlaps twice)
  struct Piece {
    std::vector<glm::dvec2> corners;  // in the pixel's own [0,1]^2
    double area;
  };
  std::vector<std::vector<Piece>> largest;  // per pixel, at most RG_CHAIN_PIECES
};

SpecularCover specular_cover(const ClScene& cs, const Scene& scene, int width, int height) {
  SpecularCover c;
  const std::size_t npx = static_cast<std::size_t>(width) * height;
  c.area.assign(npx, 0.0);
  c.largest.resize(npx);
  const ImagePlane plane(make_camera(scene.camera, width, height), cs.arrays.ray_epsilon);
  for (std::size_t t = 0; t < scene.triangles.size(); ++t) {
    const int type = scene.materials[scene.tri_material[t]].type;
    if (type != RG_MAT_MIRROR && type != RG_MAT_GLASS) continue;
    const std::vector<glm::dvec2> img = plane.image_of(corners(scene.triangles[t]));
    if (img.empty()) continue;
    for_each_pixel_piece(img, width, height, [&](std::vector<glm::dvec2> piece, rg_u32 pixel) {
      const glm::dvec2 o(pixel % width, pixel / width);
      for (glm::dvec2& p : piece) p -= o;
      const double a = std::abs(signed_area(piece));
      if (!(a > 0.0)) return;
      c.area[pixel] += a;
      std::vector<SpecularCover::Piece>& l = c.largest[pixel];
      if (piece.size() > RG_PIECE_CORNERS) {  // its bounding box: any region may be sampled
        glm::dvec2 lo = piece[0], hi = piece[0];
        for (const glm::dvec2& p : piece) lo = glm::min(lo, p), hi = glm::max(hi, p);
        piece = {lo, {hi.x, lo.y}, hi, {lo.x, hi.y}};
      }
      if (l.size() < RG_CHAIN_PIECES) {
        l.push_back({std::move(piece), a});
      } else {
        auto smallest = std::min_element(
            l.begin(), l.end(), [](const auto& x, const auto& y) { return x.area < y.area; });
        if (smallest->area < a) *smallest = {std::move(piece), a};
      }
    });
  }
  return c;
}

}  // namespace

ChainEmission chain_emission(const ClContext& cl, const ClScene& cs, const Scene& scene,
                             const std::vector<RgPrimaryHit>& texels,
                             const std::vector<RgCameraSample>& samples, int width, int height,
                             const GatherSettings& gs, unsigned seed, const ChainEmission* known) {
  if (texels.size() != samples.size())
    throw Error("internal error: chain emission needs one texel per camera sample");
  const std::size_t num_pixels = static_cast<std::size_t>(width) * height;
  if (known && known->sampled.size() != num_pixels)
    throw Error("internal error: a known chain emission of another image size");
  ChainEmission out;
  out.emitted = Image(width, height);
  out.noise = Image(width, height);
  out.sampled.assign(num_pixels, 0);
  // The pixels a mirror or glass face's image touches, however little: a face narrower
  // than a pixel (glass-pane's 1 cm front face, a thin rod) is met by no camera sample
  // of its own. And those where a sample sees one, should rounding put a sample's face
  // just outside its exact image.
  const SpecularCover cover = specular_cover(cs, scene, width, height);
  std::vector<std::uint8_t> specular(cover.area.size(), 0);
  for (std::size_t i = 0; i < cover.area.size(); ++i) specular[i] = cover.area[i] > 0.0;
  for (std::size_t i = 0; i < texels.size(); ++i) {
    const rg_u32 t = texels[i].triangle;
    if (t == RG_NO_TRIANGLE) continue;
    if (scene.materials[scene.tri_material[t]].type != RG_MAT_DIFFUSE)
      specular[static_cast<std::size_t>(samples[i].pixel)] = 1;
  }
  std::vector<rg_u32> pixels;
  std::vector<RgChainPieces> pieces;
  // A pixel's estimate depends on its index, the seed and the settings alone (its
  // streams are keyed by pixel): one already known is copied, not traced again.
  const auto set = [&](std::size_t px, const float* emitted, const float* noise) {
    for (int c = 0; c < 3; ++c) {
      out.emitted.rgb[3 * px + c] = emitted[c];
      out.noise.rgb[3 * px + c] = noise[c];
    }
    out.sampled[px] = 1;
  };
  for (std::size_t i = 0; i < specular.size(); ++i) {
    if (!specular[i]) continue;
    ++out.pixels;
    if (known && known->sampled[i]) {
      set(i, &known->emitted.rgb[3 * i], &known->noise.rgb[3 * i]);
      ++out.reused;
      continue;
    }
    pixels.push_back(static_cast<rg_u32>(i));
    RgChainPieces pc{};
    if (gs.aim_emission && cover.area[i] < 0.25)
      for (std::size_t k = 0; k < cover.largest[i].size(); ++k) {
        const std::vector<glm::dvec2>& v = cover.largest[i][k].corners;
        pc.n[k] = static_cast<rg_i32>(v.size());
        for (std::size_t j = 0; j < v.size(); ++j) {
          pc.x[k][j] = static_cast<float>(v[j].x);
          pc.y[k][j] = static_cast<float>(v[j].y);
        }
      }
    pieces.push_back(pc);
  }
  if (gs.emission_samples == 0 || gs.max_depth == 0) {  // nothing sampled, nothing known
    out.emitted = out.noise = Image(width, height);
    out.sampled.assign(num_pixels, 0);
    out.reused = 0;
    return out;
  }
  if (pixels.empty()) return out;
  const RgCamera cam = make_camera(scene.camera, width, height);
  const RgGatherParams p = gather_params(cs, pixels.size(), width, height, gs);
  ClProgram prog = cl.build("gather_points.cl");
  ClKernel k = make_kernel(prog, "chain_emission");
  ClMem cam_buf = cl.buffer(sizeof cam, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, &cam);
  ClMem prm = cl.buffer(sizeof p, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, &p);
  ClMem px = cl.upload(pixels);
  ClMem pcs = cl.upload(pieces);
  ClMem jit = cl.upload(pixel_jitter(gs.emission_samples, seed ^ 0x5eedu));
  ClMem em = cl.buffer(pixels.size() * 8 * sizeof(float), CL_MEM_WRITE_ONLY);
  const rg_u32 spp = gs.emission_samples;
  const rg_u32 aimed = gs.aim_emission ? static_cast<rg_u32>(cs.arrays.lights.size()) : 0u;
  set_args(k, cs.tris, cs.nodes, cs.prim_index, cs.scene_to_bvh, cs.tri_material, cs.materials,
           cam_buf, prm, px, pcs, jit, spp, static_cast<rg_u32>(seed), cs.lights, aimed, em);
  out.device_seconds = cl.run(k, pixels.size());
  std::vector<float> e(8 * pixels.size());
  cl.read(em, e.data(), e.size() * sizeof(float));
  for (std::size_t i = 0; i < pixels.size(); ++i) set(pixels[i], &e[8 * i], &e[8 * i + 4]);
  return out;
}

}  // namespace rg
