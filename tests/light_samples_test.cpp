// The direct term's light samples: on the lights, facing their way, stratified, and
// with powers whose sum estimates the lights' radiance times area without bias.
#include <gtest/gtest.h>

#include <cstring>
#include <glm/glm.hpp>

#include "host/opencl/cl_scene.h"
#include "host/stages/direct/light_samples.h"
#include "tests/test_scenes.h"

namespace rg {
namespace {

TEST(LightSamples, OnTheLightsAndUnbiased) {
  Scene s = load_scene(test::source_path("scenes/cornell-box"));
  SceneArrays a = build_scene_arrays(s);
  double le_area = 0.0;  // sum over lights of Le (red) * area
  for (const RgLight& l : a.lights)
    le_area += s.materials[a.tri_material[l.triangle]].emission[0] * l.area;
  double mean = 0.0;
  const int seeds = 200;
  for (int seed = 1; seed <= seeds; ++seed) {
    const unsigned n = 37;  // not a multiple of the light count: the split varies
    std::vector<RgLightSample> v = light_samples(s, a, n, static_cast<unsigned>(seed));
    ASSERT_EQ(v.size(), n);
    double sum = 0.0;
    for (const RgLightSample& x : v) {
      sum += x.power[0];
      // On a light triangle (just in front of it) and facing its normal.
      bool on_some = false;
      for (const RgLight& l : a.lights) {
        const RgTriangle& t = a.tris[l.triangle];
        const glm::vec3 v0(t.v0[0], t.v0[1], t.v0[2]), v1(t.v1[0], t.v1[1], t.v1[2]),
            v2(t.v2[0], t.v2[1], t.v2[2]), p(x.pos[0], x.pos[1], x.pos[2]);
        const glm::vec3 n3 = glm::cross(v1 - v0, v2 - v0);
        const float a2 = glm::length(n3);
        const float d = glm::dot(p - v0, n3) / a2;
        const float s0 = glm::dot(glm::cross(v1 - v0, p - v0), n3),
                    s1 = glm::dot(glm::cross(v2 - v1, p - v1), n3),
                    s2 = glm::dot(glm::cross(v0 - v2, p - v2), n3);
        const float tol = -1e-4f * a2 * a2;
        // Just in front of the light (light_samples offsets it by the ray epsilon).
        const float off = a.ray_epsilon + 4e-6f * 600.0f;
        if (d > 0.0f && d <= 1.01f * off && s0 >= tol && s1 >= tol && s2 >= tol) {
          on_some = true;
          EXPECT_NEAR(glm::dot(n3 / a2, glm::vec3(x.normal[0], x.normal[1], x.normal[2])), 1.0f,
                      1e-5f);
        }
      }
      EXPECT_TRUE(on_some) << x.pos[0] << " " << x.pos[1] << " " << x.pos[2];
    }
    // One render: within one sample's share of the total.
    EXPECT_NEAR(sum / le_area, 1.0, 1.0 / n + 1e-5);
    mean += sum / seeds;
  }
  EXPECT_NEAR(mean / le_area, 1.0, 0.01);
}

// The same seed gives the same samples; another seed rotates them.
TEST(LightSamples, SeedDeterminesTheSet) {
  Scene s = load_scene(test::source_path("scenes/cornell-box"));
  SceneArrays a = build_scene_arrays(s);
  std::vector<RgLightSample> x = light_samples(s, a, 64, 3), y = light_samples(s, a, 64, 3),
                             z = light_samples(s, a, 64, 4);
  ASSERT_EQ(x.size(), y.size());
  EXPECT_EQ(0, std::memcmp(x.data(), y.data(), x.size() * sizeof(RgLightSample)));
  EXPECT_NE(0, std::memcmp(x.data(), z.data(), x.size() * sizeof(RgLightSample)));
}

}  // namespace
}  // namespace rg
