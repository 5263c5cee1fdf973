// `rastergi compare`: an image's error against a reference, and a side-by-side view.
#include <cstdio>
#include <filesystem>
#include <memory>

#include "host/base/image.h"
#include "host/base/metrics.h"
#include "host/cli/command.h"

namespace rg::cli {
namespace {

namespace fs = std::filesystem;

struct CompareArgs {
  std::string image, reference, side_by_side, variance;
  float exposure = 0.0f;
  double mean_tolerance = 0.01;
};

// The path tracer writes the variance of the total's pixel means beside total.exr.
std::string default_variance(const std::string& reference) {
  const fs::path ref(reference);
  if (ref.filename() != "total.exr") return {};
  const fs::path v = ref.parent_path() / "variance.exr";
  return fs::is_regular_file(v) ? v.string() : std::string();
}

int run_compare(const CompareArgs& a) {
  const Image x = read_image(a.image), ref = read_image(a.reference);
  const ErrorStats e = compare_images(x, ref);
  const std::string var_path = a.variance.empty() ? default_variance(a.reference) : a.variance;
  Image var;
  if (!var_path.empty()) var = read_image(var_path);
  const FluxStats f = flux_stats(x, ref, var_path.empty() ? nullptr : &var);
  std::printf("relMSE %.6g  RMSE %.6g  max |error| %.6g at pixel (%d, %d)\n", e.relmse, e.rmse,
              f.max_abs_error, f.max_x, f.max_y);
  std::printf("mean      %.6g %.6g %.6g\nreference %.6g %.6g %.6g", f.mean[0], f.mean[1], f.mean[2],
              f.ref_mean[0], f.ref_mean[1], f.ref_mean[2]);
  if (f.ref_mean_sigma) {
    const auto& s = *f.ref_mean_sigma;
    std::printf(" (noise: +- %.3g %.3g %.3g, from %s)", s[0], s[1], s[2], var_path.c_str());
  }
  std::printf("\nratio     %.6g %.6g %.6g\n", f.ratio(0), f.ratio(1), f.ratio(2));
  if (f.mean_differs(a.mean_tolerance))
    std::printf(
        "FLAG: the image mean differs from the reference's by more than %.3g%% plus 3 standard "
        "deviations of the reference's noise%s\n",
        100.0 * a.mean_tolerance, f.ref_mean_sigma ? "" : " (no variance image: noise taken as 0)");
  if (!a.side_by_side.empty()) {
    write_png(a.side_by_side, side_by_side(x, ref, a.exposure));
    std::printf("wrote %s (image | reference | relative error, log scale 1e-5..1)\n",
                a.side_by_side.c_str());
  }
  return 0;
}

}  // namespace

Command add_compare_command(CLI::App& app) {
  auto a = std::make_shared<CompareArgs>();
  CLI::App* cmd = app.add_subcommand(
      "compare",
      "relMSE, RMSE, image means and largest pixel error of an image against a reference");
  cmd->add_option("image", a->image, "Image (EXR)")->required();
  cmd->add_option("reference", a->reference, "Reference (EXR)")->required();
  cmd->add_option("--side-by-side", a->side_by_side,
                  "Also write a PNG: image, reference and a per-pixel error heat map");
  cmd->add_option("--exposure", a->exposure, "Exposure of the side-by-side PNG, in stops")
      ->default_val(0.0f);
  cmd->add_option("--variance", a->variance,
                  "Per-pixel variance of the reference's pixel means (EXR; default: the "
                  "variance.exr beside a reference named total.exr), for the noise of its mean")
      ->check(CLI::ExistingFile);
  cmd->add_option("--mean-tolerance", a->mean_tolerance,
                  "Flag an image mean off the reference's by more than this fraction plus 3 "
                  "standard deviations of the reference's noise")
      ->default_val(0.01)
      ->check(CLI::NonNegativeNumber);
  return {cmd, [a] { return run_compare(*a); }};
}

}  // namespace rg::cli
