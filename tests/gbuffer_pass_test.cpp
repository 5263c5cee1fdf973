// The G-buffer pass against brute force on the CPU: a ray cast through every pixel's
// sample position, with the scene as loaded, scaled and moved far from the origin.
// The test also asserts that the validation layer stayed silent.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "host/scene/scene.h"
#include "host/stages/primary/gbuffer_pass.h"
#include "tests/test_scenes.h"
#include "vk/context.h"
#include "vk/scene_geometry.h"

namespace rg {
namespace {

using namespace rg::test;

// The scene moved and scaled, camera with it: the G-buffer may depend on neither.
struct Placement {
  const char* name;
  double scale;
  double offset;
};

class GBufferPassTest : public ::testing::TestWithParam<Placement> {};

TEST_P(GBufferPassTest, MatchesCpuRayCastOnCornellBox) {
  const Placement place = GetParam();
  Scene scene = load_scene(test::source_path("scenes/cornell-box"));
  for (RgTriangle& t : scene.triangles)
    for (float* v : {t.v0, t.v1, t.v2})
      for (int a = 0; a < 3; ++a)
        v[a] = static_cast<float>(static_cast<double>(v[a]) * place.scale + place.offset);
  constexpr int res = 64;
  RgCamera cam = make_camera(scene.camera, res, res);
  for (int a = 0; a < 3; ++a)
    cam.eye[a] = static_cast<float>(static_cast<double>(cam.eye[a]) * place.scale + place.offset);
  const float jx = 0.3f, jy = 0.8f;  // off-centre: a sign or half-pixel slip shows

  vk::Context ctx(vk::VkOptions{.device = "", .validation = true});
  const vk::SceneGeometry geometry(ctx, scene.triangles);
  GBufferPass pass(ctx, geometry);
  const std::vector<RgPrimaryHit> texels = pass.render(cam, jx, jy);
  ASSERT_EQ(texels.size(), static_cast<std::size_t>(res * res));

  int id_mismatches = 0, hits = 0, bary_bad = 0, t_bad = 0;
  double worst_bary = 0.0, worst_t = 0.0;
  for (int py = 0; py < res; ++py)
    for (int px = 0; px < res; ++px) {
      const double u = (px + static_cast<double>(jx)) / res;
      const double v = (py + static_cast<double>(jy)) / res;
      D3 dir;
      for (int a = 0; a < 3; ++a)
        dir[a] = cam.forward[a] + (2.0 * u - 1.0) * cam.right[a] + (1.0 - 2.0 * v) * cam.up[a];
      const CpuHit want = cpu_cast(scene.triangles, d3(cam.eye), dir);
      const RgPrimaryHit& got = texels[static_cast<std::size_t>(py * res + px)];
      if (static_cast<int>(got.triangle) != want.triangle) {  // RG_NO_TRIANGLE is -1
        ++id_mismatches;
        continue;
      }
      if (want.triangle < 0) {
        EXPECT_EQ(got.t, -1.0f);
        continue;
      }
      ++hits;
      const double db = std::max(std::abs(got.b1 - want.b1), std::abs(got.b2 - want.b2));
      const double dt = std::abs(got.t - want.t) / want.t;
      worst_bary = std::max(worst_bary, db);
      worst_t = std::max(worst_t, dt);
      bary_bad += db > 1e-3;
      t_bad += dt > 1e-4;
    }
  std::printf("[%s] %d of %d pixels hit, %d triangle ids differ, worst |db| %.2e, worst t %.2e\n",
              place.name, hits, res * res, id_mismatches, worst_bary, worst_t);
  // Ids may differ only where the ray passes within the rasterizer's sub-pixel snapping
  // of an edge: a few pixels on the box's silhouettes and creases, never 0.5%.
  // (A sub-pixel slip shows: rendering this test at the pixel centres instead of the
  // jitter gives 209 mismatches; the passes as written give 0.)
  EXPECT_LE(id_mismatches, res * res / 200);
  EXPECT_GT(hits, res * res / 2);  // the box fills most of the view
  EXPECT_EQ(bary_bad, 0) << "barycentrics off by more than 1e-3, worst " << worst_bary;
  EXPECT_EQ(t_bad, 0) << "t off by more than 1e-4 relative, worst " << worst_t;
  EXPECT_GE(pass.last_device_seconds(), 0.0);
  EXPECT_EQ(ctx.validation_message_count(), 0u) << joined(ctx.validation_messages());
}

std::string placement_name(const ::testing::TestParamInfo<Placement>& p) {
  return p.param.name;
}

INSTANTIATE_TEST_SUITE_P(Placements, GBufferPassTest,
                         ::testing::Values(Placement{"AsLoaded", 1.0, 0.0},
                                           Placement{"Scaled1em3", 1e-3, 0.0},
                                           Placement{"Scaled1e3", 1e3, 0.0},
                                           Placement{"Moved1e5", 1.0, 1e5}),
                         placement_name);

}  // namespace
}  // namespace rg
