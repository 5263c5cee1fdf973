// An irradiance cache for the final gather (Ward, Rubinstein and Clear 1988): the full
// gather runs only at a sparse set of the gather points, the records, and every other
// point takes a weighted mean of the records near it. Where the records go comes from
// a pilot gather over every point with few directions: its harmonic mean distance R to
// what a point sees (split-sphere: indirect light changes over distances like R, so
// near walls, corners and occluders R is small and the records dense). A record i
// serves a point x when Ward's error
//   eps_i(x) = |x - x_i| / min(R_i, R_x) + sqrt(1 - n_x . n_i)
// is below the accuracy a, and x_i does not lie in front of x (Ward's test). Ward takes
// R_i alone; the pilot knows R_x too, and the smaller of the two keeps a record far
// from an edge, whose R is large, from reaching a point at the edge (with R_i alone the
// indirect relMSE of the hard scenes at 64x64 rose by up to 60%; with the min it is no
// worse than the full gather's on any scene with a reference). A tall wall bounds the R
// of a point beside it by 4 times the distance d to it on average, and by about 5.7 d
// as the pilot's 32 rotated directions estimate it, so for a below about 0.35 no record
// serves a point across a thin wall. Records are placed greedily in the points' order:
// a point that no record serves becomes one, so every point is served, by construction.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

#include "cl/shared_types.h"
#include "host/stages/gather/final_gather.h"
#include "host/stages/gather/gather_directions.h"

namespace rg {

// Below the about 0.35 at which a record could serve a point across a thin wall; above
// the accuracies whose reach would be a rounding of the scene.
constexpr float kMaxCacheAccuracy = 0.3f;
constexpr float kMinCacheAccuracy = 0.01f;

struct IrradianceCacheSettings {
  float accuracy = 0.2f;  // Ward's a, in [kMinCacheAccuracy, kMaxCacheAccuracy]; 0: no cache
  uint32_t pilot_directions = 32;     // of the pilot gather that measures R
  float max_radius_fraction = 0.25f;  // R at most this share of the scene's bounding radius
};

// Each point's R from the pilot: the directions in its hemisphere over the sum of
// 1 / lambda of those that met a surface, clamped to max_radius; a point that sees
// nothing gets max_radius.
std::vector<float> harmonic_radii(const std::vector<RgGatherPoint>& points,
                                  const std::vector<GatherDirection>& pilot,
                                  const std::vector<float>& inverse_distances, float max_radius);

// The records: indices into points, in increasing order (greedy, in the points' order).
std::vector<uint32_t> place_records(const std::vector<RgGatherPoint>& points,
                                    const std::vector<float>& radii, float accuracy);

// Every point's irradiance (`channels` values a point, RGB by default) from the records'
// (as many per record, in `records`' order): a record's own point takes its value;
// another point the mean over the records that serve it, weighted by 1 / eps - 1 / a (0
// at the edge of a record's reach, so the result is continuous). Throws if a point has
// no record serving it.
constexpr int kMaxInterpolatedChannels = 8;
std::vector<float> interpolate_records(const std::vector<RgGatherPoint>& points,
                                       const std::vector<float>& radii,
                                       const std::vector<uint32_t>& records,
                                       const std::vector<float>& record_irradiance, float accuracy,
                                       int channels = 3);

struct CachedIrradiance {
  std::vector<float> irradiance;  // RGB per point
  std::vector<float> noise;       // FinalGather::last_noise(), interpolated like the values
  std::size_t records = 0;
  double device_seconds = 0.0;  // pilot and records' gathers (-1: the queue has no timestamps)
  uint32_t layers = 0;          // FinalGather::last_layers(), the larger of the two gathers'
  uint64_t peak_bytes = 0;      // FinalGather::last_peak_bytes(), likewise
};

// Throws unless `accuracy` is 0 (no cache) or within [kMinCacheAccuracy, kMaxCacheAccuracy].
void check_cache_accuracy(float accuracy);

// Whether the cache runs for a gather of `directions`: it costs the pilot's P
// distance-only directions over every point (about a third of a shaded direction each:
// FinalGather::inverse_distances) plus D over a share f of them, against D over all,
// so it pays for D > P / (3 (1 - f)). With f up to about a half on the hard scenes, it
// runs from D = P (cornell-box, f = 0.13, gather res 128: final gather 1.5 s against the
// full gather's 2.1 s at D = 32, and 1.3 s against 1.1 s at D = 16).
bool cache_runs(const IrradianceCacheSettings& settings, std::size_t directions);

// The final gather through the cache: the pilot over all points, the full gather over
// the records, the interpolation. Where the cache does not run (accuracy 0, or
// cache_runs() false), the full gather over every point.
CachedIrradiance cached_irradiance(
    FinalGather& gather, const std::vector<RgGatherPoint>& points,
    const std::vector<GatherDirection>& directions, const IrradianceCacheSettings& settings,
    unsigned seed, const std::function<void(uint32_t, uint32_t)>& progress = nullptr);

}  // namespace rg
