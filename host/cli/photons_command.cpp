// `rastergi photons`: the photon stage alone, with the same settings and flags as the
// render's, its counts and timings, and the scene shaded from it.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>

#include "host/base/output.h"
#include "host/cli/command.h"
#include "host/cli/render_flags.h"
#include "host/opencl/cl_scene.h"
#include "host/stages/photons/photon_stage.h"
#include "host/stages/photons/photon_view.h"

namespace rg::cli {
namespace {

struct PhotonArgs {
  std::string scene, out;
  PhotonStageSettings stage;
  unsigned seed = 1, spp = 4;
  int width = 0, height = 0;
  float exposure = 0.0f;
};

void print_stage(const PhotonStage& st) {
  const PhotonPassStats& g = st.maps.global_stats;
  const PhotonPassStats& k = st.maps.caustic_stats;
  if (!st.budget.summary.empty()) std::printf("%s\n", st.budget.summary.c_str());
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
      "irradiance on the model: %zu samples from %zu estimates (spacing %.3g), k = %u, "
      "fixed-radius count %u: %.3f s (%.2f M estimates/s)\n",
      st.lattice.samples(), st.lattice.estimates, st.lattice.spacing, st.global_density.k,
      st.lattice.range_count, st.lattice.seconds,
      static_cast<double>(st.lattice.estimates) / std::max(st.lattice.seconds, 1e-9) / 1e6);
}

int run_photons(const PhotonArgs& a, const Common& c) {
  check_output_dir(a.out);
  const Scene scene = load(a.scene, c);
  const ClContext cl({c.cl_device});
  announce(scene, cl);
  const auto t0 = std::chrono::steady_clock::now();
  const ClScene cs(cl, scene);
  const int w = a.width ? a.width : scene.settings.width;
  const int h = a.height ? a.height : scene.settings.height;
  PhotonStageSettings ps = a.stage;
  ps.min_lattice_spacing = lattice_spacing_floor(scene, h);  // as the render's
  const PhotonStage st = run_photon_stage(cl, cs, scene, ps, a.seed);
  const PhotonView v = render_photon_view(cl, cs, scene, st, w, h, a.spp, a.seed);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  print_stage(st);
  std::printf(
      "view %dx%d, %u spp: first hits %.3f s, caustic estimates %.3f s; total wall %.2f s\n", w, h,
      a.spp, v.hits_seconds, v.caustic_seconds, wall);
  make_output_dir(a.out);
  const Metadata meta = {{"scene", scene.name},
                         {"photons", std::to_string(st.maps.global_stats.emitted)}};
  write_exr(a.out + "/irradiance.exr", v.irradiance, meta);
  write_png(a.out + "/irradiance.png", v.irradiance, a.exposure);
  if (st.maps.has_caustic_map) {
    write_exr(a.out + "/caustic.exr", v.caustic, meta);
    write_png(a.out + "/caustic.png", v.caustic, a.exposure);
  }
  std::printf("wrote %s/irradiance.{exr,png}%s\n", a.out.c_str(),
              st.maps.has_caustic_map ? " and caustic.{exr,png}" : "");
  return 0;
}

}  // namespace

Command add_photons_command(CLI::App& app, const Common& common) {
  auto a = std::make_shared<PhotonArgs>();
  CLI::App* cmd = app.add_subcommand(
      "photons", "Photon stage alone: maps, timings, and the scene shaded from them");
  add_scene_and_output(*cmd, a->scene, a->out, "photons");
  add_photon_flags(*cmd, a->stage);
  cmd->add_option("--seed", a->seed, "Random seed")->default_val(1u);
  cmd->add_option("--spp", a->spp, "View samples per pixel")
      ->default_val(4u)
      ->check(CLI::Range(1u, 4096u));
  cmd->add_option("--width", a->width, "View width")->check(CLI::Range(1, 16384));
  cmd->add_option("--height", a->height, "View height")->check(CLI::Range(1, 16384));
  cmd->add_option("--exposure", a->exposure, "PNG exposure in stops")->default_val(0.0f);
  return {cmd, [a, &common] { return run_photons(*a, common); }};
}

}  // namespace rg::cli
