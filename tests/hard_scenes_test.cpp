// The hard scenes of scenes/hard/ (written by its generate_hard.py): each rendered with
// the defaults, validation on, and held to the stored path-traced reference within the
// bound stated per scene, or, for the sealed room behind a 1 mm wall, to exact black.
#include <gtest/gtest.h>

#include <sys/resource.h>

#include <cstdio>
#include <ostream>

#include "host/base/image.h"
#include "host/base/metrics.h"
#include "host/reference/path_tracer.h"
#include "host/render/render.h"
#include "host/scene/scene_generator.h"
#include "tests/test_scenes.h"

namespace rg {
namespace {

struct HardCase {
  const char* scene;
  double bound;            // on the relMSE of the total (or of each term in `terms`)
  std::vector<int> terms;  // empty: the total
};

// Regression bounds: about twice the relMSE each scene has at the defaults on this
// machine (measured values in the comments; the issue 7 notes have them all). They say
// "no worse than now"; the two cases that were wrong (thin wall, flipped wall) have
// their own tests below, held to what is right.
const HardCase kCases[] = {
    {"flush-light", 0.003, {}},                 // 0.0013: the light in the ceiling's plane
    {"coplanar-quads", 0.006, {}},              // 0.0031: z-fighting, same material
    {"tiny-light", 0.004, {RG_TERM_DIRECT}},    // 0.0020: 1 mm^2 light (emitted: sub-pixel)
    {"tiny-light", 0.002, {RG_TERM_INDIRECT}},  // 0.00084
    {"large-light", 0.03, {}},       // 0.0155: direct from 64 points of a ceiling-sized light
                                     // (direct 0.052, 0.025, 0.0053 at S = 64, 256, 1024)
    {"grazing-light", 0.008, {}},    // 0.0042: 1 degree from edge-on, 1 mm from the wall
    {"tir-slab", 0.012, {}},         // 0.0060 (the reference's own noise: 0.002)
    {"nested-glass", 0.02, {}},      // 0.0093 (reference noise 0.002)
    {"camera-in-glass", 0.004, {}},  // 0.0017
    {"mirror-mirror", 0.008, {}},    // 0.0040: chains cut at depth 16 or weight 1e-3
    {"degenerate", 0.004, {}},       // 0.0019: zero-area, needle, duplicate, non-manifold
};

// For gtest's test names and messages: the scene, not the struct's bytes.
void PrintTo(const HardCase& c, std::ostream* os) {
  *os << c.scene;
}

class HardScene : public ::testing::TestWithParam<HardCase> {};

TEST_P(HardScene, MatchesReference) {
  const HardCase& c = GetParam();
  const std::string dir = test::source_path(std::string("scenes/hard/") + c.scene);
  const Scene s = load_scene(dir);
  const RenderResult r = test::render_checked(s, RenderOptions());
  if (c.terms.empty()) {
    const double e = relmse(r.total, read_image(dir + "/reference/total.exr"));
    std::printf("%s: total relMSE %.3g (bound %.3g)\n", c.scene, e, c.bound);
    EXPECT_LT(e, c.bound) << c.scene;
  }
  for (int t : c.terms) {
    const double e = relmse(r.terms[t], read_image(dir + "/reference/" + kTermNames[t] + ".exr"));
    std::printf("%s: %s relMSE %.3g (bound %.3g)\n", c.scene, kTermNames[t], e, c.bound);
    EXPECT_LT(e, c.bound) << c.scene << " " << kTermNames[t];
  }
}

INSTANTIATE_TEST_SUITE_P(Scenes, HardScene, ::testing::ValuesIn(kCases),
                         [](const ::testing::TestParamInfo<HardCase>& i) {
                           std::string n;
                           for (const char* p = i.param.scene; *p; ++p)
                             if (*p != '-') n += *p;
                           for (int term : i.param.terms) n += std::string("_") + kTermNames[term];
                           return n;
                         });

// A lit room and a sealed dark one share a 1 mm wall; the camera is in the dark one.
// Light can reach it by no path, so every term must be exactly zero.
std::size_t lit_values(const Image& img) {
  std::size_t lit = 0;
  for (float v : img.rgb) lit += v != 0.0f;
  return lit;
}

// The shadow maps, the gather chains and the caustic map leak nothing through it.
TEST(HardScene, ThinWallLeaksNoDirectEmittedOrCausticLight) {
  const Scene s = load_scene(test::source_path("scenes/hard/thin-wall"));
  const RenderResult r = test::render_checked(s, RenderOptions());
  ASSERT_GT(r.gather_points, 0u);
  for (int t : {RG_TERM_EMITTED, RG_TERM_DIRECT, RG_TERM_CAUSTIC})
    EXPECT_EQ(lit_values(r.terms[t]), 0u) << kTermNames[t];
}

// The global map's k-NN used to take photons from the lit room's floor, ceiling and
// back wall, 1 mm away and facing the same way, into the dark room's lattice, so every
// pixel of the indirect term was lit; the visibility star (cl/visibility_star.h) keeps
// them out.
TEST(HardScene, ThinWallLeaksNoIndirectLight) {
  const Scene s = load_scene(test::source_path("scenes/hard/thin-wall"));
  const RenderResult r = test::render_checked(s, RenderOptions());
  EXPECT_EQ(lit_values(r.terms[RG_TERM_INDIRECT]), 0u);
}

// The back wall is wound facing out of the room. The path tracer shades diffuse surfaces
// on both sides; rastergi used to keep irradiance for the front face only, so the wall's
// light was missing from the indirect term (relMSE 0.025, total 0.0124). Now a triangle
// that photons reach from behind gets a lattice on that side too (measured 0.0013).
TEST(HardScene, FlippedWallMatchesReference) {
  const std::string dir = test::source_path("scenes/hard/flipped-wall");
  const RenderResult r = test::render_checked(load_scene(dir), RenderOptions());
  EXPECT_LT(relmse(r.total, read_image(dir + "/reference/total.exr")), 0.003);
}

// A million-triangle mesh (the Cornell box with a 1M-triangle sphere) renders in bounded
// memory, and to the image of the same room with a 10k-triangle sphere (at 64x64 the two
// spheres differ by less than a pixel; measured relMSE 6.2e-5 between them, photon noise
// mostly, and peak RSS 1316 MiB). ctest runs each test in a process of its own, so the
// peak resident set is this test's.
TEST(HardScene, MillionTriangleMeshRendersInBoundedMemory) {
  RenderOptions o;
  o.width = o.height = 64;
  o.photons.global_photons = 250000;
  auto render = [&](unsigned tris) { return test::render_checked(tessellated_room(tris), o); };
  const Image coarse = render(10000).total;
  const RenderResult fine = render(1000000);
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  const double peak_mib = static_cast<double>(ru.ru_maxrss) / 1024.0;  // KiB on Linux
  const double e = relmse(fine.total, coarse);
  std::printf("1M-triangle room: relMSE %.3g against the 10k one, peak RSS %.0f MiB\n", e,
              peak_mib);
  for (const StageTime& st : fine.stages)
    std::printf("  %-32s %8.3f s host %8.3f s device\n", st.name.c_str(), st.host_seconds,
                st.device_seconds);
  EXPECT_LT(e, 2e-4);
  EXPECT_LT(peak_mib, 2048.0);  // about 1.5x the measured peak
}

}  // namespace
}  // namespace rg
