// `rastergi compare`: an image's error against a reference, and a side-by-side view.
#include <cstdio>
#include <memory>

#include "host/base/image.h"
#include "host/base/metrics.h"
#include "host/cli/command.h"

namespace rg::cli {
namespace {

struct CompareArgs {
  std::string image, reference, side_by_side;
  float exposure = 0.0f;
};

int run_compare(const CompareArgs& a) {
  const Image x = read_image(a.image), ref = read_image(a.reference);
  const ErrorStats e = compare_images(x, ref);
  std::printf("relMSE %.6g  RMSE %.6g\n", e.relmse, e.rmse);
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
  CLI::App* cmd = app.add_subcommand("compare", "relMSE and RMSE of an image against a reference");
  cmd->add_option("image", a->image, "Image (EXR)")->required();
  cmd->add_option("reference", a->reference, "Reference (EXR)")->required();
  cmd->add_option("--side-by-side", a->side_by_side,
                  "Also write a PNG: image, reference and a per-pixel error heat map");
  cmd->add_option("--exposure", a->exposure, "Exposure of the side-by-side PNG, in stops")
      ->default_val(0.0f);
  return {cmd, [a] { return run_compare(*a); }};
}

}  // namespace rg::cli
