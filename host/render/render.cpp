// The render's stages in order, each timed on the host and device clocks, and the
// composite of the four terms.
#include "host/render/render.h"

#include <chrono>
#include <exception>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <optional>
#include <thread>

#include "host/base/error.h"
#include "host/base/output.h"
#include "host/base/progress.h"
#include "host/base/trace.h"
#include "host/opencl/cl_scene.h"
#include "host/stages/direct/direct_light.h"
#include "host/stages/direct/light_samples.h"
#include "host/stages/gather/final_gather.h"
#include "host/stages/gather/gather_directions.h"
#include "host/stages/photons/irradiance_lattice.h"
#include "host/stages/photons/photon_density.h"
#include "host/stages/primary/gbuffer_pass.h"
#include "host/stages/primary/selective_aa.h"
#include "vk/scene_geometry.h"

namespace rg {
namespace {

using Clock = std::chrono::steady_clock;

class StageClock {
 public:
  explicit StageClock(std::vector<StageTime>& out, bool verbose) : out_(out), verbose_(verbose) {}
  void begin(const std::string& name) {
    name_ = name;
    if (verbose_) std::fprintf(stderr, "rastergi: %s ...\n", name.c_str());
    t0_ = Clock::now();
    scope_.emplace(name);
  }
  void end(double device_seconds) {
    scope_.reset();
    out_.push_back(
        {name_, std::chrono::duration<double>(Clock::now() - t0_).count(), device_seconds});
  }

 private:
  std::vector<StageTime>& out_;
  bool verbose_;
  std::string name_;
  Clock::time_point t0_;
  std::optional<trace::Scope> scope_;
};

std::vector<RgQuery> queries_of(const std::vector<RgGatherPoint>& pts) {
  std::vector<RgQuery> q(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) {
    for (int c = 0; c < 3; ++c) {
      q[i].pos[c] = pts[i].pos[c];
      q[i].normal[c] = pts[i].normal[c];
    }
  }
  return q;
}

// Adds weight * albedo / pi * E of every gather point to its pixel.
void splat(Image& img, const std::vector<RgGatherPoint>& pts, const std::vector<float>& e) {
  const float inv_pi = std::numbers::inv_pi_v<float>;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const RgGatherPoint& g = pts[i];
    float* px = img.rgb.data() + 3 * static_cast<std::size_t>(g.pixel);
    for (int c = 0; c < 3; ++c) px[c] += g.weight[c] * g.albedo[c] * inv_pi * e[3 * i + c];
  }
}

}  // namespace

RenderResult render(vk::Context& vk, const ClContext& cl, const Scene& scene,
                    const RenderOptions& o) {
  const auto start = Clock::now();
  const int w = o.width ? o.width : scene.settings.width;
  const int h = o.height ? o.height : scene.settings.height;
  if (w < 1 || h < 1) throw Error("image size must be at least 1x1");
  if (o.spp < 1) throw Error("--spp must be at least 1");
  RenderResult r;
  for (Image& t : r.terms) t = Image(w, h);
  StageClock clock(r.stages, o.progress);

  clock.begin("scene upload");
  ClScene cs(cl, scene);
  clock.end(0.0);

  clock.begin("photon maps");
  PhotonSettings ps = o.photons;
  ps.seed = o.seed;
  PhotonMaps maps = trace_photon_maps(cl, cs, scene, ps);
  r.global_photons = maps.global.size();
  r.caustic_photons = maps.caustic.size();
  clock.end(maps.global_stats.trace_seconds + maps.caustic_stats.trace_seconds);

  // What the final gather reads: the outgoing radiance albedo/pi * E of every diffuse
  // surface, E from the global map (every photon: light reaching a surface by any
  // path) precomputed on a lattice over the model.
  clock.begin("irradiance on the model");
  IrradianceLattice lattice;
  const DensityGeometry geometry = density_geometry(scene, cs.arrays, maps.back_lit);
  {
    PhotonDensity global_map(cl, maps.global, &geometry);
    DensitySettings d;
    d.k = o.k_irradiance;
    d.max_radius = 0.05f * glm::length(scene.bounds_max() - scene.bounds_min());
    LatticeSettings ls;
    ls.spacing = o.irradiance_spacing;
    ls.photons_per_sample = o.photons_per_sample;
    ls.inset = kInsetRayEpsilons * cs.arrays.ray_epsilon;
    // The final gather reads the whole lattice (RGB floats) through one storage buffer.
    ls.max_samples = vk.properties().limits.maxStorageBufferRange / (3 * sizeof(float));
    lattice = precompute_irradiance(scene, global_map, maps.global.size(), d, ls, maps.back_lit);
  }
  r.irradiance_samples = lattice.samples();
  clock.end(lattice.seconds);

  clock.begin("G-buffer");
  // The passes' sub-pixel positions and, after them in the same sequence, the extra
  // samples of the pixels that alias: together a well-spread set in those pixels.
  const std::vector<float> all_jitter = pixel_jitter(o.spp + o.aa.extra, o.seed);
  const std::vector<float> jitter(all_jitter.begin(), all_jitter.begin() + 2 * o.spp);
  const std::vector<float> extra_jitter(all_jitter.begin() + 2 * o.spp, all_jitter.end());
  std::vector<RgPrimaryHit> texels;
  double gbuf_dev = 0.0;
  const vk::SceneGeometry vk_scene(vk, scene.triangles);
  {
    GBufferPass gbuf(vk, vk_scene);
    const RgCamera cam = make_camera(scene.camera, w, h);
    texels.reserve(static_cast<std::size_t>(w) * h * o.spp);
    for (unsigned s = 0; s < o.spp; ++s) {
      const std::vector<RgPrimaryHit> t = gbuf.render(cam, jitter[2 * s], jitter[2 * s + 1]);
      texels.insert(texels.end(), t.begin(), t.end());
      gbuf_dev += gbuf.last_device_seconds();
    }
  }
  clock.end(gbuf_dev);

  clock.begin("selective AA");
  const std::vector<std::uint8_t> mask = discontinuity_mask(
      scene, std::vector<RgPrimaryHit>(texels.begin(), texels.begin() + std::ptrdiff_t(w) * h), w,
      h, o.aa);
  const std::vector<RgCameraSample> samples = camera_samples(jitter, extra_jitter, mask, w, h);
  double aa_dev = 0.0;
  {
    const std::vector<RgCameraSample> extra(samples.begin() + std::ptrdiff_t(texels.size()),
                                            samples.end());
    const std::vector<RgPrimaryHit> hits = primary_hits(cl, cs, scene, extra, w, h, &aa_dev);
    texels.insert(texels.end(), hits.begin(), hits.end());
  }
  for (std::uint8_t m : mask) r.aa_pixels += m;
  r.aa_mask = mask;
  clock.end(aa_dev);

  clock.begin("gather points");
  GatherSet gs = make_gather_points(cl, cs, scene, texels, samples, w, h, o.gather);
  r.terms[RG_TERM_EMITTED] = std::move(gs.emitted);
  r.gather_points = gs.points.size();
  clock.end(gs.count_seconds + gs.write_seconds);
  const std::vector<RgQuery> queries = queries_of(gs.points);

  // Caustics on their own thread and OpenCL context (so their own queue) while Vulkan
  // renders the direct light; joined before the composite. --serial runs it after.
  std::vector<float> caustic_e;
  double caustic_dev = 0.0;
  StageTime caustic_time{"caustics", 0.0, 0.0};
  std::exception_ptr caustic_error;
  auto caustics = [&] {
    try {
      const auto t0 = Clock::now();
      if (!o.serial) trace::set_thread_name("caustics");
      trace::Scope scope("caustics");
      if (maps.has_caustic_map) {
        ClContext ccl(
            ClOptions{std::to_string(cl.info().platform) + ":" + std::to_string(cl.info().device),
                      "OpenCL queue (caustics)"});
        DensitySettings d;
        d.k = o.k_caustic;
        d.cone = true;
        d.max_radius = 0.02f * glm::length(scene.bounds_max() - scene.bounds_min());
        // The aimed photons and the global pass's caustic photons, each estimated on
        // its own (photon_map.h says why) and summed.
        for (const std::vector<RgPhoton>* set : {&maps.caustic, &maps.caustic_via_diffuse}) {
          if (set->empty()) continue;
          PhotonDensity caustic_map(ccl, *set, &geometry);
          DensityResult e = caustic_map.estimate(queries, d);
          if (caustic_e.empty()) caustic_e.assign(e.irradiance.size(), 0.0f);
          for (std::size_t i = 0; i < caustic_e.size(); ++i) caustic_e[i] += e.irradiance[i];
          caustic_dev += e.kernel_seconds;
        }
      }
      caustic_time.host_seconds = std::chrono::duration<double>(Clock::now() - t0).count();
      caustic_time.device_seconds = caustic_dev;
    } catch (...) {
      caustic_error = std::current_exception();
    }
  };
  const auto overlap_start = Clock::now();
  std::thread caustic_thread;
  if (!o.serial) caustic_thread = std::thread(caustics);

  clock.begin("direct light (shadow maps)");
  const std::vector<RgLightSample> ls = light_samples(scene, cs.arrays, o.light_samples, o.seed);
  r.light_samples = ls.size();
  {
    DirectLightSettings dls;
    dls.shadow_res = o.shadow_res;
    DirectLight direct(vk, vk_scene, dls);
    Progress bar("shadow maps", static_cast<double>(ls.size()), o.progress);
    const std::vector<float> e =
        direct.irradiance(gs.points, ls, [&](uint32_t done, uint32_t) { bar.update(done); });
    bar.finish();
    splat(r.terms[RG_TERM_DIRECT], gs.points, e);
    clock.end(direct.last_device_seconds());
  }

  {
    const char* method = o.gather_method == GatherMethod::lists ? "lists" : "peel";
    clock.begin(std::string("final gather (") + method + ")");
    std::vector<float> albedo(3 * scene.triangles.size(), 0.0f);
    for (std::size_t t = 0; t < scene.triangles.size(); ++t) {
      const RgMaterial& m = scene.materials[scene.tri_material[t]];
      if (m.type == RG_MAT_DIFFUSE)
        for (int c = 0; c < 3; ++c) albedo[3 * t + c] = m.color[c];
    }
    FinalGatherSettings fs;
    fs.res = o.gather_res;
    fs.method = o.gather_method;
    const GatherShading shading{albedo, lattice.tri_first, lattice.tri_level,
                                lattice.tri_back_first, lattice.irradiance};
    FinalGather gather(vk, vk_scene, shading, fs);
    const std::vector<GatherDirection> dirs = gather_directions(o.directions, o.seed);
    Progress bar("final gather", static_cast<double>(dirs.size()), o.progress);
    const std::vector<float> e =
        gather.irradiance(gs.points, dirs, [&](uint32_t done, uint32_t) { bar.update(done); });
    bar.finish();
    splat(r.terms[RG_TERM_INDIRECT], gs.points, e);
    r.gather_layers = gather.last_layers();
    r.gather_peak_bytes = gather.last_peak_bytes();
    clock.end(gather.last_device_seconds());
  }

  if (o.serial) {
    caustics();
  } else {
    caustic_thread.join();
  }
  r.overlap_seconds = std::chrono::duration<double>(Clock::now() - overlap_start).count();
  if (caustic_error) std::rethrow_exception(caustic_error);
  if (!caustic_e.empty()) splat(r.terms[RG_TERM_CAUSTIC], gs.points, caustic_e);
  r.stages.push_back(caustic_time);

  clock.begin("composite");
  r.points = std::move(gs.points);
  r.total = Image(w, h);
  for (const Image& t : r.terms)
    for (std::size_t i = 0; i < t.rgb.size(); ++i) r.total.rgb[i] += t.rgb[i];
  for (float v : r.total.rgb)
    if (!std::isfinite(v)) throw Error("internal error: the render produced NaN or Inf");
  clock.end(0.0);
  r.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return r;
}

void write_render(const std::string& dir, const Scene& scene, const RenderResult& r,
                  const RenderOptions& o, const std::string& command, float exposure) {
  write_terms(dir, r.terms, r.total, {{"scene", scene.name}, {"method", "rastergi render"}},
              exposure);
  nlohmann::json j;
  j["scene"] = scene.name;
  j["source"] = scene.source;
  j["command"] = command;
  j["resolution"] = {r.total.width, r.total.height};
  j["spp"] = o.spp;
  j["light_samples"] = r.light_samples;
  j["shadow_res"] = o.shadow_res;
  j["photons"] = {{"global_emitted", o.photons.global_photons},
                  {"caustic_emitted", o.photons.caustic_photons},
                  {"global_stored", r.global_photons},
                  {"caustic_stored", r.caustic_photons}};
  j["irradiance_samples"] = r.irradiance_samples;
  j["final_gather"] = {{"method", o.gather_method == GatherMethod::lists ? "lists" : "peel"},
                       {"directions", o.directions},
                       {"resolution", o.gather_res},
                       {"layers", r.gather_layers},
                       {"peak_bytes", r.gather_peak_bytes}};
  j["aa"] = {{"extra_samples", o.aa.extra}, {"pixels", r.aa_pixels}};
  j["serial"] = o.serial;
  j["overlap_seconds"] = r.overlap_seconds;
  j["seed"] = o.seed;
  j["gather_points"] = r.gather_points;
  j["seconds"] = r.seconds;
  for (const StageTime& s : r.stages)
    j["stages"].push_back(
        {{"name", s.name}, {"host_seconds", s.host_seconds}, {"device_seconds", s.device_seconds}});
  write_text(dir + "/render.json", j.dump(2) + "\n");
}

}  // namespace rg
