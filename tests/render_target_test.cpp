// Renders to a target (host/render/render_target.h): on both Cornell scenes and three
// hard scenes, at two targets each, the true total relMSE at the end (against the stored
// reference, less its noise) is at most 1.5 times the target, and the estimate is within
// the 15% the rounds stop at; a time limit buys a render with less error than the pilot.
// The Cornell scenes at 128x128 against their references box-filtered to that size (the
// suite's time), the hard scenes at their references' 64x64.
#include <gtest/gtest.h>

#include <cstdio>
#include <ostream>
#include <string>

#include "host/opencl/cl_context.h"
#include "host/render/render_target.h"
#include "tests/test_scenes.h"
#include "vk/context.h"

namespace rg {
namespace {

TargetRender render_checked(const std::string& scene_dir, int size, const RenderTarget& t) {
  const Scene scene = load_scene(scene_dir);
  RenderOptions o;
  o.width = o.height = size;
  vk::Context vk({"", true});
  ClContext cl;
  TargetRender r = render_to_target(vk, cl, scene, o, t);
  EXPECT_EQ(vk.validation_message_count(), 0u);
  return r;
}

struct TargetCase {
  std::string scene;
  int size;
  double error;
};

std::ostream& operator<<(std::ostream& os, const TargetCase& c) {
  return os << c.scene << " " << c.size << " at " << c.error;
}

class RenderToTarget : public ::testing::TestWithParam<TargetCase> {};

TEST_P(RenderToTarget, TrueErrorAtMostOneAndAHalfTargets) {
  const TargetCase& c = GetParam();
  const std::string dir = test::source_path("scenes/" + c.scene);
  const TargetRender r = render_checked(dir, c.size, {.error = c.error});
  const test::TrueError e = test::true_error(r.result.total, dir, "total");
  for (const TargetRound& round : r.rounds)
    std::printf(
        "%s: directions %u, light samples %u, caustic photons %u, AA +%u: estimate %.3g "
        "(planned %.3g), %.2f s\n",
        c.scene.c_str(), round.options.directions, round.options.light_samples,
        round.options.photons.caustic_photons, round.options.aa.extra, round.estimate.total,
        round.predicted_error, round.seconds);
  std::printf("%s at %.3g: true %.3g (measured %.3g, reference noise %.3g); %s\n", c.scene.c_str(),
              c.error, e.truth, e.measured, e.reference_noise, r.note.c_str());
  EXPECT_TRUE(r.met) << r.note;
  EXPECT_LE(r.result.error_estimate.total, 1.15 * c.error);
  EXPECT_LE(e.truth, 1.5 * c.error);
  // The target is met where the estimate says so, not by the pilot's being below it.
  EXPECT_GT(r.rounds.front().estimate.total, 1.15 * c.error) << "the pilot already met it";
}

// Targets below each scene's pilot estimate (about 1.8e-3 on cornell-box at 128x128),
// one near twice the defaults' error and one near the defaults'.
INSTANTIATE_TEST_SUITE_P(Scenes, RenderToTarget,
                         ::testing::Values(TargetCase{"cornell-box", 128, 1e-3},
                                           TargetCase{"cornell-box", 128, 3e-4},
                                           TargetCase{"cornell-caustics", 128, 8e-4},
                                           TargetCase{"cornell-caustics", 128, 4e-4},
                                           TargetCase{"hard/large-light", 64, 1.2e-3},
                                           TargetCase{"hard/large-light", 64, 7e-4},
                                           TargetCase{"hard/mirror-mirror", 64, 3e-3},
                                           TargetCase{"hard/mirror-mirror", 64, 1.5e-3},
                                           TargetCase{"hard/tir-slab", 64, 2.7e-3},
                                           TargetCase{"hard/tir-slab", 64, 2.5e-3}),
                         [](const ::testing::TestParamInfo<TargetCase>& i) {
                           std::string n;
                           for (char ch : i.param.scene.substr(i.param.scene.rfind('/') + 1))
                             if (ch != '-') n += ch;
                           return n + "_" + std::to_string(i.index);
                         });

// A target below what the budgets reach is reported as not met, after one render as far
// as a round may go (render_target.cpp: kMaxStep): from tir-slab's pilot that round's
// estimate is 2.1e-4, its caustic 3.3e-4, so 1e-4 is out of reach. (It was 2e-4 while
// the caustic estimate's noise was set by its k, 128 photons, render_error.h; widened to
// up to 1024 the same round reaches 2.07e-4 and 2e-4 was met.)
TEST(RenderToTarget, ATargetBelowTheFloorIsNotMet) {
  const std::string dir = test::source_path("scenes/hard/tir-slab");
  const TargetRender r = render_checked(dir, 64, {.error = 1e-4});
  EXPECT_FALSE(r.met);
  EXPECT_GT(r.result.error_estimate.total, 1.15 * 1e-4);
  ASSERT_EQ(r.rounds.size(), 2u) << r.note;
  EXPECT_LT(r.rounds[1].estimate.total, r.rounds[0].estimate.total);
  EXPECT_NE(r.note.find("below what the budgets can reach"), std::string::npos) << r.note;
  std::printf("tir-slab at 1e-4: %zu rounds, estimate %.3g: %s\n", r.rounds.size(),
              r.result.error_estimate.total, r.note.c_str());
}

// A time limit of four pilots' time: one planned render after the pilot, whose estimate
// is below the pilot's (the pilot's time measured first, by a target the pilot meets).
TEST(RenderToTarget, ATimeLimitBuysLessErrorThanThePilot) {
  const std::string dir = test::source_path("scenes/cornell-box");
  const TargetRender pilot = render_checked(dir, 64, {.error = 1.0});
  ASSERT_EQ(pilot.rounds.size(), 1u);
  const TargetRender r = render_checked(dir, 64, {.seconds = 4.0 * pilot.seconds});
  ASSERT_EQ(r.rounds.size(), 2u) << r.note;
  EXPECT_LT(r.rounds[1].predicted_seconds, 4.0 * pilot.seconds);
  EXPECT_LT(r.result.error_estimate.total, 0.7 * r.rounds[0].estimate.total);
  EXPECT_LT(test::true_error(r.result.total, dir, "total").truth,
            test::true_error(pilot.result.total, dir, "total").truth);
}

}  // namespace
}  // namespace rg
