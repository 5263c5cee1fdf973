// The render flag table (host/cli/render_flags.h): the arguments it spells for any
// options parse back, through the flags it declares, to the same options (what keeps
// render.json's command and the bench's child runs true), and the photon stage's flags
// are the same flags in `render` and in `photons`.
#include "host/cli/render_flags.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

namespace rg::cli {
namespace {

RenderOptions parsed(const std::vector<std::string>& args) {
  CLI::App app;
  RenderOptions o;
  add_render_flags(app, o);
  std::vector<std::string> reversed(args.rbegin(), args.rend());  // CLI11's order
  app.parse(reversed);
  return o;
}

void expect_same(const RenderOptions& a, const RenderOptions& b) {
  EXPECT_EQ(a.photons.global_photons, b.photons.global_photons);
  EXPECT_EQ(a.photons.caustic_photons, b.photons.caustic_photons);
  EXPECT_EQ(a.photons.k_global, b.photons.k_global);
  EXPECT_EQ(a.photons.irradiance_count, b.photons.irradiance_count);
  EXPECT_EQ(a.photons.k_caustic, b.photons.k_caustic);
  EXPECT_EQ(a.photons.lattice_spacing, b.photons.lattice_spacing);
  EXPECT_EQ(a.light_samples, b.light_samples);
  EXPECT_EQ(a.shadow_res, b.shadow_res);
  EXPECT_EQ(a.directions, b.directions);
  EXPECT_EQ(a.gather_res, b.gather_res);
  EXPECT_EQ(a.gather_method, b.gather_method);
  EXPECT_EQ(a.spp, b.spp);
  EXPECT_EQ(a.aa.extra, b.aa.extra);
  EXPECT_EQ(a.seed, b.seed);
  EXPECT_EQ(a.width, b.width);
  EXPECT_EQ(a.height, b.height);
  EXPECT_EQ(a.serial, b.serial);
}

TEST(RenderFlags, SpelledArgumentsParseBackToTheSameOptions) {
  const RenderOptions defaults;
  expect_same(parsed(render_args(defaults)), defaults);

  RenderOptions o;  // every flag away from its default
  o.photons.global_photons = 12345;
  o.photons.caustic_photons = 0;
  o.photons.k_global = 50;
  o.photons.irradiance_count = 400;
  o.photons.k_caustic = 32;
  o.photons.lattice_spacing = 1.2345678e-7f;  // not representable in 6 decimals
  o.light_samples = 7;
  o.shadow_res = 128;
  o.directions = 9;
  o.gather_res = 64;
  o.gather_method = GatherMethod::peel;
  o.spp = 3;
  o.aa.extra = 2;
  o.seed = 4000000000u;
  o.width = 17;
  o.height = 19;
  o.serial = true;
  const std::vector<std::string> args = render_args(o);
  expect_same(parsed(args), o);
  // Unset values are not spelled: the scene's size, the derived lattice spacing.
  const std::vector<std::string> plain = render_args(defaults);
  for (const char* flag : {"--width", "--height", "--irradiance-spacing", "--serial"})
    EXPECT_EQ(std::count(plain.begin(), plain.end(), flag), 0) << flag;
}

TEST(RenderFlags, PhotonFlagsAreTheRendersToo) {
  CLI::App render, photons;
  RenderOptions o;
  PhotonStageSettings s;
  add_render_flags(render, o);
  add_photon_flags(photons, s);
  for (const CLI::Option* opt : photons.get_options()) {
    if (opt->get_name() == "--help") continue;
    EXPECT_NO_THROW(render.get_option(opt->get_name())) << opt->get_name();
  }
  EXPECT_GE(photons.get_options().size(), 7u);  // six flags and --help
}

}  // namespace
}  // namespace rg::cli
