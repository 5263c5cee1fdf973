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
#include "host/reference/reference_sums.h"

namespace rg {
namespace {

constexpr int kOutPerPixel = ReferenceSums::kOutPerPixel;
constexpr int kSums = ReferenceSums::kSums;

// The mean of `slot` (0-3 a term, 4 the total) over `half` (-1: both).
Image mean_image(const ReferenceSums& sums, int half, int slot) {
  const unsigned n = half < 0 ? sums.spp() : sums.half_spp(half);
  const double inv = 1.0 / n;
  Image img(sums.width(), sums.height());
  for (std::size_t i = 0; i < img.pixels(); ++i)
    for (int c = 0; c < 3; ++c)
      img.rgb[3 * i + c] = static_cast<float>(sums.sum(half, i, slot, c) * inv);
  return img;
}

}  // namespace

ReferenceTrace trace_reference(const ClContext& cl, const Scene& scene,
                               const ReferenceOptions& opt) {
  const int w = opt.width > 0 ? opt.width : scene.settings.width;
  const int h = opt.height > 0 ? opt.height : scene.settings.height;
  if (opt.spp < 1) throw Error("--spp must be at least 1");
  if (opt.parts < 1 || opt.part >= opt.parts) throw Error("--part must be I/K with 1 <= I <= K");
  const std::size_t px = static_cast<std::size_t>(w) * h;
  const std::vector<Launch> plan = launch_plan(opt.spp, px);
  if (opt.parts > plan.size())
    throw Error("--part: " + std::to_string(opt.spp) + " spp at " + std::to_string(w) + "x" +
                std::to_string(h) + " is " + std::to_string(plan.size()) +
                " launches, fewer than the " + std::to_string(opt.parts) + " parts asked for");
  const LaunchRange range = part_range(plan.size(), opt.part, opt.parts);
  unsigned part_spp = 0;
  for (std::size_t l = range.begin; l < range.end; ++l) part_spp += plan[l].count;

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
  ReferenceTrace r;
  r.sums = ReferenceSums(w, h);
  auto launch = [&](const Launch& l) {
    RgTraceParams p{};
    p.seed = opt.seed;
    p.first_sample = l.first;
    p.samples = l.count;
    p.max_depth = opt.max_depth;
    p.ray_epsilon = cs.arrays.ray_epsilon;
    p.num_lights = static_cast<int>(cs.arrays.lights.size());
    CL_CHECK(clEnqueueWriteBuffer(cl.queue(), prm_buf.get(), CL_TRUE, 0, sizeof p, &p, 0, nullptr,
                                  nullptr));
    cl.run(kernel, px);
    cl.read(out, host.data(), host.size() * sizeof(float));
    r.sums.add(host.data(), l);
  };

  std::string label = "reference " + std::to_string(w) + "x" + std::to_string(h);
  if (opt.parts > 1)
    label += " part " + std::to_string(opt.part + 1) + "/" + std::to_string(opt.parts);
  Progress bar(label, part_spp, opt.progress);
  auto t0 = std::chrono::steady_clock::now();
  std::size_t next_checkpoint = 0;
  auto snapshot = [&] {
    const unsigned done = r.sums.spp();
    if (next_checkpoint < opt.checkpoints.size() && done >= opt.checkpoints[next_checkpoint] &&
        opt.on_checkpoint) {
      const auto pause = std::chrono::steady_clock::now();
      const double elapsed = std::chrono::duration<double>(pause - t0).count();
      TermImages terms;
      for (int t = 0; t < RG_NUM_TERMS; ++t) terms[t] = mean_image(r.sums, -1, t);
      opt.on_checkpoint(done, elapsed, terms, mean_image(r.sums, -1, 4));
      while (next_checkpoint < opt.checkpoints.size() && done >= opt.checkpoints[next_checkpoint])
        ++next_checkpoint;
      t0 += std::chrono::steady_clock::now() - pause;  // the snapshot is not the tracer's time
    }
  };
  for (std::size_t l = range.begin; l < range.end; ++l) {
    if (opt.cancel && opt.cancel->load()) {
      r.cancelled = true;
      break;
    }
    launch(plan[l]);
    snapshot();
    bar.update(r.sums.spp(), std::to_string(r.sums.spp()) + " spp");
  }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.samples_per_second = r.seconds > 0 ? static_cast<double>(px) * r.sums.spp() / r.seconds : 0.0;
  bar.finish(std::to_string(r.sums.spp()) + " spp, " +
             std::to_string(r.samples_per_second / 1e6).substr(0, 5) + " M samples/s");
  return r;
}

ReferenceResult finish_reference(const ReferenceSums& sums) {
  ReferenceResult r;
  r.spp = sums.spp();
  if (r.spp == 0) return r;
  const int w = sums.width(), h = sums.height();
  const unsigned done = r.spp;
  const double inv = 1.0 / done;
  for (int t = 0; t < RG_NUM_TERMS; ++t) r.terms[t] = mean_image(sums, -1, t);
  r.total = mean_image(sums, -1, 4);
  r.variance = Image(w, h);
  for (std::size_t i = 0; i < sums.pixels(); ++i)
    for (int c = 0; c < 3; ++c) {
      const double m = sums.sum(-1, i, 4, c) * inv;
      const double var =
          done > 1 ? std::max(0.0, sums.sum_sq(i, c) * inv - m * m) * done / (done - 1) : 0.0;
      r.variance.rgb[3 * i + c] = static_cast<float>(var * inv);
    }
  std::size_t bad = 0;
  for (const Image* img : {&r.total, &r.terms[0], &r.terms[1], &r.terms[2], &r.terms[3]})
    for (float v : img->rgb) bad += !std::isfinite(v);
  if (bad)
    throw Error("reference path tracer produced " + std::to_string(bad) + " non-finite values");

  if (sums.half_spp(0) > 0 && sums.half_spp(1) > 0) {
    // relMSE between the halves, normalised by the full mean (the better estimate of
    // the true image), so noise in dark pixels is not overstated.
    auto halves = [&](int slot, const Image& mean) {
      Image a = mean_image(sums, 0, slot), b = mean_image(sums, 1, slot);
      double s = 0.0;
      for (std::size_t i = 0; i < a.rgb.size(); ++i) {
        const double d = static_cast<double>(a.rgb[i]) - b.rgb[i];
        s += d * d / (static_cast<double>(mean.rgb[i]) * mean.rgb[i] + 0.01);
      }
      return s / static_cast<double>(a.rgb.size());
    };
    const double na = sums.half_spp(0), nb = sums.half_spp(1);
    r.halves_to_mean = na * nb / ((na + nb) * (na + nb));
    r.halves_relmse = halves(4, r.total);
    for (int t = 0; t < RG_NUM_TERMS; ++t) r.term_halves_relmse[t] = halves(t, r.terms[t]);
  }
  return r;
}

ReferenceResult render_reference(const ClContext& cl, const Scene& scene,
                                 const ReferenceOptions& opt) {
  if (opt.parts != 1) throw Error("internal error: render_reference renders whole runs");
  const ReferenceTrace t = trace_reference(cl, scene, opt);
  ReferenceResult r = finish_reference(t.sums);
  r.cancelled = t.cancelled;
  r.seconds = t.seconds;
  r.samples_per_second = t.samples_per_second;
  return r;
}

void write_reference(const std::string& dir, const std::string& scene_name,
                     const std::string& source, const ReferenceResult& r,
                     const ReferenceOptions& opt, float exposure, unsigned parts) {
  const Metadata meta = {{"scene", scene_name},
                         {"spp", std::to_string(r.spp)},
                         {"seed", std::to_string(opt.seed)},
                         {"method", "reference path tracer"}};
  write_terms(dir, r.terms, r.total, meta, exposure);
  Metadata mv = meta;
  mv["term"] = "variance of the pixel mean (total)";
  write_exr(dir + "/variance.exr", r.variance, mv);

  nlohmann::json j;
  j["scene"] = scene_name;
  j["source"] = source;
  j["method"] = "reference path tracer (cl/pathtrace.cl)";
  j["resolution"] = {r.total.width, r.total.height};
  j["spp"] = r.spp;
  j["seed"] = opt.seed;
  j["max_depth"] = opt.max_depth;
  // The single run's command: K parts merged give its bits.
  j["command"] = "rastergi reference " + source + " --spp " + std::to_string(opt.spp) + " --seed " +
                 std::to_string(opt.seed) + " --max-depth " + std::to_string(opt.max_depth) +
                 " --width " + std::to_string(r.total.width) + " --height " +
                 std::to_string(r.total.height) + " -o " + dir;
  if (parts > 1) j["parts"] = parts;  // `seconds`: theirs, summed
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
