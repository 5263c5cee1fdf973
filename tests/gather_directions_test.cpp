// The final gather's directions: unit, near-uniform (they integrate the cosine over a
// hemisphere, whichever hemisphere, to pi within the set's error), seeded.
#include "host/stages/gather/gather_directions.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

namespace rg {
namespace {

TEST(GatherDirections, UnitAndIntegrateTheCosine) {
  std::mt19937 rng(3);
  std::normal_distribution<float> g;
  for (unsigned d : {64u, 256u, 1024u}) {
    const std::vector<GatherDir> v = gather_directions(d, 7);
    ASSERT_EQ(v.size(), d);
    double worst = 0.0;
    for (int trial = 0; trial < 50; ++trial) {
      const glm::vec3 n = glm::normalize(glm::vec3(g(rng), g(rng), g(rng)));
      double sum = 0.0;
      for (const GatherDir& x : v) {
        EXPECT_NEAR(glm::length(x.dir), 1.0f, 1e-5f);
        EXPECT_TRUE(x.jitter.x >= 0.0f && x.jitter.x < 1.0f && x.jitter.y >= 0.0f &&
                    x.jitter.y < 1.0f);
        sum += std::max(0.0f, glm::dot(n, x.dir));
      }
      worst = std::max(worst, std::fabs(4.0 * std::numbers::pi / d * sum / std::numbers::pi - 1.0));
    }
    std::printf("D = %u: worst cosine-integral error over 50 hemispheres %.2e\n", d, worst);
    EXPECT_LT(worst, 0.2 / std::sqrt(double(d)));  // random directions: ~0.5 / sqrt(D)
  }
  const std::vector<GatherDir> a = gather_directions(16, 1), b = gather_directions(16, 1),
                               c = gather_directions(16, 2);
  EXPECT_EQ(a[5].dir, b[5].dir);
  EXPECT_NE(a[5].dir, c[5].dir);
}

}  // namespace
}  // namespace rg
