// `rastergi reference`: the unbiased path tracer's ground truth, split into terms, with
// Ctrl-C writing what it has; `--part I/K` renders one part of the run for
// `rastergi merge` (reference_part.h), and `merge` combines the parts.
#include <atomic>
#include <csignal>
#include <cstdio>
#include <ctime>
#include <memory>
#include <string>
#include <vector>

#include "host/base/error.h"
#include "host/base/output.h"
#include "host/cli/command.h"
#include "host/reference/path_tracer.h"
#include "host/reference/reference_part.h"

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
  std::string scene, out, part;
  unsigned spp = 0, seed = 1, max_depth = 0;
  int width = 0, height = 0;
  float exposure = 0.0f;
};

// "I/K", 1 <= I <= K.
void parse_part(const std::string& text, ReferenceOptions& opt) {
  unsigned i = 0, k = 0;
  char slash = 0, extra = 0;
  if (std::sscanf(text.c_str(), "%u%c%u%c", &i, &slash, &k, &extra) != 3 || slash != '/' || i < 1 ||
      i > k || k > 65536)
    throw Error("--part " + text + ": expected I/K with 1 <= I <= K <= 65536, e.g. 2/4");
  opt.part = i - 1;
  opt.parts = k;
}

int run_part(const ReferenceArgs& a, const Scene& scene, const ClContext& cl,
             const ReferenceOptions& opt) {
  const ReferenceTrace t = trace_reference(cl, scene, opt);
  std::signal(SIGINT, SIG_DFL);
  // A part is a fixed range of the run's samples: a cancelled one would merge into a
  // different image, so none is written.
  if (t.cancelled) throw Error("cancelled: a part is written whole or not at all");
  ReferencePart p;
  p.key = part_key(scene, opt, t.sums.width(), t.sums.height());
  p.index = opt.part;
  p.source = scene.source;
  p.seconds = t.seconds;
  p.device = cl.info().device_name;
  p.sums = t.sums;
  write_part(a.out, p);
  std::printf("%s: part %u/%u, %u of %u spp in %.2f s\nwrote %s/{part.json,sums.bin}\n",
              scene.name.c_str(), opt.part + 1, opt.parts, t.sums.spp(), opt.spp, t.seconds,
              a.out.c_str());
  return 0;
}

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
  if (!a.part.empty()) parse_part(a.part, opt);
  announce(scene, cl);
  if (opt.parts > 1) return run_part(a, scene, cl, opt);
  const ReferenceResult r = render_reference(cl, scene, opt);
  std::signal(SIGINT, SIG_DFL);
  if (r.spp == 0) throw Error("cancelled before the first sample: nothing written");
  write_reference(a.out, scene.name, scene.source, r, opt, a.exposure);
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
  cmd->add_option("--part", a->part,
                  "Render part I of K (I/K) of the run's samples into the output folder, for "
                  "`rastergi merge`: the K parts merge to the same bits as one run");
  return {cmd, [a, &common] { return run_reference(*a, common); }};
}

namespace {

struct MergeArgs {
  std::vector<std::string> parts;
  std::string out;
  float exposure = 0.0f;
};

int run_merge(const MergeArgs& a) {
  check_output_dir(a.out);
  std::vector<ReferencePart> parts;
  for (const std::string& dir : a.parts) parts.push_back(read_part(dir));
  const ReferencePart m = merge_parts(std::move(parts), a.parts);
  ReferenceResult r = finish_reference(m.sums);
  r.seconds = m.seconds;
  r.samples_per_second =
      m.seconds > 0 ? static_cast<double>(m.sums.pixels()) * r.spp / m.seconds : 0.0;
  ReferenceOptions opt;
  opt.spp = m.key.spp;
  opt.seed = m.key.seed;
  opt.max_depth = m.key.max_depth;
  write_reference(a.out, m.key.scene, m.source, r, opt, a.exposure, m.key.parts);
  std::printf(
      "%s: %u parts merged, %u spp (%.2f s in all, on %s); noise: relMSE between halves %.3g "
      "(mean's own ~%.3g)\n",
      m.key.scene.c_str(), m.key.parts, r.spp, m.seconds, m.device.c_str(), r.halves_relmse,
      r.mean_relmse());
  std::printf(
      "wrote %s/{total.exr,total.png,emitted.exr,direct.exr,caustic.exr,indirect.exr,"
      "variance.exr,reference.json}\n",
      a.out.c_str());
  return 0;
}

}  // namespace

Command add_merge_command(CLI::App& app, const Common&) {
  auto a = std::make_shared<MergeArgs>();
  CLI::App* cmd = app.add_subcommand(
      "merge", "Combine the K parts of a reference (`reference --part I/K`) into its images");
  cmd->add_option("parts", a->parts, "The part folders, all K of them, in any order")->required();
  cmd->add_option("-o,--output", a->out, "Output folder")->default_val("reference");
  cmd->add_option("--exposure", a->exposure, "PNG exposure in stops")->default_val(0.0f);
  return {cmd, [a] { return run_merge(*a); }};
}

}  // namespace rg::cli
