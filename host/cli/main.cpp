// rastergi command line: render, bench, reference, photons, compare, devices.
#include <CLI/CLI.hpp>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <thread>

#include "bench/harness/bench.h"
#include "bench/harness/scaling.h"
#include "bench/harness/subprocess.h"
#include "bench/harness/sweep.h"
#include "host/base/error.h"
#include "host/base/image.h"
#include "host/base/metrics.h"
#include "host/opencl/cl_context.h"
#include "host/reference/path_tracer.h"
#include "host/render/render.h"
#include "host/scene/scene.h"
#include "host/stages/photons/photon_stage.h"
#include "vk/context.h"

namespace {

std::atomic<bool> g_cancel{false};
std::atomic<long long> g_first_sigint_ns{0};

long long monotonic_ns() {
  timespec t{};
  clock_gettime(CLOCK_MONOTONIC, &t);  // async-signal-safe
  return static_cast<long long>(t.tv_sec) * 1000000000LL + t.tv_nsec;
}

// The first Ctrl-C asks the render to stop after its current launch and write what it
// has; a second one, later than 0.5 s, exits at once. (One Ctrl-C can arrive twice:
// `timeout` signals both the process and its group.)
void on_sigint(int) {
  const long long now = monotonic_ns();
  if (!g_cancel.exchange(true)) {
    g_first_sigint_ns = now;
    return;
  }
  if (now - g_first_sigint_ns.load() > 500000000LL) std::_Exit(130);
}

rg::Scene load(const std::string& path) {
  rg::Scene s = path.empty() ? rg::load_default_scene() : rg::load_scene(path);
  for (const std::string& w : s.warnings)
    std::fprintf(stderr, "rastergi: warning: %s\n", w.c_str());
  return s;
}

struct Common {
  std::string cl_device, vk_device;
  bool quiet = false;
};

struct TraceArgs {
  std::string scene, out;
  unsigned spp = 0, seed = 1, max_depth = 0;
  int width = 0, height = 0;
  float exposure = 0.0f;
};

void add_trace_options(CLI::App* cmd, TraceArgs& a, const char* default_out) {
  cmd->add_option("scene", a.scene,
                  "Scene JSON, or a folder with scene.json (default: the "
                  "embedded Cornell box)");
  cmd->add_option("-o,--output", a.out, "Output folder")->default_val(default_out);
  cmd->add_option("--spp", a.spp, "Samples per pixel (default: the scene's render.spp)")
      ->check(CLI::Range(1u, 1u << 24));
  cmd->add_option("--seed", a.seed, "Random seed; the same seed gives the same image")
      ->default_val(1u);
  cmd->add_option("--max-depth", a.max_depth, "Bounce cap (default: the scene's, 256)")
      ->check(CLI::Range(1u, 100000u));
  cmd->add_option("--width", a.width, "Image width (default: the scene's)")
      ->check(CLI::Range(1, 16384));
  cmd->add_option("--height", a.height, "Image height (default: the scene's)")
      ->check(CLI::Range(1, 16384));
  cmd->add_option("--exposure", a.exposure, "PNG exposure in stops")->default_val(0.0f);
}

int run_trace(const TraceArgs& a, const Common& c) {
  std::signal(SIGINT, on_sigint);
  rg::Scene scene = load(a.scene);
  rg::ClContext cl({c.cl_device});
  rg::ReferenceOptions opt;
  opt.spp = a.spp ? a.spp : scene.settings.spp;
  opt.seed = a.seed;
  opt.max_depth = a.max_depth ? a.max_depth : scene.settings.max_depth;
  opt.width = a.width;
  opt.height = a.height;
  opt.progress = !c.quiet;
  opt.cancel = &g_cancel;
  std::fprintf(stderr, "rastergi: %s: %zu triangles, %zu materials; OpenCL on %s\n",
               scene.source.c_str(), scene.triangles.size(), scene.materials.size(),
               cl.info().device_name.c_str());
  rg::ReferenceResult r = rg::render_reference(cl, scene, opt);
  std::signal(SIGINT, SIG_DFL);
  if (r.spp == 0) throw rg::Error("cancelled before the first sample: nothing written");
  rg::write_reference(a.out, scene, r, opt, a.exposure);
  std::printf(
      "%s: %u spp in %.2f s, %.3f M samples/s; noise: relMSE between halves %.3g "
      "(mean's own ~%.3g)%s\n",
      scene.name.c_str(), r.spp, r.seconds, r.samples_per_second / 1e6, r.halves_relmse,
      r.mean_relmse(), r.cancelled ? " [cancelled: partial result]" : "");
  std::printf(
      "wrote %s/{total.exr,total.png,emitted.exr,direct.exr,caustic.exr,indirect.exr,"
      "variance.exr,reference.json}\n",
      a.out.c_str());
  return r.cancelled ? 130 : 0;
}

struct RenderArgs {
  std::string scene, out;
  rg::RenderOptions opt;
  float exposure = 0.0f;
};

// The flags that reproduce `o` (render.json's command, the bench's child runs).
std::vector<std::string> render_flags(const rg::RenderOptions& o) {
  std::vector<std::string> f = {"--photons",
                                std::to_string(o.photons.global_photons),
                                "--caustic-photons",
                                std::to_string(o.photons.caustic_photons),
                                "--light-samples",
                                std::to_string(o.light_samples),
                                "--shadow-res",
                                std::to_string(o.shadow_res),
                                "--directions",
                                std::to_string(o.directions),
                                "--gather-res",
                                std::to_string(o.gather_res),
                                "--gather",
                                o.gather_method == rg::GatherMethod::lists ? "lists" : "peel",
                                "--spp",
                                std::to_string(o.spp),
                                "--aa-samples",
                                std::to_string(o.aa.extra),
                                "--seed",
                                std::to_string(o.seed)};
  if (o.irradiance_spacing > 0.0f) {
    f.push_back("--irradiance-spacing");
    f.push_back(std::to_string(o.irradiance_spacing));
  }
  if (o.width) f.insert(f.end(), {"--width", std::to_string(o.width)});
  if (o.height) f.insert(f.end(), {"--height", std::to_string(o.height)});
  return f;
}

std::string render_command(const RenderArgs& a, const rg::Scene& scene) {
  std::string c = "rastergi render " + scene.source + " -o " + a.out;
  for (const std::string& f : render_flags(a.opt)) c += " " + f;
  return c + (a.opt.serial ? " --serial" : "");
}

// The scene and the devices a command runs on, first on stderr.
void announce(const rg::Scene& scene, const rg::ClContext& cl, const rg::vk::Context& vk) {
  std::fprintf(stderr, "rastergi: %s: %zu triangles; OpenCL on %s, Vulkan on %s\n",
               scene.source.c_str(), scene.triangles.size(), cl.info().device_name.c_str(),
               vk.device_name().c_str());
}

int run_render(const RenderArgs& a, const Common& c) {
  rg::Scene scene = load(a.scene);
  rg::ClContext cl({c.cl_device});
  rg::vk::Context vk({c.vk_device, false});
  announce(scene, cl, vk);
  rg::RenderOptions o = a.opt;
  o.progress = !c.quiet;
  rg::RenderResult r = rg::render(vk, cl, scene, o);
  rg::write_render(a.out, scene, r, o, render_command(a, scene), a.exposure);
  std::fprintf(stderr, "%-56s %10s %10s\n", "stage", "host s", "device s");
  double sum = 0.0;
  for (const rg::StageTime& s : r.stages) {
    std::fprintf(stderr, "%-56s %10.3f %10.3f\n", s.name.c_str(), s.host_seconds, s.device_seconds);
    sum += s.host_seconds;
  }
  std::fprintf(stderr, "%-56s %10.3f\n", "total (wall)", r.seconds);
  std::printf(
      "%s: %dx%d, %u spp + %u in %zu anti-aliased pixels, %zu gather points, %zu light samples, "
      "%zu+%zu photons stored; %.2f s\n",
      scene.name.c_str(), r.total.width, r.total.height, o.spp, o.aa.extra, r.aa_pixels,
      r.gather_points, r.light_samples, r.global_photons, r.caustic_photons, r.seconds);
  std::printf(
      "wrote %s/{total.exr,total.png,emitted.exr,direct.exr,caustic.exr,indirect.exr,"
      "render.json}\n",
      a.out.c_str());
  return 0;
}

struct PhotonArgs {
  std::string scene, out;
  rg::PhotonStageSettings stage;
  unsigned spp = 4;
  int width = 0, height = 0;
  float exposure = 0.0f;
};

int run_photons(const PhotonArgs& a, const Common& c) {
  rg::Scene scene = load(a.scene);
  rg::ClContext cl({c.cl_device});
  std::fprintf(stderr, "rastergi: %s: %zu triangles; OpenCL on %s\n", scene.source.c_str(),
               scene.triangles.size(), cl.info().device_name.c_str());
  const auto t0 = std::chrono::steady_clock::now();
  rg::ClScene cs(cl, scene);
  rg::PhotonStage st = rg::run_photon_stage(cl, cs, scene, a.stage);
  const int w = a.width ? a.width : scene.settings.width;
  const int h = a.height ? a.height : scene.settings.height;
  rg::PhotonView v = rg::render_photon_view(cl, cs, scene, st, w, h, a.spp, a.stage.photons.seed);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  const auto& g = st.maps.global_stats;
  const auto& k = st.maps.caustic_stats;
  std::printf(
      "global map:  %u photons emitted, %zu stored; trace %.3f s (%.2f M photons/s), "
      "sort %.3f s, kd-tree %.3f s\n",
      g.emitted, g.stored, g.trace_seconds, g.emitted / std::max(g.trace_seconds, 1e-9) / 1e6,
      g.sort_seconds, g.tree_seconds);
  if (st.maps.has_caustic_map)
    std::printf(
        "caustic map: %u photons aimed at %zu specular objects, %zu stored; trace %.3f s, "
        "sort %.3f s, kd-tree %.3f s\n",
        k.emitted, st.maps.specular_spheres.size(), k.stored, k.trace_seconds, k.sort_seconds,
        k.tree_seconds);
  else
    std::printf("caustic map: none (the scene has no mirror or glass)\n");
  std::printf(
      "irradiance on the model: %zu samples (spacing %.3g), k = %u: %.3f s (%.2f M "
      "queries/s)\n",
      st.lattice.samples(), st.lattice.spacing, st.global_density.k, st.lattice.seconds,
      static_cast<double>(st.lattice.samples()) / std::max(st.lattice.seconds, 1e-9) / 1e6);
  std::printf(
      "view %dx%d, %u spp: first hits %.3f s, caustic estimates %.3f s; total wall %.2f s\n", w, h,
      a.spp, v.hits_seconds, v.caustic_seconds, wall);
  std::error_code ec;
  std::filesystem::create_directories(a.out, ec);
  if (ec) throw rg::Error(a.out + ": cannot create output folder: " + ec.message());
  rg::Metadata meta = {{"scene", scene.name}, {"photons", std::to_string(g.emitted)}};
  rg::write_exr(a.out + "/irradiance.exr", v.irradiance, meta);
  rg::write_png(a.out + "/irradiance.png", v.irradiance, a.exposure);
  if (st.maps.has_caustic_map) {
    rg::write_exr(a.out + "/caustic.exr", v.caustic, meta);
    rg::write_png(a.out + "/caustic.png", v.caustic, a.exposure);
  }
  std::printf("wrote %s/irradiance.{exr,png}%s\n", a.out.c_str(),
              st.maps.has_caustic_map ? " and caustic.{exr,png}" : "");
  return 0;
}

int run_compare(const std::string& a, const std::string& b, const std::string& side,
                float exposure) {
  const rg::Image x = rg::read_image(a), ref = rg::read_image(b);
  rg::ErrorStats e = rg::compare_images(x, ref);
  std::printf("relMSE %.6g  RMSE %.6g\n", e.relmse, e.rmse);
  if (!side.empty()) {
    rg::write_png(side, rg::side_by_side(x, ref, exposure));
    std::printf("wrote %s (image | reference | relative error, log scale 1e-5..1)\n", side.c_str());
  }
  return 0;
}

int run_devices(const Common& c) {
  std::printf("OpenCL devices (--cl-device P:D or a name):\n");
  try {
    for (const rg::ClDeviceInfo& d : rg::list_cl_devices())
      std::printf("  %d:%d  %s (%s)\n", d.platform, d.device, d.device_name.c_str(),
                  d.platform_name.c_str());
  } catch (const rg::Error& e) {
    std::printf("  none: %s\n", e.what());
  }
  std::printf("Vulkan device in use (--vk-device INDEX or a name):\n");
  try {
    rg::vk::Context vk({c.vk_device, false});
    std::printf("  %s\n", vk.device_name().c_str());
  } catch (const rg::Error& e) {
    std::printf("  none: %s\n", e.what());
  }
  return 0;
}

struct BenchArgs {
  std::string scene, out;
  rg::RenderOptions opt;
  rg::BenchSettings bench;
  bool no_serial = false;
  std::string csv, json, trace;
  bool sweep = false, partitions = false, scaling = false;
  rg::SweepSettings sweep_settings;
};

void write_text(const std::string& path, const std::string& text) {
  const std::filesystem::path p(path);
  std::error_code ec;
  if (p.has_parent_path()) std::filesystem::create_directories(p.parent_path(), ec);
  std::ofstream f(path, std::ios::binary);
  f << text;
  f.close();
  if (!f) throw rg::Error(path + ": cannot write");
}

// Each partition of the cores between lavapipe (LP_NUM_THREADS) and PoCL
// (POCL_MAX_PTHREAD_COUNT) in a child process of its own, since both read them once.
int run_partitions(const BenchArgs& a, const Common& c) {
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  std::vector<std::pair<unsigned, unsigned>> parts = {{0, 0}};  // 0: the library's default
  for (unsigned lp = 1; lp <= cores; lp = lp < cores ? std::min(cores, lp * 2) : cores + 1)
    for (unsigned cl = 1; cl <= cores; cl = cl < cores ? std::min(cores, cl * 2) : cores + 1)
      parts.emplace_back(lp, cl);
  std::printf("%-14s %-22s %12s %12s %8s %10s\n", "LP_NUM_THREADS", "POCL_MAX_PTHREAD_COUNT",
              "wall s", "--serial s", "gain", "at once");
  double best = 1e300;
  std::pair<unsigned, unsigned> best_part{0, 0};
  for (const auto& [lp, pocl] : parts) {
    const std::string json =
        a.out + "/partition-" + std::to_string(lp) + "-" + std::to_string(pocl) + ".json";
    std::vector<std::string> argv = {rg::self_executable(), "-q", "bench"};
    if (!a.scene.empty()) argv.push_back(a.scene);
    for (const std::string& f : render_flags(a.opt)) argv.push_back(f);
    argv.insert(argv.end(),
                {"--reps", std::to_string(a.bench.reps), "-o", a.out + "/child", "--json", json});
    if (!c.cl_device.empty()) argv.insert(argv.end(), {"--cl-device", c.cl_device});
    if (!c.vk_device.empty()) argv.insert(argv.end(), {"--vk-device", c.vk_device});
    std::vector<std::pair<std::string, std::string>> env;
    if (lp) env.emplace_back("LP_NUM_THREADS", std::to_string(lp));
    if (pocl) env.emplace_back("POCL_MAX_PTHREAD_COUNT", std::to_string(pocl));
    const int rc = rg::run_process(argv, env, true);
    if (rc != 0)
      throw rg::Error("the bench for partition " + std::to_string(lp) + "/" + std::to_string(pocl) +
                      " failed (exit " + std::to_string(rc) + ")");
    std::ifstream f(json);
    const nlohmann::json j = nlohmann::json::parse(f);
    const double par = j["parallel"]["wall_seconds"]["median"];
    const double ser = j["serial"]["wall_seconds"]["median"];
    const double share = j["parallel"]["share_of_wall_at_once"];
    auto name = [](unsigned n) { return n ? std::to_string(n) : std::string("(default)"); };
    std::printf("%-14s %-22s %12.3f %12.3f %8.3f %9.1f%%\n", name(lp).c_str(), name(pocl).c_str(),
                par, ser, ser / par, 100.0 * share);
    std::fflush(stdout);
    if (par < best) {
      best = par;
      best_part = {lp, pocl};
    }
  }
  std::printf("fastest: LP_NUM_THREADS=%u POCL_MAX_PTHREAD_COUNT=%u (0: the library's default)\n",
              best_part.first, best_part.second);
  return 0;
}

int run_bench_cmd(BenchArgs& a, const Common& c) {
  if (a.partitions) return run_partitions(a, c);
  rg::Scene scene = load(a.scene);
  rg::ClContext cl({c.cl_device});
  rg::vk::Context vk({c.vk_device, false});
  announce(scene, cl, vk);
  if (a.sweep) {
    a.sweep_settings.out = a.out;
    a.sweep_settings.progress = !c.quiet;
    const std::vector<double> levels = {0.01, 0.005, 0.0026, 0.001};
    a.sweep_settings.stop_below = 0.5 * levels.back();
    const rg::SweepResult r = rg::run_sweep(vk, cl, scene, a.opt, a.sweep_settings);
    write_text(a.out + "/sweep.csv", rg::sweep_csv(r));
    write_text(a.out + "/sweep.svg", rg::sweep_svg(r, levels));
    std::printf("%s: time to reach each total relMSE (Pareto fronts, log-log interpolation)\n%s",
                scene.name.c_str(), rg::sweep_table(r, levels).c_str());
    std::printf("wrote %s/{sweep.csv,sweep.svg,images/}\n", a.out.c_str());
    return 0;
  }
  if (a.scaling) {
    rg::ScalingSettings st;
    st.progress = !c.quiet;
    const std::vector<rg::ScalingSeries> r = rg::run_scaling(vk, cl, a.opt, st);
    write_text(a.out + "/scaling.csv", rg::scaling_csv(r));
    std::printf("%s", rg::scaling_table(r).c_str());
    for (const rg::ScalingPoint& p : r.front().points)
      std::printf("%.0f triangles: wall %.2f s, peak resident memory so far %.0f MiB\n", p.size,
                  p.wall, p.peak_rss_mib);
    std::printf("wrote %s/scaling.csv\n", a.out.c_str());
    return 0;
  }
  a.bench.serial_too = !a.no_serial;
  a.bench.progress = !c.quiet;
  const rg::BenchReport r = rg::run_bench(vk, cl, scene, a.opt, a.bench);
  rg::print_bench(stdout, r);
  const std::string csv = a.csv.empty() ? a.out + "/bench.csv" : a.csv;
  const std::string json = a.json.empty() ? a.out + "/bench.json" : a.json;
  const std::string trace = a.trace.empty() ? a.out + "/trace.json" : a.trace;
  write_text(csv, rg::bench_csv(r));
  nlohmann::json j = rg::bench_json(r);
  j["settings"] = render_flags(a.opt);
  write_text(json, j.dump(2) + "\n");
  write_text(trace, rg::trace::chrome_json(r.trace));
  std::printf("wrote %s, %s and %s (load it in ui.perfetto.dev or chrome://tracing)\n", csv.c_str(),
              json.c_str(), trace.c_str());
  return 0;
}

// The render's quality and output settings, shared by render and bench.
void add_render_options(CLI::App* cmd, rg::RenderOptions& o) {
  cmd->add_option("--photons", o.photons.global_photons, "Global photons emitted")
      ->default_val(o.photons.global_photons)
      ->check(CLI::Range(1u, 1u << 28));
  cmd->add_option("--caustic-photons", o.photons.caustic_photons,
                  "Photons aimed at mirror/glass objects (ignored without them)")
      ->default_val(o.photons.caustic_photons)
      ->check(CLI::Range(0u, 1u << 28));
  cmd->add_option("--light-samples", o.light_samples,
                  "Point samples of the lights for the direct term, one shadow map each")
      ->default_val(o.light_samples)
      ->check(CLI::Range(1u, 65536u));
  cmd->add_option("--shadow-res", o.shadow_res, "Shadow map resolution per cube face")
      ->default_val(o.shadow_res)
      ->check(CLI::Range(16u, 8192u));
  cmd->add_option("--spp", o.spp, "G-buffer samples (sub-pixel positions) per pixel")
      ->default_val(o.spp)
      ->check(CLI::Range(1u, 1024u));
  cmd->add_option("--directions", o.directions,
                  "Final gather directions D (spherical Fibonacci, rotated per seed)")
      ->default_val(o.directions)
      ->check(CLI::Range(1u, 65536u));
  cmd->add_option("--gather-res", o.gather_res,
                  "Final gather resolution R: texels across the scene per direction")
      ->default_val(o.gather_res)
      ->check(CLI::Range(8u, 8192u));
  cmd->add_option("--gather", o.gather_method,
                  "Final gather method: lists (per-pixel fragment lists, one pass a direction) "
                  "or peel (depth peeling, a pass a layer)")
      ->transform(CLI::CheckedTransformer(std::map<std::string, rg::GatherMethod>{
          {"lists", rg::GatherMethod::lists}, {"peel", rg::GatherMethod::peel}}))
      ->default_str(o.gather_method == rg::GatherMethod::lists ? "lists" : "peel");
  cmd->add_option("--irradiance-spacing", o.irradiance_spacing,
                  "Spacing of the irradiance samples on the model (default: from the photon "
                  "count)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--aa-samples", o.aa.extra,
                  "Extra samples in each pixel with a G-buffer discontinuity or a mirror/glass "
                  "surface (selective anti-aliasing; 0: off)")
      ->default_val(o.aa.extra)
      ->check(CLI::Range(0u, 1024u));
  cmd->add_flag("--serial", o.serial,
                "Run the caustic estimate after the Vulkan passes, not beside them");
  cmd->add_option("--seed", o.seed, "Random seed")->default_val(o.seed);
  cmd->add_option("--width", o.width, "Image width (default: the scene's)")
      ->check(CLI::Range(1, 16384));
  cmd->add_option("--height", o.height, "Image height (default: the scene's)")
      ->check(CLI::Range(1, 16384));
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"rastergi: rasterization-based global illumination (photon mapping + Vulkan)"};
  app.require_subcommand(0, 1);
  app.fallthrough();  // global options may follow the subcommand
  Common c;
  app.add_option("--cl-device", c.cl_device,
                 "OpenCL device: P:D index or a name substring "
                 "(default: PoCL's CPU device)");
  app.add_option("--vk-device", c.vk_device,
                 "Vulkan device: index or a name substring "
                 "(default: a GPU if there is one, else lavapipe)");
  app.add_flag("-q,--quiet", c.quiet, "No progress bars");

  TraceArgs ref_args;
  RenderArgs ra;
  CLI::App* render =
      app.add_subcommand("render", "Render a scene (default: the embedded Cornell box)");
  render->add_option("scene", ra.scene,
                     "Scene JSON, or a folder with scene.json (default: the embedded Cornell box)");
  render->add_option("-o,--output", ra.out, "Output folder")->default_val("out");
  add_render_options(render, ra.opt);
  render->add_option("--exposure", ra.exposure, "PNG exposure in stops")->default_val(0.0f);
  BenchArgs ba;
  CLI::App* bench = app.add_subcommand(
      "bench",
      "Time a render per stage, profile the CPU/GPU overlap, or sweep speed against error");
  bench->add_option("scene", ba.scene,
                    "Scene JSON, or a folder with scene.json (default: the embedded Cornell box)");
  bench->add_option("-o,--output", ba.out, "Output folder")->default_val("bench-out");
  add_render_options(bench, ba.opt);
  bench->add_option("--reps", ba.bench.reps, "Timed repetitions after the warm-up")
      ->default_val(ba.bench.reps)
      ->check(CLI::Range(1u, 1000u));
  bench->add_flag("--no-serial", ba.no_serial, "Do not also time the render with --serial");
  bench->add_option("--csv", ba.csv, "Per-stage CSV (default: OUTPUT/bench.csv)");
  bench->add_option("--json", ba.json, "Per-stage JSON (default: OUTPUT/bench.json)");
  bench->add_option("--trace", ba.trace,
                    "Chrome trace of the last repetition (default: OUTPUT/trace.json)");
  bench->add_flag("--sweep", ba.sweep,
                  "Speed against error: a grid of settings and the path tracer, scored against "
                  "the scene's stored reference");
  bench->add_option("--grid", ba.sweep_settings.grid, "Sweep grid: full or quick")
      ->default_val(ba.sweep_settings.grid)
      ->check(CLI::IsMember({"full", "quick"}));
  bench
      ->add_option("--pt-max-spp", ba.sweep_settings.pt_max_spp,
                   "The sweep's path tracer: its last snapshot, in spp")
      ->default_val(ba.sweep_settings.pt_max_spp)
      ->check(CLI::Range(16u, 1u << 20));
  bench->add_flag("--scaling", ba.scaling,
                  "How each stage grows with triangles (a generated room to 1M), resolution, "
                  "photons, S and D");
  bench->add_flag("--partitions", ba.partitions,
                  "Time each split of the cores between lavapipe and PoCL (child processes)");
  CLI::App* reference =
      app.add_subcommand("reference", "Ground truth: the unbiased path tracer, split into terms");
  add_trace_options(reference, ref_args, "reference");
  PhotonArgs ph;
  CLI::App* photons = app.add_subcommand(
      "photons", "Photon stage alone: maps, timings, and the scene shaded from them");
  photons->add_option("scene", ph.scene,
                      "Scene JSON or folder (default: the embedded Cornell box)");
  photons->add_option("-o,--output", ph.out, "Output folder")->default_val("photons");
  photons->add_option("--photons", ph.stage.photons.global_photons, "Global photons emitted")
      ->default_val(1000000u)
      ->check(CLI::Range(1u, 1u << 28));
  photons
      ->add_option("--caustic-photons", ph.stage.photons.caustic_photons,
                   "Photons aimed at mirror/glass objects (0: no caustic map)")
      ->default_val(1000000u)
      ->check(CLI::Range(0u, 1u << 28));
  photons->add_option("--seed", ph.stage.photons.seed, "Random seed")->default_val(1u);
  photons->add_option("--k", ph.stage.k_global, "Neighbours for the irradiance")
      ->default_val(100u)
      ->check(CLI::Range(1u, unsigned(RG_KNN_MAX)));
  photons
      ->add_option("--irradiance-count", ph.stage.irradiance_count,
                   "Photons per irradiance estimate; above --k the k-NN radius widens to a "
                   "fixed one expected to hold this many (less noise, more blur)")
      ->default_val(0u)
      ->check(CLI::Range(0u, 1u << 24));
  photons->add_option("--caustic-k", ph.stage.k_caustic, "Neighbours for caustics")
      ->default_val(64u)
      ->check(CLI::Range(1u, unsigned(RG_KNN_MAX)));
  photons
      ->add_option("--irradiance-spacing", ph.stage.lattice_spacing,
                   "Spacing of the irradiance samples on the model, in scene units "
                   "(default: from the photon count, about 4 photons a sample)")
      ->check(CLI::PositiveNumber);
  photons->add_option("--spp", ph.spp, "View samples per pixel")
      ->default_val(4u)
      ->check(CLI::Range(1u, 4096u));
  photons->add_option("--width", ph.width, "View width")->check(CLI::Range(1, 16384));
  photons->add_option("--height", ph.height, "View height")->check(CLI::Range(1, 16384));
  photons->add_option("--exposure", ph.exposure, "PNG exposure in stops")->default_val(0.0f);
  std::string cmp_a, cmp_b;
  CLI::App* compare =
      app.add_subcommand("compare", "relMSE and RMSE of an image against a reference");
  compare->add_option("image", cmp_a, "Image (EXR)")->required();
  compare->add_option("reference", cmp_b, "Reference (EXR)")->required();
  std::string cmp_side;
  float cmp_exposure = 0.0f;
  compare->add_option("--side-by-side", cmp_side,
                      "Also write a PNG: image, reference and a per-pixel error heat map");
  compare->add_option("--exposure", cmp_exposure, "Exposure of the side-by-side PNG, in stops")
      ->default_val(0.0f);
  CLI::App* devices = app.add_subcommand("devices", "List the OpenCL and Vulkan devices");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    if (*reference) return run_trace(ref_args, c);
    if (*compare) return run_compare(cmp_a, cmp_b, cmp_side, cmp_exposure);
    if (*photons) return run_photons(ph, c);
    if (*devices) return run_devices(c);
    if (*bench) return run_bench_cmd(ba, c);
    (void)render;
    return run_render(ra, c);  // 'render', or no subcommand at all
  } catch (const rg::Error& e) {
    std::fprintf(stderr, "rastergi: error: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rastergi: internal error: %s\n", e.what());
    return 2;
  }
}
