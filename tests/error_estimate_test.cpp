// The render's estimate of its own error (host/render/render_error.h): that each stage's
// noise is the halves' half difference it claims to be, computed from the halves run on
// their own; the pixel samples' factors; and the estimate against the true error on the
// Cornell box and two hard scenes at twice the default light samples, directions and AA
// samples (at the defaults, every scene with a reference checks it in its own test:
// test::expect_error_estimate_matches).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include "host/opencl/cl_context.h"
#include "host/opencl/cl_scene.h"
#include "host/render/render.h"
#include "host/render/render_error.h"
#include "host/stages/direct/direct_light.h"
#include "host/stages/direct/light_samples.h"
#include "tests/test_scenes.h"
#include "vk/context.h"
#include "vk/scene_geometry.h"

namespace rg {
namespace {

// The samples of even (parity 0) or odd (1) index.
std::vector<RgLightSample> half_of(const std::vector<RgLightSample>& all, std::size_t parity) {
  std::vector<RgLightSample> out;
  for (std::size_t i = parity; i < all.size(); i += 2) out.push_back(all[i]);
  return out;
}

// The direct term's noise is half the difference of the estimates from the even and the
// odd samples, each run on its own: with the emitters (the ratio estimate, whose samples'
// scale cancels) it is (E_even - E_odd) / 2; without, the samples' powers are those of
// the full set, so each half alone sums half its own estimate and the noise is
// E(even) - E(odd). On the Cornell box's gather points, with 64 samples, in batches.
TEST(ErrorEstimate, DirectNoiseIsTheHalvesDifference) {
  const Scene scene = load_scene(test::source_path("scenes/cornell-box"));
  RenderOptions o;
  o.width = o.height = 48;
  o.directions = 16;
  const RenderResult r = test::render_checked(scene, o);
  ClContext cl;
  const ClScene cs(cl, scene);
  vk::Context ctx(vk::VkOptions{.device = "", .validation = true});
  const vk::SceneGeometry geometry(ctx, scene.triangles);
  const std::vector<RgLightSample> samples = light_samples(scene, cs.arrays, 64, 1);
  const std::vector<DirectEmitter> emitters = direct_emitters(scene, cs.arrays, 64);
  ASSERT_FALSE(emitters.empty());
  DirectLight direct(ctx, geometry, DirectLightSettings{.max_batch_bytes = uint64_t{8} << 20});
  ASSERT_LT(direct.samples_per_batch(), samples.size());  // the sums carry across batches
  for (const bool exact : {true, false}) {
    const std::span<const DirectEmitter> em =
        exact ? std::span(emitters) : std::span<const DirectEmitter>();
    const std::vector<float> full = direct.irradiance(r.points, samples, em);
    const std::vector<float> noise = direct.last_noise();
    const std::vector<float> a = direct.irradiance(r.points, half_of(samples, 0), em);
    const std::vector<float> b = direct.irradiance(r.points, half_of(samples, 1), em);
    ASSERT_EQ(noise.size(), full.size());
    std::size_t checked = 0, off = 0;
    double sum_noise = 0.0;
    for (std::size_t i = 0; i < full.size(); ++i) {
      // A half whose samples all miss the point's hemisphere gives 0 alone, and no noise.
      if (exact && (a[i] == 0.0f || b[i] == 0.0f)) continue;
      const double want = exact ? 0.5 * (a[i] - b[i]) : double{a[i]} - b[i];
      ++checked;
      off += !(std::abs(noise[i] - want) <= 1e-4 * (std::abs(a[i]) + std::abs(b[i])) + 1e-9);
      sum_noise += std::abs(noise[i]);
    }
    std::printf("direct (%s): %zu of %zu values checked, %zu off, mean |noise| %.3g\n",
                exact ? "exact emitters" : "samples alone", checked, full.size(), off,
                sum_noise / static_cast<double>(checked));
    EXPECT_GT(checked, full.size() / 2);
    EXPECT_EQ(off, 0u);
    EXPECT_GT(sum_noise, 0.0);  // the box's shadows are noisy
  }
  EXPECT_EQ(ctx.validation_message_count(), 0u);
}

// A pixel of n samples with values f_s (each weighted 1 / n, as the gather points are):
// the factors give sqrt(n_A n_B) / n (mean of the first n_A = ceil(n/2) - mean of the
// other n_B), for n even and odd; a pixel of one sample gets 0; points of one sample (a specular
// chain's) share its factor.
TEST(ErrorEstimate, PixelFactorsGiveTheHalvesDifference) {
  // Pixel 0: 9 samples, one point each; pixel 1: 4 samples, sample 0 with two points;
  // pixel 2: one sample. Samples interleaved across pixels, as the passes lay them out.
  std::vector<RgCameraSample> samples;
  std::vector<rg_u32> first;
  std::vector<int> pixel_of_point;
  auto add = [&](int pixel, int points) {
    samples.push_back({pixel, 0.5f, 0.5f, 0.0f});
    first.push_back(static_cast<rg_u32>(pixel_of_point.size()));
    for (int k = 0; k < points; ++k) pixel_of_point.push_back(pixel);
  };
  add(0, 1);
  add(1, 2);
  add(2, 1);
  for (int s = 1; s < 9; ++s) {
    add(0, 1);
    if (s < 4) add(1, 1);
  }
  const std::vector<float> f = pixel_half_factors(samples, first, pixel_of_point.size(), 3);
  ASSERT_EQ(f.size(), pixel_of_point.size());
  // Values: point i has value v_i; its pixel's share is v_i / n (a chain's two points
  // both in the sample's share).
  std::vector<double> v(pixel_of_point.size());
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = 1.0 + 0.37 * static_cast<double>(i * i % 11);
  for (int pixel : {0, 1, 2}) {
    const int n = pixel == 0 ? 9 : pixel == 1 ? 4 : 1;
    double got = 0.0, sum_a = 0.0, sum_b = 0.0;
    int rank = 0;
    for (std::size_t s = 0; s < samples.size(); ++s) {
      if (samples[s].pixel != pixel) continue;
      const std::size_t end = s + 1 < samples.size() ? first[s + 1] : v.size();
      double value = 0.0;  // the sample's, over its points
      for (std::size_t i = first[s]; i < end; ++i) {
        value += v[i];
        got += f[i] * v[i] / n;
      }
      (rank++ < (n + 1) / 2 ? sum_a : sum_b) += value;
    }
    const double n_a = (n + 1) / 2, n_b = n / 2;
    const double want = n < 2 ? 0.0 : std::sqrt(n_a * n_b) / n * (sum_a / n_a - sum_b / n_b);
    EXPECT_NEAR(got, want, 1e-6) << "pixel " << pixel;
  }
}

struct EstimateCase {
  const char* scene;  // under scenes/
  int size = 0;       // the image's width and height (0: the scene's)
};

// For gtest's test names and messages: the scene, not the struct's bytes.
void PrintTo(const EstimateCase& c, std::ostream* os) {
  *os << c.scene;
}

class ErrorEstimateAtTwiceTheBudgets : public ::testing::TestWithParam<EstimateCase> {};

// At twice the defaults' light samples, directions and AA samples, the estimated total
// relMSE is within a factor of 2 of the true one (the terms are printed: where a term's
// error is mostly bias, which the estimate does not see, it may fall below half). The
// Cornell box at 128x128, against its reference box-filtered, and two hard scenes whose
// error is mostly direct light and mostly caustic: what the suite's time allows (every
// scene at this setting and at the defaults, cornell-caustics among them: the closing
// note of issue 15).
TEST_P(ErrorEstimateAtTwiceTheBudgets, TotalWithinAFactorOfTwo) {
  const std::string dir = test::source_path(std::string("scenes/") + GetParam().scene);
  const Scene s = load_scene(dir);
  RenderOptions o;
  o.width = o.height = GetParam().size;
  o.light_samples = 128;
  o.directions = 512;
  o.aa.extra = 16;
  const RenderResult r = test::render_checked(s, o);
  test::expect_error_estimate_matches(r, dir, GetParam().scene, /*terms=*/false);
}

INSTANTIATE_TEST_SUITE_P(Scenes, ErrorEstimateAtTwiceTheBudgets,
                         ::testing::Values(EstimateCase{"cornell-box", 128},
                                           EstimateCase{"hard/large-light"},
                                           EstimateCase{"hard/tir-slab"}),
                         [](const ::testing::TestParamInfo<EstimateCase>& i) {
                           std::string n;
                           for (const char* c = i.param.scene; *c; ++c)
                             if (std::isalnum(static_cast<unsigned char>(*c))) n += *c;
                           return n;
                         });

// The caustic blur's part (render_error.h): per pixel the product of its halves' blurs,
// B^2 - N^2, weighed as the rest, in the caustic term and in the total; where the
// halves disagree in sign (N above B) it counts as 0, not as less than no error.
TEST(ErrorEstimate, CausticBlurCountsTheProductOfItsHalves) {
  TermImages terms;
  for (Image& t : terms) t = Image(4, 4);
  for (float& v : terms[RG_TERM_CAUSTIC].rgb) v = 1.0f;
  const Image total = terms[RG_TERM_CAUSTIC];
  NoiseImages noise;
  noise.blur = noise.blur_noise = Image(4, 4);
  for (float& v : noise.blur.rgb) v = 0.1f;
  for (float& v : noise.blur_noise.rgb) v = 0.05f;
  const ErrorEstimate e = estimate_error(terms, total, noise);
  const double want = (0.1 * 0.1 - 0.05 * 0.05) / (1.0 + 0.01);
  EXPECT_NEAR(e.terms[RG_TERM_CAUSTIC], want, 1e-7);
  EXPECT_NEAR(e.blur, want, 1e-7);
  EXPECT_NEAR(e.total, want, 1e-7);
  EXPECT_EQ(e.stages, 0.0);
  std::swap(noise.blur, noise.blur_noise);
  EXPECT_EQ(estimate_error(terms, total, noise).total, 0.0);
}

}  // namespace
}  // namespace rg
