// The hard scenes of scenes/hard/ (written by its generate_hard.py): each rendered with
// the defaults, validation on, and held to the stored path-traced reference within the
// relMSE bound stated per scene and with every term's image mean (its flux, which
// relMSE hardly sees) within 1% or the stated bound; or, for the sealed room behind a
// 1 mm wall, to exact black.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include "host/base/image.h"
#include "host/base/metrics.h"
#include "host/opencl/cl_context.h"
#include "host/reference/path_tracer.h"
#include "host/render/render.h"
#include "host/scene/scene_generator.h"
#include "tests/test_scenes.h"

namespace rg {
namespace {

constexpr int kTotal = RG_NUM_TERMS;  // in a case's bound lists: the total image

struct HardCase {
  const char* scene;
  // relMSE bounds, of the total (kTotal) or of single terms.
  std::vector<std::pair<int, double>> relmse;
  // Every term's image mean and the total's must be within 1% of the reference's
  // (FluxStats::mean_differs: 1% plus 3 sigma of the reference's noise, which
  // variance.exr gives for the total), except the known biases listed here, each with
  // its own bound on |mean ratio - 1|.
  std::vector<std::pair<int, double>> mean_bounds = {};
  // The reference path tracer hit the emitter too rarely for its emitted term to mean
  // anything (tiny-light: 4 of 33M samples); that term is held to the analytic flux of
  // the unhidden emitters instead, and the total to the reference's other terms plus it.
  bool analytic_emitted = false;
  // The error estimate's check (test::expect_error_estimate_matches): per term and in
  // total within `estimate_factor` of the true relMSE, or the total alone where
  // `estimate_terms` is false. 2 and true but where a case documents the estimate's
  // known failure there (a regression bound, about 1.25x what it measures).
  double estimate_factor = 2.0;
  bool estimate_terms = true;
};

// relMSE bounds: about 1.5x the relMSE each scene has at the defaults on this machine,
// and at most the hard scenes' goal of 0.002, which holds nested-glass (0.00181) and
// glass-pane (0.00161) itself (measured values in the comments, with what they were
// before, the issue 15 notes have the tables). The references whose own
// noise was above 5e-4 were rendered longer first (README): with 8192 spp, tir-slab,
// nested-glass and mirror-mirror measured about 0.002 above their error from the
// reference's noise alone. The two cases that were wrong (thin wall, flipped wall) have
// their own tests below, held to what is right. The mean bounds beyond 1% are
// regression bounds too (about 1.5x the measured |ratio - 1|, in the comments): biases
// of the estimates that the accuracy work has to remove, or the render's own noise where
// seeds 1 to 4 spread that far. Where a figure has "px" after it, it is from before the
// anti-aliased pixels' samples became two independent halves (selective_aa.h): e.g.
// 0.00044 px 0.00026 is what the total measured before and after that.
const HardCase kCases[] = {
    // 0.00044 px 0.00026 (0.00081): the light in the ceiling's plane
    {"flush-light", {{kTotal, 0.0004}}},
    // 0.00043 px 0.00027: the light laid on the whole ceiling, in its plane. Indirect relMSE 0.0090
    // and mean +1.9% while the G-buffer gave the ceiling the ties in the light's pixels
    // (their gather points added its light), +1.0% while the gather's rays did (floor
    // points saw the ceiling's light there); now 0.00043 and +0.0%.
    {"coplanar-light", {{kTotal, 0.0004}}},
    // 0.00059 px 0.00049 (0.0025 while the density estimate counted the quads' area on
    // top of the floor's: indirect -4.3..-6.6%, now +0.3..+0.6%)
    {"coplanar-quads", {{kTotal, 0.00075}}},
    // A 1 mm^2 light: direct 0.00045 px 0.00056 (0.0020; seeds 1..3 0.00050..0.00056, its
    // hard shadows' edge pixels, where one well-spread run of 9 had missed less than two
    // independent halves do), indirect 0.00054 px 0.00048 (0.00084)
    {"tiny-light", {{RG_TERM_DIRECT, 0.00085}, {RG_TERM_INDIRECT, 0.0008}}, {}, true},
    // 0.0016 px 0.0014 (0.0047; direct 0.0012 px 0.00091, was 0.0062: the light's grazing
    // near field). Caustic -1.1..-2.2% (-3.0..-4.1% against the 131072-spp reference);
    // direct +0.5..+1.7% over seeds 1..4 (+0.15..+0.9% px, seed-independent then): the
    // pixels next to the light, where its 1/r^2 peak makes the once-sampled pixels' centres
    // read +1.0% and the anti-aliased ones' samples scatter.
    {"subpixel-light", {{kTotal, 0.002}}, {{RG_TERM_CAUSTIC, 0.033}, {RG_TERM_DIRECT, 0.026}}},
    {"large-light",
     {{kTotal, 0.0008}},           // 0.00050 (0.0153; direct 0.00081, was 0.052: 64
                                   // points of a ceiling-sized light, now only its shadows)
     {{RG_TERM_DIRECT, 0.0125}}},  // -0.35..-0.82% (was -2.2..-3.4%)
    {"grazing-light", {{kTotal, 0.0017}}},  // 0.00115 (0.0032): 1 degree from edge-on, 1 mm
                                            // from the wall
    // 0.00076 (0.0060; 0.0035 at caustic k 64, 0.0017 at k 128: its caustic estimate's
    // noise, now from up to 1024 photons: photon_settings.h)
    {"tir-slab", {{kTotal, 0.0012}}},
    // 0.00181 (0.0082; 0.0023 at caustic k 64, 0.00197 at k 128); emitted 0.0014 from
    // the 64 chains a pixel through two glass spheres, caustic 0.0018. Indirect mean
    // -0.4..-0.6% (-0.7..-1.0% while the gather's rays started a texel off the surface:
    // final_gather.cpp); caustic -0.8% (-0.2..0% at k 128: the wider estimate's blur).
    {"nested-glass", {{kTotal, 0.002}}},
    // 0.00061 px 0.00043 (0.0017). Every pixel is seen through the glass and anti-aliased;
    // the caustic's mean is +1.0..+2.7% over seeds 1..4 (-0.7..+1.9% px).
    {"camera-in-glass", {{kTotal, 0.00065}}, {{RG_TERM_CAUSTIC, 0.04}}},
    // 0.00068 (0.0034; 0.0011 while each caustic estimate widened to 512 photons up to two
    // pixels' footprint, its caustic 0.0047, 0.0027 now): chains cut at depth 16 or weight
    // 1e-3
    {"mirror-mirror", {{kTotal, 0.001}}},
    // 0.00043 (0.0013; 0.00088, 0.00083 px): zero-area, needle, duplicate, non-manifold.
    // The fin's pixels by its 120-degree apex read twice the reference's indirect (0.14
    // against 0.07): from points of one quad by the apex, the final gather took the plane
    // of the quad behind it as a wall across the room's open front, and the unlit back of
    // a two-sided quad where its back triangle came first (gather_resolve.comp,
    // FinalGather.TwoSidedFinMatchesCpuRayCast); indirect 0.00090 -> 0.00047, and the
    // error estimate's total 0.48 -> 0.95 of the true. Before, 0.00072 while the gather's
    // rays started a texel off the surface, which hid part of the apex. Indirect mean
    // -0.3..0% (+0.1..+0.3% before; -2.0..-3.0% while its duplicate triangles' area was
    // counted twice).
    {"degenerate", {{kTotal, 0.00065}}},
    // The three cases of issue 15 item 5, added at what they measured (nothing tuned to
    // them). The error estimate overstated the pixel samples' noise on two of them (px:
    // t-junction's direct estimate 2.6 times its true relMSE, wide-strip's total 3.4 and
    // direct 6.8 times): the even and odd ranks of one run of 9 samples lie in a pixel's
    // upper and lower halves, so along a horizontal edge they differed by far more than
    // the 9 missed by (selective_aa.h). Now within 1.1x and 1.3x.
    // 0.00045 px 0.00044: a partition meeting floor, ceiling and back wall at
    // T-junctions; indirect mean +0.1..+0.6%, no leak.
    {"t-junction", {{kTotal, 0.0007}}},
    // 0.0016: the room lit through a glass pane (0.0026, above the goal, at caustic k
    // 128: its caustic 0.0038 was the k-NN estimate's noise, 0.0020 from 512 photons)
    // and emitted 0.00047 (the light seen through the pane's 1 cm front face, narrower than a
    // pixel: 0.0040 while no chain ran beside the glass the samples saw, 0.0011 while the chains
    // there were uniform over the pixel, gather_points.h; the terms are not judged). The direct
    // light that passes the pane's edges is 3.5..7% low (the mean bound: 1.5x that).
    {"glass-pane", {{kTotal, 0.002}}, {{RG_TERM_DIRECT, 0.105}}, false, 2.0, false},
    // 0.00017 px 0.00023: a 128 x 16 image at 110 degrees across; its direct 0.000079 px
    // 0.00017 along one long horizontal edge, where the one run of 9 happened to miss
    // little.
    {"wide-strip", {{kTotal, 0.00035}}},
};

// For gtest's test names and messages: the scene, not the struct's bytes.
void PrintTo(const HardCase& c, std::ostream* os) {
  *os << c.scene;
}

const char* term_name(int t) {
  return t == kTotal ? "total" : kTermNames[t];
}

// The mean of each channel, as a flux_stats against itself gives it.
std::array<double, 3> image_mean(const Image& img) {
  return flux_stats(img, img).mean;
}

class HardScene : public ::testing::TestWithParam<HardCase> {};

TEST_P(HardScene, MatchesReference) {
  const HardCase& c = GetParam();
  const std::string dir = test::source_path(std::string("scenes/hard/") + c.scene);
  const Scene s = load_scene(dir);
  const RenderResult r = test::render_checked(s, RenderOptions());
  auto image = [&](int t) -> const Image& { return t == kTotal ? r.total : r.terms[t]; };
  auto reference = [&](int t) { return read_image(dir + "/reference/" + term_name(t) + ".exr"); };
  for (const auto& [t, bound] : c.relmse) {
    const double e = relmse(image(t), reference(t));
    std::printf("%s: %s relMSE %.3g (bound %.3g)\n", c.scene, term_name(t), e, bound);
    EXPECT_LT(e, bound) << c.scene << " " << term_name(t);
  }
  const Image variance = read_image(dir + "/reference/variance.exr");
  for (int t = 0; t <= kTotal; ++t) {
    double bound = 0.01;
    for (const auto& [bt, b] : c.mean_bounds)
      if (bt == t) bound = b;
    Image ref = reference(t);
    if (c.analytic_emitted && (t == RG_TERM_EMITTED || t == kTotal)) {
      // The reference's emitted term replaced by the analytic one, spread evenly (only
      // the mean is compared).
      const Image ref_emitted = reference(RG_TERM_EMITTED);
      const std::array<double, 3> flux = test::unhidden_emitter_flux(s, ref.height);
      for (std::size_t p = 0; p < ref.pixels(); ++p)
        for (int ch = 0; ch < 3; ++ch)
          ref.rgb[3 * p + ch] += static_cast<float>(flux[ch] / static_cast<double>(ref.pixels())) -
                                 ref_emitted.rgb[3 * p + ch];
    }
    const FluxStats f = flux_stats(image(t), ref, t == kTotal ? &variance : nullptr);
    std::printf("%s: %s mean / reference %.4f %.4f %.4f (bound %.3g)\n", c.scene, term_name(t),
                f.ratio(0), f.ratio(1), f.ratio(2), bound);
    EXPECT_FALSE(f.mean_differs(bound)) << c.scene << " " << term_name(t) << " mean";
  }
  test::expect_error_estimate_matches(r, dir, c.scene, c.estimate_terms, c.estimate_factor);
}

INSTANTIATE_TEST_SUITE_P(Scenes, HardScene, ::testing::ValuesIn(kCases),
                         [](const ::testing::TestParamInfo<HardCase>& i) {
                           std::string n;
                           for (const char* p = i.param.scene; *p; ++p)
                             if (*p != '-') n += *p;
                           return n;
                         });

// The light of subpixel-light covers about half a pixel at 64 x 64 directly and as
// much in the mirror panel: the emitted term's image mean (resolution-independent: a
// mean over the image plane) within 1% of the reference's at every resolution from
// 32^2, where each image is a tenth of a pixel, to 512^2. The reference (262144 spp at
// 64^2) saw the light in about 2.8e5 samples: its mean's own noise is about 0.2%. The
// other terms do not change the emitted one, so they run at a fraction of their cost.
TEST(HardScene, SubPixelLightsEmittedFluxHoldsAtEveryResolution) {
  const std::string dir = test::source_path("scenes/hard/subpixel-light");
  const Scene s = load_scene(dir);
  const std::array<double, 3> ref = image_mean(read_image(dir + "/reference/emitted.exr"));
  RenderOptions o;
  o.photons.global_photons = o.photons.caustic_photons = 1000;
  o.light_samples = 1;
  o.directions = 4;
  for (int res : {32, 64, 128, 256, 512}) {
    o.width = o.height = res;
    const std::array<double, 3> m = image_mean(test::render_checked(s, o).terms[RG_TERM_EMITTED]);
    std::printf("subpixel-light %dx%d: emitted mean / reference %.4f\n", res, res, m[0] / ref[0]);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(m[c] / ref[c], 1.0, 0.01) << res << " " << c;
  }
}

// coplanar-light's light lies on the ceiling, in its plane: each pixel wholly inside its
// image (its emitted term exactly the light's radiance in the render, whose emitters'
// images give the tie to the emitter) must show exactly that in the stored reference
// and in a fresh path-traced image too, where the BVH's closest hit gives it the tie.
// Before, the path tracer met the ceiling in about half of its samples there: 2 of the
// Cornell box's 340 such pixels showed the light at 256^2.
std::vector<bool> pixels_at(const Image& img, float le) {
  std::vector<bool> at;
  for (std::size_t i = 0; i < img.rgb.size(); i += 3)
    at.push_back(std::abs(img.rgb[i] - le) <= 1e-4f * le);
  return at;
}

TEST(HardScene, LightOnTheCeilingWinsTheTiesEverywhere) {
  const std::string dir = test::source_path("scenes/hard/coplanar-light");
  const Scene s = load_scene(dir);
  const std::vector<std::uint8_t> emits = s.emitter_flags();
  const auto light = std::find(emits.begin(), emits.end(), 1) - emits.begin();
  ASSERT_LT(static_cast<std::size_t>(light), emits.size());
  const float le = s.materials[s.tri_material[static_cast<std::size_t>(light)]].emission[0];
  RenderOptions o;
  o.photons.global_photons = o.photons.caustic_photons = 1000;
  o.light_samples = 1;
  o.directions = 4;
  const std::vector<bool> render = pixels_at(test::render_checked(s, o).terms[RG_TERM_EMITTED], le);
  const std::vector<bool> stored = pixels_at(read_image(dir + "/reference/emitted.exr"), le);
  ClContext cl;
  ReferenceOptions ro;
  ro.spp = 4;
  ro.progress = false;
  const std::vector<bool> traced =
      pixels_at(render_reference(cl, s, ro).terms[RG_TERM_EMITTED], le);
  std::size_t inside = 0, stored_short = 0, traced_short = 0;
  for (std::size_t i = 0; i < render.size(); ++i) {
    if (!render[i]) continue;
    ++inside;
    stored_short += !stored[i];
    traced_short += !traced[i];
  }
  std::printf(
      "coplanar-light: %zu pixels inside the light; %zu of them short in the stored "
      "reference, %zu in a 4-spp trace\n",
      inside, stored_short, traced_short);
  EXPECT_GT(inside, 20u);
  EXPECT_EQ(stored_short, 0u);
  EXPECT_EQ(traced_short, 0u);
}

// A lit room and a sealed dark one share a 1 mm wall; the camera is in the dark one.
// Light can reach it by no path, so every term must be exactly zero.
std::size_t lit_values(const Image& img) {
  std::size_t lit = 0;
  for (float v : img.rgb) lit += v != 0.0f;
  return lit;
}

// The shadow maps, the gather chains and the caustic map leak nothing through it; nor
// does the indirect term: the global map's k-NN used to take photons from the lit room's
// floor, ceiling and back wall, 1 mm away and facing the same way, into the dark room's
// lattice, so every pixel of the indirect term was lit; the visibility star
// (cl/visibility_star.h) keeps them out. An image of exact zeros has no noise either, and
// its error estimate says so. (One render for all terms.)
TEST(HardScene, ThinWallLeaksNoLight) {
  const Scene s = load_scene(test::source_path("scenes/hard/thin-wall"));
  const RenderResult r = test::render_checked(s, RenderOptions());
  ASSERT_GT(r.gather_points, 0u);
  for (int t = 0; t < RG_NUM_TERMS; ++t) EXPECT_EQ(lit_values(r.terms[t]), 0u) << kTermNames[t];
  EXPECT_EQ(r.error_estimate.total, 0.0);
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

// Resets the process's peak resident set to what it holds now; false where the kernel
// refuses.
bool reset_peak_rss() {
  std::ofstream f("/proc/self/clear_refs");
  f << "5";
  f.close();
  return static_cast<bool>(f);
}

// VmHWM, the peak resident set since the last reset, in MiB; -1 where it is not found.
double peak_rss_mib() {
  std::ifstream f("/proc/self/status");
  for (std::string line; std::getline(f, line);)
    if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;  // kB
  return -1.0;
}

// A million-triangle mesh (the Cornell box with a 1M-triangle sphere) renders in bounded
// memory, and to the image of the same room with a 10k-triangle sphere (at 64x64 the two
// spheres differ by less than a pixel; measured relMSE 2.1e-5 between them, photon noise
// mostly, and peak RSS 923 MiB; 4.9e-5 and 1057 MiB at 29865c9). The process runs other
// tests too, so the peak resident set is reset at the start and read from VmHWM. The
// sphere's triangles are finer than the lattice spacing, so they share their corners'
// estimates (irradiance on the model: 7.3 s here, 85 s when each triangle had three of
// its own).
TEST(HardScene, MillionTriangleMeshRendersInBoundedMemory) {
  ASSERT_TRUE(reset_peak_rss()) << "cannot reset the peak resident set (/proc/self/clear_refs)";
  RenderOptions o;
  o.width = o.height = 64;
  o.photons.global_photons = 250000;
  auto render = [&](unsigned tris) { return test::render_checked(tessellated_room(tris), o); };
  const Image coarse = render(10000).total;
  const RenderResult fine = render(1000000);
  const double peak_mib = peak_rss_mib();
  ASSERT_GT(peak_mib, 0.0) << "no VmHWM in /proc/self/status";
  const double e = relmse(fine.total, coarse);
  std::printf("1M-triangle room: relMSE %.3g against the 10k one, peak RSS %.0f MiB\n", e,
              peak_mib);
  for (const StageTime& st : fine.stages)
    std::printf("  %-32s %8.3f s host %8.3f s device\n", st.name.c_str(), st.host_seconds,
                st.device_seconds);
  EXPECT_LT(e, 2e-4);
  EXPECT_LT(peak_mib, 1600.0);  // about 1.5x the measured peak
}

}  // namespace
}  // namespace rg
