// The reference path tracer (host/reference/path_tracer.h) against analytic results
// (pbrt-style furnace boxes) and against the stored Cornell box reference; and the
// invariants every render keeps: the four terms sum to the total, nothing is NaN or
// Inf, a seed reproduces an image.
#include <gtest/gtest.h>

#include <cmath>

#include "cl/photon_types.h"
#include "host/base/embedded_files.h"
#include "host/base/image.h"
#include "host/base/metrics.h"
#include "host/opencl/cl_context.h"
#include "host/reference/path_tracer.h"
#include "tests/test_scenes.h"

namespace rg {
namespace {

double mean(const Image& img) {
  double s = 0.0;
  for (float v : img.rgb) s += v;
  return s / static_cast<double>(img.rgb.size());
}

ReferenceResult trace(const Scene& scene, unsigned spp, unsigned seed = 1, int res = 0) {
  ClContext cl;
  ReferenceOptions o;
  o.spp = spp;
  o.seed = seed;
  o.width = o.height = res;
  o.progress = false;
  return render_reference(cl, scene, o);
}

void expect_terms_sum_to_total(const ReferenceResult& r) {
  double worst = 0.0;
  for (std::size_t i = 0; i < r.total.rgb.size(); ++i) {
    double sum = 0.0;
    for (const Image& t : r.terms) sum += t.rgb[i];
    worst = std::max(worst, std::fabs(sum - r.total.rgb[i]) / (std::fabs(r.total.rgb[i]) + 1e-3));
  }
  // The kernel accumulates the total on its own; only float rounding may separate them.
  EXPECT_LT(worst, 1e-4);
}

void expect_finite(const ReferenceResult& r) {
  for (const Image* img :
       {&r.total, &r.variance, &r.terms[0], &r.terms[1], &r.terms[2], &r.terms[3]})
    for (float v : img->rgb) ASSERT_TRUE(std::isfinite(v));
}

Scene furnace(const std::string& inner) {
  test::MemoryFiles f = test::furnace_scene(inner, 32, 1);
  return load_scene_from(f, "f/scene.json");
}

// Walls of albedo 0.5 emitting 0.5: L = 0.5 + 0.5 L, so L = 1 everywhere. Seen directly,
// the terms are exact too: emitted 0.5, direct 0.5 * 0.5, indirect the remaining 0.25.
TEST(Furnace, ClosedBoxIsOneAndSplitsExactly) {
  ReferenceResult r = trace(furnace(""), 512);
  EXPECT_NEAR(mean(r.total), 1.0, 0.01);
  EXPECT_NEAR(mean(r.terms[RG_TERM_EMITTED]), 0.5, 1e-6);
  EXPECT_NEAR(mean(r.terms[RG_TERM_DIRECT]), 0.25, 0.005);
  EXPECT_NEAR(mean(r.terms[RG_TERM_INDIRECT]), 0.25, 0.005);
  EXPECT_EQ(mean(r.terms[RG_TERM_CAUSTIC]), 0.0);
  expect_terms_sum_to_total(r);
  expect_finite(r);
}

// A perfect mirror or lossless glass object changes where light goes, never how much:
// the radiance stays 1 (every pixel, through the object or not).
TEST(Furnace, MirrorInsideStillGivesOne) {
  ReferenceResult r = trace(furnace("mirror"), 512);
  EXPECT_NEAR(mean(r.total), 1.0, 0.01);
  EXPECT_GT(mean(r.terms[RG_TERM_CAUSTIC]), 0.0);  // the walls see the mirror
  expect_terms_sum_to_total(r);
  expect_finite(r);
}

TEST(Furnace, GlassInsideStillGivesOne) {
  ReferenceResult r = trace(furnace("glass"), 512);
  EXPECT_NEAR(mean(r.total), 1.0, 0.01);
  EXPECT_GT(mean(r.terms[RG_TERM_CAUSTIC]), 0.0);
  expect_terms_sum_to_total(r);
  expect_finite(r);
}

TEST(Reference, SeedReproducesImageExactly) {
  Scene s = load_scene(test::source_path("scenes/cornell-caustics"));
  ReferenceResult a = trace(s, 8, 5, 32), b = trace(s, 8, 5, 32), c = trace(s, 8, 6, 32);
  EXPECT_EQ(a.total.rgb, b.total.rgb);
  for (int t = 0; t < 4; ++t) EXPECT_EQ(a.terms[t].rgb, b.terms[t].rgb);
  EXPECT_NE(a.total.rgb, c.total.rgb);
}

TEST(Reference, CausticsSceneTermsSumAndStayFinite) {
  ReferenceResult r = trace(load_scene(test::source_path("scenes/cornell-caustics")), 16, 1, 64);
  expect_terms_sum_to_total(r);
  expect_finite(r);
  EXPECT_GT(mean(r.terms[RG_TERM_CAUSTIC]), 0.0);
}

// A fresh low-resolution render against the stored 256x256 reference, box-filtered to
// the same pixels: the squared differences over the two images' variances should come
// to 1 if both are unbiased estimates of the same image. A bias anywhere (a wrong term,
// a lost path) drives it far above 1 at these sample counts.
TEST(Reference, LowResolutionAgreesWithStoredReferenceWithinNoise) {
  const std::string dir = test::source_path("scenes/cornell-box/reference");
  Image ref = downsample(read_image(dir + "/total.exr"), 4);
  Image ref_var = downsample(read_image(dir + "/variance.exr"), 4);
  for (float& v : ref_var.rgb) v /= 16.0f;  // variance of a mean of 16 independent pixels
  ReferenceResult r = trace(load_scene(test::source_path("scenes/cornell-box")), 256, 77, 64);
  // Ratio of sums, each weighted like relMSE: the per-pixel variance from 256 samples
  // is too noisy to divide by pixel by pixel (E[1/v] > 1/E[v] would inflate it).
  double err = 0.0, noise = 0.0;
  for (std::size_t i = 0; i < r.total.rgb.size(); ++i) {
    const double d = static_cast<double>(r.total.rgb[i]) - ref.rgb[i];
    const double w = 1.0 / (static_cast<double>(ref.rgb[i]) * ref.rgb[i] + 0.01);
    err += d * d * w;
    noise += (static_cast<double>(r.variance.rgb[i]) + ref_var.rgb[i]) * w;
  }
  const double chi = err / noise;
  EXPECT_GT(chi, 0.8);
  EXPECT_LT(chi, 1.25);
  std::printf("mean normalised squared difference: %.3f (expected 1)\n", chi);
  for (int t = 0; t < 4; ++t) {
    Image rt = downsample(read_image(dir + "/" + kTermNames[t] + ".exr"), 4);
    EXPECT_LT(relmse(r.terms[t], rt), 0.01) << kTermNames[t];
  }
}

}  // namespace
}  // namespace rg
