// The final gather's directions: unit, near-uniform (they integrate the cosine over a
// hemisphere, whichever hemisphere, to pi within the set's error), seeded.
#include "host/stages/gather/gather_directions.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <glm/glm.hpp>
#include <numbers>
#include <random>

namespace rg {
namespace {

TEST(GatherDirections, UnitAndIntegrateTheCosine) {
  std::mt19937 rng(3);
  std::normal_distribution<float> g;
  for (unsigned d : {64u, 256u, 1024u}) {
    const std::vector<GatherDirection> v = gather_directions(d, 7);
    ASSERT_EQ(v.size(), d);
    double worst = 0.0;
    for (int trial = 0; trial < 50; ++trial) {
      const glm::vec3 n = glm::normalize(glm::vec3(g(rng), g(rng), g(rng)));
      double sum = 0.0;
      for (const GatherDirection& x : v) {
        const glm::vec3 dir(x.dir[0], x.dir[1], x.dir[2]);
        EXPECT_NEAR(glm::length(dir), 1.0f, 1e-5f);
        EXPECT_TRUE(x.jitter[0] >= 0.0f && x.jitter[0] < 1.0f && x.jitter[1] >= 0.0f &&
                    x.jitter[1] < 1.0f);
        sum += std::max(0.0f, glm::dot(n, dir));
      }
      worst = std::max(worst, std::fabs(4.0 * std::numbers::pi / d * sum / std::numbers::pi - 1.0));
    }
    std::printf("D = %u: worst cosine-integral error over 50 hemispheres %.2e\n", d, worst);
    EXPECT_LT(worst, 0.2 / std::sqrt(double(d)));  // random directions: ~0.5 / sqrt(D)
  }
  const std::vector<GatherDirection> a = gather_directions(16, 1), b = gather_directions(16, 1),
                                     c = gather_directions(16, 2);
  EXPECT_EQ(std::memcmp(a[5].dir, b[5].dir, sizeof a[5].dir), 0);
  EXPECT_NE(std::memcmp(a[5].dir, c[5].dir, sizeof a[5].dir), 0);
}

}  // namespace
}  // namespace rg
