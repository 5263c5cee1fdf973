// Reference path tracer driver (see reference.h).
#include "host/reference/path_tracer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "host/base/error.h"
#include "host/base/progress.h"
#include "host/opencl/cl_scene.h"

namespace rg {
namespace {

constexpr int kOutPerPixel = 6;  // cl/pathtrace.cl: 4 terms, total, total squared
constexpr int kSums = 5;         // per half: 4 terms + total

// Samples per pixel per launch: a fixed function of the image size (never of timing),
// so a seed reproduces an image bit for bit. About 1M paths a launch keeps launch
// overhead negligible and a progress update every second or so.
unsigned samples_per_launch(std::size_t pixels) {
  return static_cast<unsigned>(std::clamp<std::size_t>((1u << 20) / pixels, 1, 64));
}

Image to_image(const std::vector<double>& sums, int slot, double scale, int w, int h) {
  Image img(w, h);
  for (std::size_t i = 0; i < img.pixels(); ++i)
    for (int c = 0; c < 3; ++c)
      img.rgb[3 * i + c] = static_cast<float>(sums[(i * kSums + slot) * 3 + c] * scale);
  return img;
}

}  // namespace

ReferenceResult render_reference(const ClContext& cl, const Scene& scene,
                                 const ReferenceOptions& opt) {
  const int w = opt.width > 0 ? opt.width : scene.settings.width;
  const int h = opt.height > 0 ? opt.height : scene.settings.height;
  if (opt.spp < 1) throw Error("--spp must be at least 1");
  const std::size_t px = static_cast<std::size_t>(w) * h;

  ClScene cs(cl, scene);
  ClProgram prog = cl.build("pathtrace.cl");
  ClKernel kernel = make_kernel(prog, "pathtrace");
  RgCamera cam = make_camera(scene.camera, w, h);
  ClMem cam_buf = cl.buffer(sizeof cam, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, &cam);
  ClMem prm_buf = cl.buffer(sizeof(RgTraceParams), CL_MEM_READ_ONLY);
  ClMem out = cl.buffer(px * kOutPerPixel * 4 * sizeof(float), CL_MEM_WRITE_ONLY);
  set_args(kernel, cs.tris, cs.nodes, cs.tri_material, cs.tri_light_pdf, cs.materials, cs.lights,
           cam_buf, prm_buf, out);

  std::vector<float> host(px * kOutPerPixel * 4);
  std::vector<double> half[2] = {std::vector<double>(px * kSums * 3, 0.0),
                                 std::vector<double>(px * kSums * 3, 0.0)};
  std::vector<double> sumsq(px * 3, 0.0);
  unsigned half_spp[2] = {0, 0};

  auto launch = [&](unsigned first, unsigned count, int which) {
    RgTraceParams p{};
    p.seed = opt.seed;
    p.first_sample = first;
    p.samples = count;
    p.max_depth = opt.max_depth;
    p.ray_epsilon = cs.arrays.ray_epsilon;
    p.num_lights = static_cast<int>(cs.arrays.lights.size());
    CL_CHECK(clEnqueueWriteBuffer(cl.queue(), prm_buf.get(), CL_TRUE, 0, sizeof p, &p, 0, nullptr,
                                  nullptr));
    cl.run(kernel, px);
    cl.read(out, host.data(), host.size() * sizeof(float));
    std::vector<double>& acc = half[which];
    for (std::size_t i = 0; i < px; ++i) {
      const float* o = host.data() + i * kOutPerPixel * 4;
      for (int s = 0; s < kSums; ++s)
        for (int c = 0; c < 3; ++c) acc[(i * kSums + s) * 3 + c] += o[s * 4 + c];
      for (int c = 0; c < 3; ++c) sumsq[i * 3 + c] += o[5 * 4 + c];
    }
    half_spp[which] += count;
  };

  ReferenceResult r;
  const unsigned per = samples_per_launch(px);
  Progress bar("reference " + std::to_string(w) + "x" + std::to_string(h), opt.spp, opt.progress);
  auto t0 = std::chrono::steady_clock::now();
  unsigned done = 0;
  std::size_t next_checkpoint = 0;
  auto snapshot = [&] {
    if (next_checkpoint < opt.checkpoints.size() && done >= opt.checkpoints[next_checkpoint] &&
        opt.on_checkpoint) {
      const auto pause = std::chrono::steady_clock::now();
      const double elapsed = std::chrono::duration<double>(pause - t0).count();
      TermImages terms;
      const double inv = 1.0 / done;
      std::vector<double> all(half[0]);
      for (std::size_t i = 0; i < all.size(); ++i) all[i] += half[1][i];
      for (int t = 0; t < RG_NUM_TERMS; ++t) terms[t] = to_image(all, t, inv, w, h);
      opt.on_checkpoint(done, elapsed, terms, to_image(all, 4, inv, w, h));
      while (next_checkpoint < opt.checkpoints.size() && done >= opt.checkpoints[next_checkpoint])
        ++next_checkpoint;
      t0 += std::chrono::steady_clock::now() - pause;  // the snapshot is not the tracer's time
    }
  };
  while (done < opt.spp) {
    if (opt.cancel && opt.cancel->load()) {
      r.cancelled = true;
      break;
    }
    // One launch for each half per round, with disjoint sample indices.
    const unsigned remaining = opt.spp - done;
    const unsigned a = std::min(per, (remaining + 1) / 2);
    launch(done, a, 0);
    done += a;
    snapshot();
    const unsigned b = std::min(a, opt.spp - done);
    if (b > 0) {
      launch(done, b, 1);
      done += b;
      snapshot();
    }
    bar.update(done, std::to_string(done) + " spp");
  }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.spp = done;
  r.samples_per_second = r.seconds > 0 ? static_cast<double>(px) * done / r.seconds : 0.0;
  bar.finish(std::to_string(done) + " spp, " +
             std::to_string(r.samples_per_second / 1e6).substr(0, 5) + " M samples/s");
  if (done == 0) return r;

  std::vector<double> all(half[0]);
  for (std::size_t i = 0; i < all.size(); ++i) all[i] += half[1][i];
  const double inv = 1.0 / done;
  for (int t = 0; t < RG_NUM_TERMS; ++t) r.terms[t] = to_image(all, t, inv, w, h);
  r.total = to_image(all, 4, inv, w, h);
  r.variance = Image(w, h);
  for (std::size_t i = 0; i < px; ++i)
    for (int c = 0; c < 3; ++c) {
      const double m = all[(i * kSums + 4) * 3 + c] * inv;
      const double var =
          done > 1 ? std::max(0.0, sumsq[i * 3 + c] * inv - m * m) * done / (done - 1) : 0.0;
      r.variance.rgb[3 * i + c] = static_cast<float>(var * inv);
    }
  std::size_t bad = 0;
  for (const Image* img : {&r.total, &r.terms[0], &r.terms[1], &r.terms[2], &r.terms[3]})
    for (float v : img->rgb) bad += !std::isfinite(v);
  if (bad)
    throw Error("reference path tracer produced " + std::to_string(bad) + " non-finite values");

  if (half_spp[0] > 0 && half_spp[1] > 0) {
    // relMSE between the halves, normalised by the full mean (the better estimate of
    // the true image), so noise in dark pixels is not overstated.
    const double ia = 1.0 / half_spp[0], ib = 1.0 / half_spp[1];
    auto halves = [&](int slot, const Image& mean) {
      Image a = to_image(half[0], slot, ia, w, h), b = to_image(half[1], slot, ib, w, h);
      double s = 0.0;
      for (std::size_t i = 0; i < a.rgb.size(); ++i) {
        const double d = static_cast<double>(a.rgb[i]) - b.rgb[i];
        s += d * d / (static_cast<double>(mean.rgb[i]) * mean.rgb[i] + 0.01);
      }
      return s / static_cast<double>(a.rgb.size());
    };
    const double na = half_spp[0], nb = half_spp[1];
    r.halves_to_mean = na * nb / ((na + nb) * (na + nb));
    r.halves_relmse = halves(4, r.total);
    for (int t = 0; t < RG_NUM_TERMS; ++t) r.term_halves_relmse[t] = halves(t, r.terms[t]);
  }
  return r;
}

void write_reference(const std::string& dir, const Scene& scene, const ReferenceResult& r,
                     const ReferenceOptions& opt, float exposure) {
  const Metadata meta = {{"scene", scene.name},
                         {"spp", std::to_string(r.spp)},
                         {"seed", std::to_string(opt.seed)},
                         {"method", "reference path tracer"}};
  write_terms(dir, r.terms, r.total, meta, exposure);
  Metadata mv = meta;
  mv["term"] = "variance of the pixel mean (total)";
  write_exr(dir + "/variance.exr", r.variance, mv);

  nlohmann::json j;
  j["scene"] = scene.name;
  j["source"] = scene.source;
  j["method"] = "reference path tracer (cl/pathtrace.cl)";
  j["resolution"] = {r.total.width, r.total.height};
  j["spp"] = r.spp;
  j["seed"] = opt.seed;
  j["max_depth"] = opt.max_depth;
  j["command"] = "rastergi reference " + scene.source + " --spp " + std::to_string(opt.spp) +
                 " --seed " + std::to_string(opt.seed) + " --max-depth " +
                 std::to_string(opt.max_depth) + " --width " + std::to_string(r.total.width) +
                 " --height " + std::to_string(r.total.height) + " -o " + dir;
  j["cancelled"] = r.cancelled;
  j["seconds"] = r.seconds;
  j["samples_per_second"] = r.samples_per_second;
  j["noise"]["halves_relmse_total"] = r.halves_relmse;
  j["noise"]["mean_relmse_total"] = r.mean_relmse();
  for (int t = 0; t < RG_NUM_TERMS; ++t) {
    j["noise"]["halves_relmse"][kTermNames[t]] = r.term_halves_relmse[t];
    j["noise"]["mean_relmse"][kTermNames[t]] = r.term_halves_relmse[t] * r.halves_to_mean;
  }
  write_text(dir + "/reference.json", j.dump(2) + "\n");
}

}  // namespace rg
