// RMSE and relMSE (host/base/metrics.h) against hand-computed values.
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

}  // namespace
}  // namespace rg
