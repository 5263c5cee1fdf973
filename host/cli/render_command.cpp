// `rastergi render`: renders a scene and writes its terms, total and stage times.
#include <cstdio>
#include <memory>

#include "host/base/output.h"
#include "host/cli/command.h"
#include "host/cli/render_flags.h"
#include "host/render/render.h"

namespace rg::cli {
namespace {

struct RenderArgs {
  std::string scene, out;
  RenderOptions options;
  float exposure = 0.0f;
};

int run_render(const RenderArgs& a, const Common& c) {
  check_output_dir(a.out);
  const Scene scene = load(a.scene, c);
  const ClContext cl({c.cl_device});
  vk::Context vk({c.vk_device, false});
  announce(scene, cl, vk);
  RenderOptions o = a.options;
  o.progress = !c.quiet;
  const RenderResult r = render(vk, cl, scene, o);
  std::string command = "rastergi render " + scene.source + " -o " + a.out;
  for (const std::string& f : render_args(a.options)) command += " " + f;
  write_render(a.out, scene, r, o, command, a.exposure);
  std::fprintf(stderr, "%-56s %10s %10s\n", "stage", "host s", "device s");
  for (const StageTime& s : r.stages)
    std::fprintf(stderr, "%-56s %10.3f %10.3f\n", s.name.c_str(), s.host_seconds, s.device_seconds);
  std::fprintf(stderr, "%-56s %10.3f\n", "total (wall)", r.seconds);
  std::fprintf(stderr, "estimated relMSE (noise only):");
  for (std::size_t t = 0; t < kTermNames.size(); ++t)
    std::fprintf(stderr, " %s %.3g,", kTermNames[t], r.error_estimate.terms[t]);
  std::fprintf(stderr, " total %.3g\n", r.error_estimate.total);
  std::printf(
      "%s: %dx%d, %u spp + %u in %zu anti-aliased pixels, %zu gather points, %zu light samples, "
      "%zu+%zu photons stored; %.2f s\n",
      scene.name.c_str(), r.total.width, r.total.height, o.spp, o.aa.extra, r.aa_pixels,
      r.gather_points, r.light_samples, r.global_photons, r.caustic_photons, r.seconds);
  std::printf(
      "wrote %s/{total.exr,total.png,emitted.exr,direct.exr,caustic.exr,indirect.exr,"
      "albedo.exr,normal.exr,depth.exr,render.json}\n",
      a.out.c_str());
  return 0;
}

}  // namespace

Command add_render_command(CLI::App& app, const Common& common) {
  auto a = std::make_shared<RenderArgs>();
  CLI::App* cmd =
      app.add_subcommand("render", "Render a scene (default: the embedded Cornell box)");
  add_scene_and_output(*cmd, a->scene, a->out, "out");
  add_render_flags(*cmd, a->options);
  cmd->add_option("--exposure", a->exposure, "PNG exposure in stops")->default_val(0.0f);
  return {cmd, [a, &common] { return run_render(*a, common); }};
}

}  // namespace rg::cli
