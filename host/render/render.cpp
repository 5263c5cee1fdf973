// The render's stages in order, each timed on the host and device clocks, and the
// composite of the four terms. Each stage function below only calls its stage and
// hands the next one plain arrays; render() is the list of them.
#include "host/render/render.h"

#include <chrono>
#include <future>
#include <nlohmann/json.hpp>
#include <numbers>

#include "host/base/error.h"
#include "host/base/progress.h"
#include "host/base/trace.h"
#include "host/opencl/cl_scene.h"
#include "host/render/stage_clock.h"
#include "host/stages/direct/direct_light.h"
#include "host/stages/direct/light_samples.h"
#include "host/stages/gather/gather_directions.h"
#include "host/stages/photons/photon_stage.h"
#include "host/stages/primary/emitter_images.h"
#include "host/stages/primary/gbuffer_pass.h"
#include "vk/scene_geometry.h"

namespace rg {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// The camera samples and the first surface each one sees.
struct Primary {
  std::vector<float> jitter;            // the G-buffer passes' sub-pixel positions
  std::vector<RgPrimaryHit> hits;       // per camera sample
  std::vector<RgCameraSample> samples;  // the G-buffer's texels, then the traced ones
  std::vector<std::uint8_t> aa_mask;
  double device_seconds = 0.0;
};

// The photon stage's settings as the render runs it: the lattice the final gather reads
// must fit one storage buffer of the Vulkan device (RGB floats), and need be no finer
// than the image's pixels (lattice_spacing_floor).
PhotonStageSettings photon_settings(const RenderOptions& o, const vk::Context& vk,
                                    const Scene& scene, int height) {
  PhotonStageSettings s = o.photons;
  s.max_lattice_samples = vk.properties().limits.maxStorageBufferRange / (3 * sizeof(float));
  s.min_lattice_spacing = lattice_spacing_floor(scene, height);
  return s;
}

// G-buffer: one pass a sub-pixel position (pass_jitter).
Primary gbuffer_stage(vk::Context& vk, const vk::SceneGeometry& geometry, const Scene& scene, int w,
                      int h, const RenderOptions& o) {
  Primary p;
  p.jitter = pass_jitter(o.spp, o.seed);
  GBufferPass gbuf(vk, geometry);
  const RgCamera cam = make_camera(scene.camera, w, h);
  p.hits.reserve(static_cast<std::size_t>(w) * h * o.spp);
  for (unsigned s = 0; s < o.spp; ++s) {
    const std::vector<RgPrimaryHit> t = gbuf.render(cam, p.jitter[2 * s], p.jitter[2 * s + 1]);
    p.hits.insert(p.hits.end(), t.begin(), t.end());
    p.device_seconds += gbuf.last_device_seconds();
  }
  return p;
}

// Selective AA: the pixels the first pass shows aliasing get extra samples, and all
// their samples are traced as OpenCL primary rays (camera_samples); the G-buffer's hits
// are kept for the other pixels.
double aa_stage(const ClContext& cl, const ClScene& cs, const Scene& scene, int w, int h,
                const RenderOptions& o, Primary& p) {
  const std::size_t pixels = static_cast<std::size_t>(w) * h;
  p.aa_mask = discontinuity_mask(
      scene, std::vector<RgPrimaryHit>(p.hits.begin(), p.hits.begin() + std::ptrdiff_t(pixels)), w,
      h, o.aa);
  std::size_t kept = 0;
  p.samples = camera_samples(p.jitter, o.aa.extra, p.aa_mask, w, h, o.seed, kept);
  if (kept == p.hits.size()) return 0.0;  // no pixel traced
  std::vector<RgPrimaryHit> hits;
  hits.reserve(p.samples.size());
  for (std::size_t i = 0; i < p.hits.size(); ++i)
    if (o.aa.extra == 0 || !p.aa_mask[i % pixels]) hits.push_back(p.hits[i]);
  if (hits.size() != kept) throw Error("internal error: the G-buffer's samples miscounted");
  const std::vector<RgCameraSample> traced(p.samples.begin() + std::ptrdiff_t(kept),
                                           p.samples.end());
  double seconds = 0.0;
  const std::vector<RgPrimaryHit> t = primary_hits(cl, cs, scene, traced, w, h, &seconds);
  hits.insert(hits.end(), t.begin(), t.end());
  p.hits = std::move(hits);
  return seconds;
}

// Caustics on a thread of their own with their own OpenCL context (so their own queue)
// while Vulkan renders; with `serial`, when waited for, after the Vulkan passes.
std::future<CausticEstimate> start_caustics(const ClContext& cl, const PhotonStage& photons,
                                            const std::vector<RgGatherPoint>& points, bool serial,
                                            StageTime& time) {
  auto task = [&cl, &photons, &points, serial, &time] {
    const auto t0 = Clock::now();
    if (!serial) trace::set_thread_name("caustics");
    trace::Scope scope("caustics");
    CausticEstimate e;
    if (photons.maps.has_caustic_map) {
      const ClContext own(
          ClOptions{std::to_string(cl.info().platform) + ":" + std::to_string(cl.info().device),
                    "OpenCL queue (caustics)"});
      e = caustic_irradiance(own, photons, points);
    }
    time = {"caustics", seconds_since(t0), e.device_seconds};
    return e;
  };
  return std::async(serial ? std::launch::deferred : std::launch::async, task);
}

// A stage's irradiance at the gather points (RGB) with its noise (render_error.h).
struct PointEstimate {
  std::vector<float> value, noise;
};

// Direct light: one shadow map a light sample, for the shadowed share of the emitters'
// exact irradiance while there are no more emissive triangles than samples (then the
// per-point sum over them costs less than the sample loop).
PointEstimate direct_stage(vk::Context& vk, const vk::SceneGeometry& geometry, const Scene& scene,
                           const SceneArrays& arrays, const std::vector<RgGatherPoint>& points,
                           const RenderOptions& o, RenderResult& r, double& device_seconds) {
  const std::vector<RgLightSample> ls = light_samples(scene, arrays, o.light_samples, o.seed);
  r.light_samples = ls.size();
  const std::vector<DirectEmitter> emitters = direct_emitters(scene, arrays, o.light_samples);
  r.direct_exact_emitters = emitters.size();
  DirectLight direct(vk, geometry, DirectLightSettings{.shadow_res = o.shadow_res});
  Progress bar("shadow maps", static_cast<double>(ls.size()), o.progress);
  PointEstimate e;
  e.value =
      direct.irradiance(points, ls, emitters, [&](uint32_t done, uint32_t) { bar.update(done); });
  e.noise = direct.last_noise();
  bar.finish();
  device_seconds = direct.last_device_seconds();
  return e;
}

// The final gather over the lattice.
PointEstimate gather_stage(vk::Context& vk, const vk::SceneGeometry& geometry, const Scene& scene,
                           const IrradianceLattice& lattice,
                           const std::vector<RgGatherPoint>& points, const RenderOptions& o,
                           RenderResult& r, double& device_seconds) {
  const std::vector<float> albedo = scene.diffuse_albedo();
  const GatherShading shading{albedo, lattice.tri_first, lattice.tri_level, lattice.tri_back_first,
                              lattice.irradiance};
  FinalGather gather(vk, geometry, shading,
                     FinalGatherSettings{.res = o.gather_res, .method = o.gather_method});
  const std::vector<GatherDirection> dirs = gather_directions(o.directions, o.seed);
  const unsigned pilot = cache_runs(o.gather_cache, dirs.size()) && !points.empty()
                             ? std::max(o.gather_cache.pilot_directions, 1u)
                             : 0u;
  Progress bar("final gather", static_cast<double>(dirs.size() + pilot), o.progress);
  CachedIrradiance c = cached_irradiance(gather, points, dirs, o.gather_cache, o.seed,
                                         [&](uint32_t done, uint32_t) { bar.update(done); });
  bar.finish();
  r.gather_layers = c.layers;
  r.gather_peak_bytes = c.peak_bytes;
  r.gather_records = c.records;
  device_seconds = c.device_seconds;
  return {std::move(c.irradiance), std::move(c.noise)};
}

// Adds weight * albedo / pi * E of every gather point to its pixel, each point's share
// times scale[i] if given.
Image splat(int w, int h, const std::vector<RgGatherPoint>& pts, const std::vector<float>& e,
            const std::vector<float>* scale = nullptr) {
  Image img(w, h);
  const float inv_pi = std::numbers::inv_pi_v<float>;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const RgGatherPoint& g = pts[i];
    const float f = scale ? (*scale)[i] : 1.0f;
    float* px = img.rgb.data() + 3 * static_cast<std::size_t>(g.pixel);
    for (int c = 0; c < 3; ++c) px[c] += f * g.weight[c] * g.albedo[c] * inv_pi * e[3 * i + c];
  }
  return img;
}

// The term's image and its noise's (the same linear map of the points' values), from the
// stage's halves and from the pixel samples' (pixel_factors: pixel_half_factors()).
void splat(RenderResult& r, int term, const std::vector<RgGatherPoint>& pts,
           const std::vector<float>& pixel_factors, const PointEstimate& e) {
  const int w = r.total.width, h = r.total.height;
  r.terms[term] = splat(w, h, pts, e.value);
  r.noise.stages[term] = splat(w, h, pts, e.noise);
  r.noise.pixels[term] = splat(w, h, pts, e.value, &pixel_factors);
}

}  // namespace

RenderResult render(vk::Context& vk, const ClContext& cl, const Scene& scene,
                    const RenderOptions& o, RenderReuse* reuse) {
  const auto start = Clock::now();
  const int w = o.width ? o.width : scene.settings.width;
  const int h = o.height ? o.height : scene.settings.height;
  if (w < 1 || h < 1) throw Error("image size must be at least 1x1");
  if (o.spp < 1) throw Error("--spp must be at least 1");
  check_cache_accuracy(o.gather_cache.accuracy);
  RenderResult r;
  for (Image& t : r.terms) t = Image(w, h);
  r.total = Image(w, h);
  StageClock clock(r.stages, o.progress);
  double dev = 0.0;

  clock.begin("scene upload");
  const ClScene cs(cl, scene);
  clock.end(0.0);

  clock.begin("photon maps");
  const PhotonStageSettings ps = photon_settings(o, vk, scene, h);
  PhotonStage photons = trace_photons(cl, cs, scene, ps, o.seed);
  r.global_photons = photons.maps.global.size();
  r.caustic_photons = photons.maps.caustic.size();
  r.photon_budget = photons.budget;
  clock.end(photons.maps.global_stats.trace_seconds + photons.maps.caustic_stats.trace_seconds);

  // What the final gather reads: the outgoing radiance albedo/pi * E of every diffuse
  // surface, E from the global map (every photon: light reaching a surface by any
  // path) precomputed on a lattice over the model.
  clock.begin("irradiance on the model");
  precompute_lattice(cl, cs, scene, ps, photons);
  r.irradiance_samples = photons.lattice.samples();
  r.irradiance_estimates = photons.lattice.estimates;
  r.irradiance_spacing = photons.lattice.spacing;
  r.irradiance_range_count = photons.lattice.range_count;
  clock.end(photons.lattice.seconds);

  clock.begin("G-buffer");
  const vk::SceneGeometry vk_scene(vk, scene.triangles, scene.emitter_flags());
  Primary primary = gbuffer_stage(vk, vk_scene, scene, w, h, o);
  clock.end(primary.device_seconds);

  clock.begin("selective AA");
  dev = aa_stage(cl, cs, scene, w, h, o, primary);
  for (std::uint8_t m : primary.aa_mask) r.aa_pixels += m;
  r.aa_mask = primary.aa_mask;
  clock.end(dev);

  clock.begin("gather points");
  GatherSet gs = make_gather_points(cl, cs, scene, primary.hits, primary.samples, w, h, o.gather);
  r.gather_points = gs.points.size();
  r.aovs = first_hit_aovs(scene, primary.hits, primary.samples, w, h);
  const std::vector<float> pixel_factors = pixel_half_factors(
      primary.samples, gs.first_point, gs.points.size(), static_cast<std::size_t>(w) * h);
  clock.end(gs.count_seconds + gs.write_seconds);

  // The emitted term: lights seen directly or in one reflection exactly per pixel, the
  // rest of the specular chains at many sub-pixel samples.
  clock.begin("emitted");
  const EmitterImages ei =
      emitter_images(cl, cs, scene, w, h, o.seed, {.reflections = o.gather.max_depth > 0});
  const bool reusable = reuse && reuse->scene == &scene && reuse->width == w &&
                        reuse->height == h && reuse->seed == o.seed && reuse->gather == o.gather &&
                        !reuse->chains.sampled.empty();
  ChainEmission ce = chain_emission(cl, cs, scene, primary.hits, primary.samples, w, h, o.gather,
                                    o.seed, reusable ? &reuse->chains : nullptr);
  r.terms[RG_TERM_EMITTED] = ei.emitted;
  for (std::size_t i = 0; i < ce.emitted.rgb.size(); ++i)
    r.terms[RG_TERM_EMITTED].rgb[i] += ce.emitted.rgb[i];
  r.noise.stages[RG_TERM_EMITTED] = ce.noise;  // the emitters' images are exact
  r.emitter_pieces = ei.pieces;
  r.chain_emission_pixels = ce.pixels;
  r.chain_emission_reused = ce.reused;
  clock.end(ei.device_seconds + ce.device_seconds);
  if (reuse) *reuse = {&scene, w, h, o.seed, o.gather, std::move(ce)};

  const auto overlap_start = Clock::now();
  StageTime caustic_time;
  std::future<CausticEstimate> caustics =
      start_caustics(cl, photons, gs.points, o.serial, caustic_time);

  clock.begin("direct light (shadow maps)");
  splat(r, RG_TERM_DIRECT, gs.points, pixel_factors,
        direct_stage(vk, vk_scene, scene, cs.arrays, gs.points, o, r, dev));
  clock.end(dev);

  clock.begin(std::string("final gather (") + gather_method_name(o.gather_method) + ")");
  splat(r, RG_TERM_INDIRECT, gs.points, pixel_factors,
        gather_stage(vk, vk_scene, scene, photons.lattice, gs.points, o, r, dev));
  clock.end(dev);

  CausticEstimate caustic = caustics.get();  // runs it now with --serial; rethrows
  r.overlap_seconds = seconds_since(overlap_start);
  if (!caustic.irradiance.empty()) {
    r.noise.blur = splat(w, h, gs.points, caustic.blur);
    r.noise.blur_noise = splat(w, h, gs.points, caustic.blur_noise);
    splat(r, RG_TERM_CAUSTIC, gs.points, pixel_factors,
          {std::move(caustic.irradiance), std::move(caustic.noise)});
  }
  r.stages.push_back(caustic_time);

  clock.begin("composite");
  r.points = std::move(gs.points);
  for (const Image& t : r.terms)
    for (std::size_t i = 0; i < t.rgb.size(); ++i) r.total.rgb[i] += t.rgb[i];
  for (float v : r.total.rgb)
    if (!std::isfinite(v)) throw Error("internal error: the render produced NaN or Inf");
  r.error_estimate = estimate_error(r.terms, r.total, r.noise);
  clock.end(0.0);
  r.seconds = seconds_since(start);
  return r;
}

void write_render(const std::string& dir, const Scene& scene, const RenderResult& r,
                  const RenderOptions& o, const std::string& command, float exposure,
                  const nlohmann::json* extra) {
  const Metadata meta = {{"scene", scene.name}, {"method", "rastergi render"}};
  write_terms(dir, r.terms, r.total, meta, exposure);
  const std::pair<const char*, const Image*> aovs[] = {
      {"albedo", &r.aovs.albedo}, {"normal", &r.aovs.normal}, {"depth", &r.aovs.depth}};
  for (const auto& [name, img] : aovs) {
    Metadata m = meta;
    m["aov"] = name;
    write_exr(dir + "/" + name + ".exr", *img, m);
  }
  nlohmann::json j;
  j["scene"] = scene.name;
  j["source"] = scene.source;
  j["command"] = command;
  j["resolution"] = {r.total.width, r.total.height};
  j["spp"] = o.spp;
  j["light_samples"] = r.light_samples;
  j["direct_exact_emitters"] = r.direct_exact_emitters;
  j["shadow_res"] = o.shadow_res;
  j["photons"] = {{"global_emitted", r.photon_budget.global_photons},
                  {"caustic_emitted", r.photon_budget.caustic_photons},
                  {"planned", r.photon_budget.summary},
                  {"global_stored", r.global_photons},
                  {"caustic_stored", r.caustic_photons},
                  {"k", o.photons.k_global},
                  {"caustic_k", o.photons.k_caustic},
                  {"irradiance_count", o.photons.irradiance_count},
                  {"irradiance_spacing", o.photons.lattice_spacing}};
  j["irradiance_samples"] = r.irradiance_samples;
  j["irradiance_estimates"] = r.irradiance_estimates;
  j["irradiance_range_count"] = r.irradiance_range_count;
  j["irradiance_lattice_spacing"] = r.irradiance_spacing;
  j["final_gather"] = {
      {"method", gather_method_name(o.gather_method)},
      {"cache_accuracy", o.gather_cache.accuracy},
      {"cache_pilot_directions", o.gather_cache.pilot_directions},
      {"cache_ran", cache_runs(o.gather_cache, o.directions) && r.gather_points > 0},
      {"records", r.gather_records},
      {"directions", o.directions},
      {"resolution", o.gather_res},
      {"layers", r.gather_layers},
      {"peak_bytes", r.gather_peak_bytes}};
  j["aa"] = {{"extra_samples", o.aa.extra}, {"pixels", r.aa_pixels}};
  j["serial"] = o.serial;
  j["overlap_seconds"] = r.overlap_seconds;
  j["seed"] = o.seed;
  j["gather_points"] = r.gather_points;
  j["emitted"] = {{"emitter_pieces", r.emitter_pieces},
                  {"chain_pixels", r.chain_emission_pixels},
                  {"chain_pixels_reused", r.chain_emission_reused},
                  {"chain_samples", o.gather.emission_samples}};
  nlohmann::json est;
  for (std::size_t t = 0; t < kTermNames.size(); ++t)
    est[kTermNames[t]] = r.error_estimate.terms[t];
  est["total"] = r.error_estimate.total;
  est["total_from_stages"] = r.error_estimate.stages;
  est["total_from_pixels"] = r.error_estimate.pixels;
  est["total_from_caustic_blur"] = r.error_estimate.blur;
  est["what"] =
      "relMSE of the noise, from halves of each stage's samples and of the pixel samples, "
      "and of the caustic estimates' blur, from two radii (render_error.h); the other "
      "biases are not in it";
  j["error_estimate"] = est;
  j["seconds"] = r.seconds;
  for (const StageTime& s : r.stages)
    j["stages"].push_back(
        {{"name", s.name}, {"host_seconds", s.host_seconds}, {"device_seconds", s.device_seconds}});
  if (extra)
    for (const auto& [key, value] : extra->items()) j[key] = value;
  write_text(dir + "/render.json", j.dump(2) + "\n");
}

}  // namespace rg
