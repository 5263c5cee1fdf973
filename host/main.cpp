// rastergi command line: render, reference, compare, devices.
#include <CLI/CLI.hpp>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <iostream>

#include "cl_context.h"
#include "error.h"
#include "image.h"
#include "metrics.h"
#include "reference.h"
#include "scene.h"
#include "vk_context.h"

namespace {

std::atomic<bool> g_cancel{false};

void on_sigint(int) {
  if (g_cancel.exchange(true)) std::_Exit(130);  // a second Ctrl-C stops at once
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

int run_trace(const TraceArgs& a, const Common& c, bool is_render) {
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
  if (is_render)
    std::fprintf(stderr,
                 "rastergi: note: the rasterization stages are not built yet; 'render' runs the "
                 "reference path tracer at %u spp\n",
                 opt.spp);
  std::fprintf(stderr, "rastergi: %s: %zu triangles, %zu materials; OpenCL on %s\n",
               scene.source.c_str(), scene.triangles.size(), scene.materials.size(),
               cl.info().device_name.c_str());
  std::signal(SIGINT, on_sigint);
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

int run_compare(const std::string& a, const std::string& b) {
  rg::ErrorStats e = rg::compare_images(rg::read_image(a), rg::read_image(b));
  std::printf("relMSE %.6g  RMSE %.6g\n", e.relmse, e.rmse);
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

  TraceArgs render_args, ref_args;
  CLI::App* render =
      app.add_subcommand("render", "Render a scene (default: the embedded Cornell box)");
  add_trace_options(render, render_args, "out");
  CLI::App* reference =
      app.add_subcommand("reference", "Ground truth: the unbiased path tracer, split into terms");
  add_trace_options(reference, ref_args, "reference");
  std::string cmp_a, cmp_b;
  CLI::App* compare =
      app.add_subcommand("compare", "relMSE and RMSE of an image against a reference");
  compare->add_option("image", cmp_a, "Image (EXR)")->required();
  compare->add_option("reference", cmp_b, "Reference (EXR)")->required();
  CLI::App* devices = app.add_subcommand("devices", "List the OpenCL and Vulkan devices");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    if (*reference) return run_trace(ref_args, c, false);
    if (*compare) return run_compare(cmp_a, cmp_b);
    if (*devices) return run_devices(c);
    return run_trace(render_args, c, true);  // 'render', or no subcommand at all
  } catch (const rg::Error& e) {
    std::fprintf(stderr, "rastergi: error: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rastergi: internal error: %s\n", e.what());
    return 2;
  }
}
