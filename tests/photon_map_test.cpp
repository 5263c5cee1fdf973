// The photon maps (host/stages/photons/photon_map.h): power conservation end to end,
// determinism, and a caustic map only where the scene needs one.
#include <gtest/gtest.h>
#include <numbers>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <thread>

#include "host/opencl/cl_context.h"
#include "host/opencl/cl_scene.h"
#include "host/scene/bvh.h"
#include "host/scene/kd_tree.h"
#include "host/stages/photons/irradiance_lattice.h"
#include "host/stages/photons/photon_density.h"
#include "host/stages/photons/photon_map.h"
#include "tests/test_scenes.h"

namespace rg {
namespace {

using test::furnace_box;

double sum_power(const std::vector<RgPhoton>& v, int c) {
  double s = 0.0;
  for (const RgPhoton& p : v) s += p.power[c];
  return s;
}

// Black walls (albedo 0) that emit: each photon is stored exactly once, at its first
// hit, so the stored powers must add up to the lights' total power.
TEST(Photons, StoredPowerEqualsLightPowerInABlackBox) {
  Scene s = furnace_box("newmtl wall\nKd 0 0 0\nKe 0.5 0.25 1\n");
  ClContext cl;
  ClScene cs(cl, s);
  PhotonStageSettings ps;
  ps.global_photons = 200000;
  ps.caustic_photons = 0;
  PhotonMaps m = trace_photon_maps(cl, cs, s, ps, 1);
  EXPECT_EQ(m.global.size(), ps.global_photons);
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(m.emitted_power[c] / m.light_power[c], 1.0, 1e-6) << c;
    EXPECT_NEAR(sum_power(m.global, c) / m.light_power[c], 1.0, 1e-5) << c;
  }
  EXPECT_FALSE(m.has_caustic_map);
}

// The same seed gives the same maps, bit for bit, however the trace is split in
// batches (a store buffer each, so its memory does not grow with the photon count): the
// batches' items keep the ids they have in one launch. Another seed gives others.
TEST(Photons, SameSeedSameMapsBitForBitInAnyBatches) {
  Scene s = load_scene(test::source_path("scenes/cornell-caustics"));
  ClContext cl;
  ClScene cs(cl, s);
  PhotonStageSettings ps;
  ps.global_photons = 50000;
  ps.caustic_photons = 50000;
  const PhotonMaps a = trace_photon_maps(cl, cs, s, ps, 1);
  ps.trace_batch = 7777;  // 7 batches, the last a part, none a multiple of the work-group
  const PhotonMaps b = trace_photon_maps(cl, cs, s, ps, 1);
  EXPECT_EQ(a.global_stats.tries, 1);
  EXPECT_EQ(b.global_stats.tries, 7);  // one try a batch: none overflowed
  ASSERT_EQ(a.global.size(), b.global.size());
  ASSERT_EQ(a.caustic.size(), b.caustic.size());
  EXPECT_EQ(0, std::memcmp(a.global.data(), b.global.data(), a.global.size() * sizeof(RgPhoton)));
  EXPECT_EQ(0,
            std::memcmp(a.caustic.data(), b.caustic.data(), a.caustic.size() * sizeof(RgPhoton)));
  EXPECT_EQ(a.back_lit, b.back_lit);
  const PhotonMaps c = trace_photon_maps(cl, cs, s, ps, 2);
  EXPECT_NE(0, std::memcmp(a.global.data(), c.global.data(),
                           std::min(a.global.size(), c.global.size()) * sizeof(RgPhoton)));
}

TEST(Photons, CausticMapOnlyWhereTheSceneHasMirrorOrGlass) {
  ClContext cl;
  PhotonStageSettings ps;
  ps.global_photons = 20000;
  ps.caustic_photons = 20000;
  Scene box = load_scene(test::source_path("scenes/cornell-box"));
  ClScene bcs(cl, box);
  PhotonMaps mb = trace_photon_maps(cl, bcs, box, ps, 1);
  EXPECT_FALSE(mb.has_caustic_map);
  EXPECT_TRUE(mb.caustic.empty());
  Scene caus = load_scene(test::source_path("scenes/cornell-caustics"));
  ClScene ccs(cl, caus);
  PhotonMaps mc = trace_photon_maps(cl, ccs, caus, ps, 1);
  EXPECT_TRUE(mc.has_caustic_map);
  EXPECT_EQ(mc.specular_spheres.size(), 2u);
  EXPECT_GT(mc.caustic.size(), 1000u);
  for (const RgPhoton& p : mc.caustic) {
    ASSERT_EQ(p.prev, RG_PREV_SPECULAR);
    ASSERT_TRUE(p.caustic_path);  // the aimed pass's L S+ D photons only
  }
  // The global pass's L ..D S+ D photons, kept apart (their power is another pass's).
  for (const RgPhoton& p : mc.caustic_via_diffuse) {
    ASSERT_EQ(p.prev, RG_PREV_SPECULAR);
    ASSERT_FALSE(p.caustic_path);
  }
}

}  // namespace
}  // namespace rg
