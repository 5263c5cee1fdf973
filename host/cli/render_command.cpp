// `rastergi render`: renders a scene and writes its terms, total and stage times.
#include <cstdio>
#include <memory>

#include <nlohmann/json.hpp>

#include "host/base/error.h"
#include "host/base/output.h"
#include "host/cli/command.h"
#include "host/cli/render_flags.h"
#include "host/render/render.h"
#include "host/render/render_target.h"

namespace rg::cli {
namespace {

struct RenderArgs {
  std::string scene, out;
  RenderOptions options;
  RenderTarget target;
  std::vector<std::string> chosen_flags_given;  // budget flags beside a target
  float exposure = 0.0f;
};

// render.json's "target": what was asked, each round's settings and estimate.
nlohmann::json target_json(const RenderTarget& t, const TargetRender& tr) {
  nlohmann::json j;
  if (t.error > 0.0) j["error"] = t.error;
  if (t.seconds > 0.0) j["time_limit"] = t.seconds;
  j["met"] = tr.met;
  j["note"] = tr.note;
  j["seconds"] = tr.seconds;
  j["what"] = "the images and the settings above are the last round's";
  for (const TargetRound& r : tr.rounds) {
    j["rounds"].push_back({{"args", render_args(r.options)},
                           {"estimated_relmse", r.estimate.total},
                           {"seconds", r.seconds},
                           {"planned_relmse", r.predicted_error},
                           {"planned_seconds", r.predicted_seconds}});
  }
  return j;
}

int run_render(const RenderArgs& a, const Common& c) {
  const bool targeted = a.target.error > 0.0 || a.target.seconds > 0.0;
  if (a.target.error > 0.0 && a.target.seconds > 0.0)
    throw Error("--target-error and --time-limit: give one of them");
  if (targeted && !a.chosen_flags_given.empty())
    throw Error(a.chosen_flags_given.front() + " with " +
                (a.target.error > 0.0 ? "--target-error" : "--time-limit") +
                ": the target chooses the budgets itself (" +
                [] {
                  std::string s;
                  for (const std::string& f : target_chosen_flags())
                    s += (s.empty() ? "" : ", ") + f;
                  return s;
                }() +
                ")");
  check_output_dir(a.out);
  const Scene scene = load(a.scene, c);
  const ClContext cl({c.cl_device});
  vk::Context vk({c.vk_device, false});
  announce(scene, cl, vk);
  RenderOptions o = a.options;
  o.progress = !c.quiet;
  RenderResult r;
  nlohmann::json extra;
  std::string command = "rastergi render " + scene.source + " -o " + a.out;
  if (targeted) {
    TargetRender tr = render_to_target(vk, cl, scene, o, a.target);
    o = tr.options;
    r = std::move(tr.result);
    extra["target"] = target_json(a.target, tr);
    command += a.target.error > 0.0 ? " --target-error " + shortest_text(a.target.error)
                                    : " --time-limit " + shortest_text(a.target.seconds);
    std::fprintf(stderr, "target %s: %s; %zu renders, %.2f s in all\n", tr.met ? "met" : "not met",
                 tr.note.c_str(), tr.rounds.size(), tr.seconds);
  } else {
    r = render(vk, cl, scene, o);
  }
  for (const std::string& f : render_args(a.options)) command += " " + f;
  write_render(a.out, scene, r, o, command, a.exposure, targeted ? &extra : nullptr);
  std::fprintf(stderr, "%-56s %10s %10s\n", "stage", "host s", "device s");
  for (const StageTime& s : r.stages)
    std::fprintf(stderr, "%-56s %10.3f %10.3f\n", s.name.c_str(), s.host_seconds, s.device_seconds);
  std::fprintf(stderr, "%-56s %10.3f\n", "total (wall)", r.seconds);
  if (!r.photon_budget.summary.empty())
    std::fprintf(stderr, "%s\n", r.photon_budget.summary.c_str());
  std::fprintf(stderr, "estimated relMSE (noise and caustic blur):");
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
  cmd->add_option("--target-error", a->target.error,
                  "Choose photons, light samples, directions, gather resolution and AA samples "
                  "to reach this estimated total relMSE (a pilot render at a sixteenth of the "
                  "budgets, then up to three planned renders)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--time-limit", a->target.seconds,
                  "Choose the same budgets for the least estimated error in this many seconds "
                  "of rendering, the pilot's included")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--exposure", a->exposure, "PNG exposure in stops")->default_val(0.0f);
  return {cmd, [a, &common, cmd] {
            for (const std::string& f : target_chosen_flags())
              if (cmd->count(f) > 0) a->chosen_flags_given.push_back(f);
            return run_render(*a, common);
          }};
}

}  // namespace rg::cli
