// RMSE, relMSE and the flux measures (host/base/metrics.h) against hand-computed values.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "host/base/error.h"
#include "host/base/image.h"
#include "host/base/metrics.h"

namespace rg {
namespace {

TEST(Metrics, MatchHandComputedValues) {
  Image a(2, 1), b(2, 1);
  // ref = (1,1,1 | 0,0,0), x = ref + (0.1,0,0 | 0.1,0,0)
  for (int c = 0; c < 3; ++c) b.rgb[c] = 1.0f;
  a.rgb = b.rgb;
  a.rgb[0] += 0.1f;
  a.rgb[3] += 0.1f;
  ErrorStats e = compare_images(a, b);
  const double d = static_cast<double>(1.1f) - 1.0;  // the float step actually stored
  EXPECT_NEAR(e.rmse, std::sqrt((d * d + 0.01) / 6.0), 1e-7);
  EXPECT_NEAR(e.relmse, (d * d / 1.01 + 0.01 / 0.01) / 6.0, 1e-7);
  EXPECT_EQ(compare_images(b, b).relmse, 0.0);
  EXPECT_THROW(compare_images(a, Image(1, 1)), Error);
}

// The case relMSE hides: one bright pixel missing from an otherwise exact 10 x 10
// image. relMSE is 1/300 (its weight saturates); the mean is 1% short, and the largest
// error names the pixel.
TEST(Metrics, FluxStatsSeeAMissingBrightPixel) {
  Image ref(10, 10), x(10, 10);
  for (float& v : ref.rgb) v = 1.0f;
  ref.at(3, 7)[0] = ref.at(3, 7)[1] = ref.at(3, 7)[2] = 100.0f;  // the light
  x.rgb = ref.rgb;
  x.at(3, 7)[0] = x.at(3, 7)[1] = x.at(3, 7)[2] = 1.0f;  // lost
  EXPECT_NEAR(relmse(x, ref), 3.0 * (99.0 * 99.0 / (1e4 + 0.01)) / 300.0, 1e-9);
  const FluxStats f = flux_stats(x, ref);
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(f.mean[c], 1.0, 1e-12);
    EXPECT_NEAR(f.ref_mean[c], 1.99, 1e-12);
    EXPECT_NEAR(f.ratio(c), 1.0 / 1.99, 1e-12);
  }
  EXPECT_NEAR(f.worst_ratio_error(), 1.0 - 1.0 / 1.99, 1e-12);
  EXPECT_EQ(f.max_abs_error, 99.0);
  EXPECT_EQ(f.max_x, 3);
  EXPECT_EQ(f.max_y, 7);
  EXPECT_TRUE(f.mean_differs(0.01));
  EXPECT_FALSE(flux_stats(ref, ref).mean_differs(0.0));
}

// The reference's noise widens what counts as a difference: 3 standard deviations of
// its mean, sqrt(sum of the pixels' variances) / pixels.
TEST(Metrics, MeanDifferenceAllowsForTheReferencesNoise) {
  Image ref(10, 10), x(10, 10), var(10, 10);
  for (float& v : ref.rgb) v = 1.0f;
  for (float& v : x.rgb) v = 1.02f;
  for (float& v : var.rgb) v = 0.01f;  // sigma of the mean: sqrt(100 * 0.01) / 100 = 0.01
  const FluxStats f = flux_stats(x, ref, &var);
  ASSERT_TRUE(f.ref_mean_sigma.has_value());
  EXPECT_NEAR((*f.ref_mean_sigma)[0], 0.01, 1e-9);
  EXPECT_FALSE(f.mean_differs(0.0));   // 0.02 < 3 sigma
  for (float& v : var.rgb) v = 1e-4f;  // sigma 0.001: 0.02 > 0.003 + 1% of 1
  EXPECT_TRUE(flux_stats(x, ref, &var).mean_differs(0.01));
  EXPECT_FALSE(flux_stats(x, ref, &var).mean_differs(0.02));
  // Zero reference: any light is a difference, none is not.
  const Image black(10, 10);
  EXPECT_EQ(flux_stats(black, black).ratio(0), 1.0);
  EXPECT_TRUE(std::isinf(flux_stats(x, black).ratio(0)));
  EXPECT_TRUE(flux_stats(x, black).mean_differs(0.01));
  const Image small(2, 2);
  EXPECT_THROW(flux_stats(x, ref, &small), Error);
}

}  // namespace
}  // namespace rg
