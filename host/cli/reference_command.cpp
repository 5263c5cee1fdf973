// `rastergi reference`: the unbiased path tracer's ground truth, split into terms, with
// Ctrl-C writing what it has.
#include <atomic>
#include <csignal>
#include <cstdio>
#include <ctime>
#include <memory>

#include "host/base/error.h"
#include "host/base/output.h"
#include "host/cli/command.h"
#include "host/reference/path_tracer.h"

namespace rg::cli {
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

struct ReferenceArgs {
  std::string scene, out;
  unsigned spp = 0, seed = 1, max_depth = 0;
  int width = 0, height = 0;
  float exposure = 0.0f;
};

int run_reference(const ReferenceArgs& a, const Common& c) {
  check_output_dir(a.out);
  std::signal(SIGINT, on_sigint);
  const Scene scene = load(a.scene, c);
  const ClContext cl({c.cl_device});
  ReferenceOptions opt;
  opt.spp = a.spp ? a.spp : scene.settings.spp;
  opt.seed = a.seed;
  opt.max_depth = a.max_depth ? a.max_depth : scene.settings.max_depth;
  opt.width = a.width;
  opt.height = a.height;
  opt.progress = !c.quiet;
  opt.cancel = &g_cancel;
  announce(scene, cl);
  const ReferenceResult r = render_reference(cl, scene, opt);
  std::signal(SIGINT, SIG_DFL);
  if (r.spp == 0) throw Error("cancelled before the first sample: nothing written");
  write_reference(a.out, scene, r, opt, a.exposure);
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

}  // namespace

Command add_reference_command(CLI::App& app, const Common& common) {
  auto a = std::make_shared<ReferenceArgs>();
  CLI::App* cmd =
      app.add_subcommand("reference", "Ground truth: the unbiased path tracer, split into terms");
  add_scene_and_output(*cmd, a->scene, a->out, "reference");
  cmd->add_option("--spp", a->spp, "Samples per pixel (default: the scene's render.spp)")
      ->check(CLI::Range(1u, 1u << 24));
  cmd->add_option("--seed", a->seed, "Random seed; the same seed gives the same image")
      ->default_val(1u);
  cmd->add_option("--max-depth", a->max_depth, "Bounce cap (default: the scene's, 256)")
      ->check(CLI::Range(1u, 100000u));
  cmd->add_option("--width", a->width, "Image width (default: the scene's)")
      ->check(CLI::Range(1, 16384));
  cmd->add_option("--height", a->height, "Image height (default: the scene's)")
      ->check(CLI::Range(1, 16384));
  cmd->add_option("--exposure", a->exposure, "PNG exposure in stops")->default_val(0.0f);
  return {cmd, [a, &common] { return run_reference(*a, common); }};
}

}  // namespace rg::cli
