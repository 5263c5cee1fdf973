// The irradiance cache's placement and interpolation (host/stages/gather/irradiance_cache.h)
// on points with known radii: every point served, records keep their values, a linear
// field is off by no more than its slope times a record's reach, and no record serves a
// point across a thin wall, from the other face of a wall, or from in front of it.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "host/stages/gather/gather_directions.h"
#include "host/stages/gather/irradiance_cache.h"

namespace rg {
namespace {

RgGatherPoint point(float x, float y, float z, float nx, float ny, float nz) {
  RgGatherPoint p{};
  p.pos[0] = x;
  p.pos[1] = y;
  p.pos[2] = z;
  p.normal[0] = nx;
  p.normal[1] = ny;
  p.normal[2] = nz;
  return p;
}

TEST(IrradianceCache, EveryPointIsServedAndALinearFieldIsOffByAtMostItsSlopeTimesTheReach) {
  // A floor (z = 0, normal +z) and a wall (x = 0, normal +x), radii shrinking toward
  // their shared edge as a harmonic mean distance does.
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  std::vector<RgGatherPoint> pts;
  std::vector<float> radii;
  for (int i = 0; i < 20000; ++i) {
    const float a = u(rng), b = u(rng);
    if (i % 2)
      pts.push_back(point(a, b, 0.0f, 0, 0, 1));
    else
      pts.push_back(point(0.0f, b, a, 1, 0, 0));
    radii.push_back(std::clamp(3.0f * a, 1e-3f, 0.5f));
  }
  const float accuracy = 0.2f;
  const std::vector<uint32_t> rec = place_records(pts, radii, accuracy);
  EXPECT_LT(rec.size(), pts.size() / 4) << "records are not sparse";
  EXPECT_GT(rec.size(), 10u);
  // f = 1 + x + 2 y + 3 z: its slope is sqrt(14).
  auto f = [](const RgGatherPoint& p) {
    return 1.0f + p.pos[0] + 2.0f * p.pos[1] + 3.0f * p.pos[2];
  };
  std::vector<float> e;
  for (uint32_t r : rec)
    for (int c = 0; c < 3; ++c) e.push_back(f(pts[r]) * static_cast<float>(c + 1));
  const std::vector<float> out = interpolate_records(pts, radii, rec, e, accuracy);
  std::vector<bool> is_record(pts.size(), false);
  for (uint32_t r : rec) is_record[r] = true;
  const float slope = std::sqrt(14.0f);
  float worst = 0.0f;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const float want = f(pts[i]);
    if (is_record[i]) {
      ASSERT_EQ(out[3 * i], want) << "record " << i << " lost its own value";
      continue;
    }
    // Served records lie within a R_r of x; R_r <= 0.5 here.
    const float bound = slope * accuracy * 0.5f + 1e-5f;
    for (int c = 0; c < 3; ++c)
      ASSERT_NEAR(out[3 * i + c], want * static_cast<float>(c + 1),
                  bound * static_cast<float>(c + 1))
          << "point " << i;
    worst = std::max(worst, std::abs(out[3 * i] - want));
  }
  EXPECT_GT(worst, 0.0f) << "interpolation changed nothing: the check cannot fail";
}

// The pilot costs P distance-only directions over every point: below D = P the full
// gather is the cheaper, and the cache stands aside.
TEST(IrradianceCache, RunsOnlyWhereItCanPay) {
  IrradianceCacheSettings s;
  s.pilot_directions = 32;
  EXPECT_TRUE(cache_runs(s, 32));
  EXPECT_TRUE(cache_runs(s, 64));
  EXPECT_TRUE(cache_runs(s, 256));
  EXPECT_FALSE(cache_runs(s, 31));
  EXPECT_FALSE(cache_runs(s, 16));
  s.accuracy = 0.0f;
  EXPECT_FALSE(cache_runs(s, 256));
}

// A wall of thickness 1e-3 at x in [0, 1e-3] standing on a floor (z = 0), infinitely
// tall and long: floor points on either side and points on both faces, light on one
// side only. Each point's R is what the real pilot measures: the sums of 1 / lambda
// are exact for the pilot's rotated directions, so its noise (R up to about 5.7 times
// the distance to the wall) is in. For every accuracy the flag takes and 64 pilot
// rotations, the dark side stays exactly 0 (at a = 0.6 light crosses: checked).
TEST(IrradianceCache, NoRecordServesAcrossAThinWallOrFromItsOtherFace) {
  const float t = 1e-3f;
  std::vector<RgGatherPoint> pts;
  std::vector<float> lit;
  for (int i = 0; i < 400; ++i) {
    const float y = static_cast<float>(i % 20) / 20.0f;
    const float d = 1e-4f + static_cast<float>(i / 20) * 0.02f;
    pts.push_back(point(-d, y, 0.0f, 0, 0, 1));  // floor, lit side
    lit.push_back(1.0f);
    pts.push_back(point(t + d, y, 0.0f, 0, 0, 1));  // floor, dark side
    lit.push_back(0.0f);
    pts.push_back(point(0.0f, y, d, -1, 0, 0));  // wall, lit face
    lit.push_back(1.0f);
    pts.push_back(point(t, y, d, 1, 0, 0));  // wall, dark face
    lit.push_back(0.0f);
  }
  for (unsigned seed = 1; seed <= 64; ++seed) {
    const std::vector<GatherDirection> pilot = gather_directions(32, seed);
    std::vector<float> inv(pts.size(), 0.0f);
    for (std::size_t i = 0; i < pts.size(); ++i) {
      const RgGatherPoint& p = pts[i];
      for (const GatherDirection& g : pilot) {
        const float wx = g.dir[0], wz = g.dir[2];
        const float c = p.normal[0] * wx + p.normal[2] * wz;
        if (!(c > 0.0f)) continue;
        const bool floor = p.normal[2] > 0.0f;
        // A floor point meets its side's wall face; a wall point the floor.
        const float dist = floor ? (p.pos[0] < 0.0f ? -p.pos[0] : p.pos[0] - t) : p.pos[2];
        const float towards = floor ? (p.pos[0] < 0.0f ? wx : -wx) : -wz;
        if (towards > 0.0f) inv[i] += towards / dist;
      }
    }
    const std::vector<float> radii = harmonic_radii(pts, pilot, inv, 10.0f);
    for (const float accuracy : {0.1f, 0.2f, kMaxCacheAccuracy}) {
      const std::vector<uint32_t> rec = place_records(pts, radii, accuracy);
      std::vector<float> e;
      for (uint32_t r : rec) e.insert(e.end(), 3, lit[r]);
      const std::vector<float> out = interpolate_records(pts, radii, rec, e, accuracy);
      for (std::size_t i = 0; i < pts.size(); ++i) {
        if (lit[i] == 0.0f) {
          ASSERT_EQ(out[3 * i], 0.0f) << "light crossed the wall at point " << i
                                      << ", a = " << accuracy << ", seed " << seed;
        }
      }
    }
  }
}

TEST(IrradianceCache, ARecordInFrontOfAPointDoesNotServeIt) {
  // A point on a floor and, first in order, a record just above the floor with the
  // same normal: a ledge over the point; the point must get its own record.
  std::vector<RgGatherPoint> pts = {point(0.0f, 0.0f, 0.01f, 0, 0, 1),
                                    point(0.001f, 0.0f, 0.0f, 0, 0, 1)};
  const std::vector<float> radii = {1.0f, 1.0f};
  const std::vector<uint32_t> rec = place_records(pts, radii, 0.2f);
  ASSERT_EQ(rec.size(), 2u);
  // The other way round the lower one serves the upper (the upper lies behind it).
  std::vector<RgGatherPoint> swapped = {pts[1], pts[0]};
  EXPECT_EQ(place_records(swapped, radii, 0.2f).size(), 1u);
}

TEST(IrradianceCache, HarmonicRadiusCountsTheHemisphereAndCapsWhatSeesNothing) {
  std::vector<RgGatherPoint> pts = {point(0, 0, 0, 0, 0, 1), point(0, 0, 0, 0, 0, 1)};
  std::vector<GatherDirection> dirs(4);
  const float d[4][3] = {{0, 0, 1}, {0, 0, -1}, {0.6f, 0, 0.8f}, {0, 0.6f, -0.8f}};
  for (int i = 0; i < 4; ++i)
    for (int c = 0; c < 3; ++c) dirs[i].dir[c] = d[i][c];
  // Two directions above: sums of 1 / lambda 2 / 0.5 (R = 0.5) and 0 (nothing seen).
  const std::vector<float> r = harmonic_radii(pts, dirs, {4.0f, 0.0f}, 10.0f);
  EXPECT_FLOAT_EQ(r[0], 0.5f);
  EXPECT_FLOAT_EQ(r[1], 10.0f);
}

}  // namespace
}  // namespace rg
