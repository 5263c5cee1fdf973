// Record placement and interpolation on the host, over a hash grid of the records, and
// the pilot / records / interpolate sequence of the cached final gather.
#include "host/stages/gather/irradiance_cache.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <unordered_map>

#include "host/base/error.h"
#include "host/base/trace.h"

namespace rg {
namespace {

struct Vec {
  double x, y, z;
};
Vec pos(const RgGatherPoint& p) {
  return {p.pos[0], p.pos[1], p.pos[2]};
}
Vec unit_normal(const RgGatherPoint& p) {
  const double x = p.normal[0], y = p.normal[1], z = p.normal[2];
  const double l = std::sqrt(x * x + y * y + z * z);
  return l > 0.0 ? Vec{x / l, y / l, z / l} : Vec{0.0, 0.0, 0.0};
}
double dot(Vec a, Vec b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}
Vec sub(Vec a, Vec b) {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}

// Ward's error of record r at point x, or a negative value where r may not serve x:
// beyond its reach, facing away, or in front of x (its position above x's surface by
// more than a rounding of R).
double ward_error(Vec x, Vec nx, Vec xr, Vec nr, double radius, double accuracy) {
  const Vec d = sub(x, xr);
  const double dist = std::sqrt(dot(d, d));
  const double c = dot(nx, nr);
  if (!(c > 0.0)) return -1.0;
  const double eps = dist / radius + std::sqrt(std::max(0.0, 1.0 - c));
  if (!(eps < accuracy)) return -1.0;
  // In front: the record lies on x's outer side, where an occluder between them would
  // have to be; x's own surface bends away from it (Ward 1988).
  const Vec n_mean{0.5 * (nx.x + nr.x), 0.5 * (nx.y + nr.y), 0.5 * (nx.z + nr.z)};
  if (dot(d, n_mean) < -1e-4 * radius) return -1.0;
  return eps;
}

// Records by cell of a uniform grid whose cells are at least the longest reach wide,
// so a point's records are in the 27 cells around its own. The points come in pixel
// order, so neighbours mostly share a cell: the 27 cells' records are gathered once per
// cell met, not once per point.
class RecordGrid {
 public:
  explicit RecordGrid(double cell) : inv_(1.0 / cell) {}
  void add(Vec p, uint32_t record) {
    cells_[key(cell_of(p))].push_back(record);
    near_valid_ = false;
  }
  template <typename F>
  void for_near(Vec p, F&& f) const {
    const auto c = cell_of(p);
    if (!near_valid_ || c != near_cell_) {
      near_.clear();
      for (int dx = -1; dx <= 1; ++dx)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dz = -1; dz <= 1; ++dz) {
            const auto it = cells_.find(key({c[0] + dx, c[1] + dy, c[2] + dz}));
            if (it != cells_.end()) near_.insert(near_.end(), it->second.begin(), it->second.end());
          }
      near_cell_ = c;
      near_valid_ = true;
    }
    for (const uint32_t r : near_) f(r);
  }

 private:
  std::array<int64_t, 3> cell_of(Vec p) const {
    return {static_cast<int64_t>(std::floor(p.x * inv_)),
            static_cast<int64_t>(std::floor(p.y * inv_)),
            static_cast<int64_t>(std::floor(p.z * inv_))};
  }
  static uint64_t key(std::array<int64_t, 3> c) {
    // 21 bits an axis: cells of a reach-wide grid over a scene far from 2^20 cells.
    const auto b = [](int64_t v) { return static_cast<uint64_t>(v) & 0x1fffffu; };
    return b(c[0]) | b(c[1]) << 21 | b(c[2]) << 42;
  }
  double inv_;
  std::unordered_map<uint64_t, std::vector<uint32_t>> cells_;
  mutable std::vector<uint32_t> near_;  // the records of the 27 cells around near_cell_
  mutable std::array<int64_t, 3> near_cell_{};
  mutable bool near_valid_ = false;
};

double longest_reach(const std::vector<float>& radii, double accuracy) {
  double r = 0.0;
  for (const float v : radii) r = std::max(r, static_cast<double>(v));
  return std::max(accuracy * r, 1e-30);
}

void check_sizes(const std::vector<RgGatherPoint>& points, const std::vector<float>& radii,
                 float accuracy) {
  if (radii.size() != points.size())
    throw Error("internal error: irradiance cache radii are not one per point");
  if (!(accuracy > 0.0f))
    throw Error("internal error: irradiance cache accuracy 0 asks for no cache");
  check_cache_accuracy(accuracy);
  for (const float r : radii)
    if (!(r > 0.0f) || !std::isfinite(r))
      throw Error("internal error: irradiance cache radius not positive and finite");
}

}  // namespace

void check_cache_accuracy(float accuracy) {
  if (accuracy == 0.0f) return;
  if (!(accuracy >= kMinCacheAccuracy && accuracy <= kMaxCacheAccuracy)) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "irradiance cache accuracy %g: must be 0 (off) or in [%g, %g]",
                  static_cast<double>(accuracy), static_cast<double>(kMinCacheAccuracy),
                  static_cast<double>(kMaxCacheAccuracy));
    throw Error(buf);
  }
}

std::vector<float> harmonic_radii(const std::vector<RgGatherPoint>& points,
                                  const std::vector<GatherDirection>& pilot,
                                  const std::vector<float>& inverse_distances, float max_radius) {
  if (inverse_distances.size() != points.size())
    throw Error("internal error: pilot distances are not one per point");
  std::vector<Vec> dirs;
  dirs.reserve(pilot.size());
  for (const GatherDirection& g : pilot) {
    const double l = std::sqrt(g.dir[0] * g.dir[0] + g.dir[1] * g.dir[1] + g.dir[2] * g.dir[2]);
    dirs.push_back({g.dir[0] / l, g.dir[1] / l, g.dir[2] / l});
  }
  std::vector<float> r(points.size(), max_radius);
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Vec n = unit_normal(points[i]);
    std::size_t above = 0;
    for (const Vec& w : dirs) above += dot(n, w) > 0.0 ? 1 : 0;
    const double inv = inverse_distances[i];
    if (inv > 0.0 && above > 0)
      r[i] = static_cast<float>(std::min<double>(max_radius, static_cast<double>(above) / inv));
    // Rounding can leave a radius of 0 only for a point on the surface it sees.
    r[i] = std::max(r[i], std::numeric_limits<float>::min());
  }
  return r;
}

std::vector<uint32_t> place_records(const std::vector<RgGatherPoint>& points,
                                    const std::vector<float>& radii, float accuracy) {
  check_sizes(points, radii, accuracy);
  RecordGrid grid(longest_reach(radii, accuracy));
  std::vector<uint32_t> records;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Vec x = pos(points[i]), n = unit_normal(points[i]);
    bool served = false;
    grid.for_near(x, [&](uint32_t r) {
      if (served) return;
      const RgGatherPoint& q = points[records[r]];
      served = ward_error(x, n, pos(q), unit_normal(q), std::min(radii[records[r]], radii[i]),
                          accuracy) >= 0.0;
    });
    if (served) continue;
    grid.add(x, static_cast<uint32_t>(records.size()));
    records.push_back(static_cast<uint32_t>(i));
  }
  return records;
}

std::vector<float> interpolate_records(const std::vector<RgGatherPoint>& points,
                                       const std::vector<float>& radii,
                                       const std::vector<uint32_t>& records,
                                       const std::vector<float>& record_irradiance, float accuracy,
                                       int channels) {
  check_sizes(points, radii, accuracy);
  if (channels < 1 || channels > kMaxInterpolatedChannels ||
      record_irradiance.size() != static_cast<std::size_t>(channels) * records.size())
    throw Error("internal error: irradiance cache values are not " + std::to_string(channels) +
                " per record");
  const auto nc = static_cast<std::size_t>(channels);
  RecordGrid grid(longest_reach(radii, accuracy));
  std::vector<float> out(nc * points.size(), 0.0f);
  std::vector<int64_t> own(points.size(), -1);
  for (std::size_t r = 0; r < records.size(); ++r) {
    if (records[r] >= points.size()) throw Error("internal error: record index out of range");
    grid.add(pos(points[records[r]]), static_cast<uint32_t>(r));
    own[records[r]] = static_cast<int64_t>(r);
  }
  const double inv_a = 1.0 / accuracy;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (own[i] >= 0) {
      for (std::size_t c = 0; c < nc; ++c)
        out[nc * i + c] = record_irradiance[nc * static_cast<std::size_t>(own[i]) + c];
      continue;
    }
    const Vec x = pos(points[i]), n = unit_normal(points[i]);
    double sum[kMaxInterpolatedChannels] = {}, wsum = 0.0, best_eps = 1e300;
    int64_t best = -1;
    grid.for_near(x, [&](uint32_t r) {
      const RgGatherPoint& q = points[records[r]];
      const double eps =
          ward_error(x, n, pos(q), unit_normal(q), std::min(radii[records[r]], radii[i]), accuracy);
      if (eps < 0.0) return;
      if (eps < best_eps) {
        best_eps = eps;
        best = r;
      }
      // At eps -> 0 the record is at x: it alone decides.
      const double w = 1.0 / std::max(eps, 1e-9) - inv_a;
      for (std::size_t c = 0; c < nc; ++c) sum[c] += w * record_irradiance[nc * r + c];
      wsum += w;
    });
    if (best < 0)
      throw Error("internal error: irradiance cache point " + std::to_string(i) +
                  " has no record serving it");
    // Every eps of a served point is below a, so wsum > 0 unless all of them round to
    // a: then the nearest record's value, never a silent 0.
    for (std::size_t c = 0; c < nc; ++c)
      out[nc * i + c] = wsum > 0.0 ? static_cast<float>(sum[c] / wsum)
                                   : record_irradiance[nc * static_cast<std::size_t>(best) + c];
  }
  return out;
}

bool cache_runs(const IrradianceCacheSettings& settings, std::size_t directions) {
  return settings.accuracy > 0.0f && directions >= std::max(settings.pilot_directions, 1u);
}

CachedIrradiance cached_irradiance(FinalGather& gather, const std::vector<RgGatherPoint>& points,
                                   const std::vector<GatherDirection>& directions,
                                   const IrradianceCacheSettings& settings, unsigned seed,
                                   const std::function<void(uint32_t, uint32_t)>& progress) {
  check_cache_accuracy(settings.accuracy);
  CachedIrradiance c;
  if (!cache_runs(settings, directions.size()) || points.empty()) {
    c.irradiance = gather.irradiance(points, directions, progress);
    c.noise = gather.last_noise();
    c.records = points.size();
    c.device_seconds = gather.last_device_seconds();
    c.layers = gather.last_layers();
    c.peak_bytes = gather.last_peak_bytes();
    return c;
  }
  // The pilot's directions are its own set, rotated by another seed than the gather's.
  const std::vector<GatherDirection> pilot =
      gather_directions(std::max(settings.pilot_directions, 1u), seed ^ 0x9e3779b9u);
  const auto pilot_count = static_cast<uint32_t>(pilot.size());
  const auto total = static_cast<uint32_t>(directions.size()) + pilot_count;
  const std::vector<float> inverse =
      gather.inverse_distances(points, pilot, [&](uint32_t done, uint32_t) {
        if (progress) progress(done, total);
      });
  const double pilot_seconds = gather.last_device_seconds();
  c.layers = gather.last_layers();
  c.peak_bytes = gather.last_peak_bytes();
  const std::vector<float> radii =
      harmonic_radii(points, pilot, inverse, settings.max_radius_fraction * gather.radius());
  std::vector<uint32_t> records;
  {
    trace::Scope scope("place records");
    records = place_records(points, radii, settings.accuracy);
  }
  std::vector<RgGatherPoint> record_points;
  record_points.reserve(records.size());
  for (const uint32_t r : records) record_points.push_back(points[r]);
  const std::vector<float> e =
      gather.irradiance(record_points, directions, [&](uint32_t done, uint32_t) {
        if (progress) progress(pilot_count + done, total);
      });
  const double record_seconds = gather.last_device_seconds();
  c.device_seconds =
      pilot_seconds < 0.0 || record_seconds < 0.0 ? -1.0 : pilot_seconds + record_seconds;
  c.layers = std::max(c.layers, gather.last_layers());
  c.peak_bytes = std::max(c.peak_bytes, gather.last_peak_bytes());
  // The interpolation is linear in the records' values, so the halves' difference
  // interpolates alike (what it measures is the records' noise, not the interpolation's):
  // both go through one pass, six channels a record.
  const std::vector<float>& noise = gather.last_noise();
  if (noise.size() != e.size())
    throw Error("internal error: the gather's noise is not one per irradiance value");
  std::vector<float> both(2 * e.size());
  for (std::size_t r = 0; r < records.size(); ++r)
    for (std::size_t k = 0; k < 3; ++k) {
      both[6 * r + k] = e[3 * r + k];
      both[6 * r + 3 + k] = noise[3 * r + k];
    }
  {
    trace::Scope scope("interpolate records");
    const std::vector<float> mixed =
        interpolate_records(points, radii, records, both, settings.accuracy, 6);
    c.irradiance.resize(3 * points.size());
    c.noise.resize(3 * points.size());
    for (std::size_t i = 0; i < points.size(); ++i)
      for (std::size_t k = 0; k < 3; ++k) {
        c.irradiance[3 * i + k] = mixed[6 * i + k];
        c.noise[3 * i + k] = mixed[6 * i + 3 + k];
      }
  }
  c.records = records.size();
  return c;
}

}  // namespace rg
