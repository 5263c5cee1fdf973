// The photon budget: the k-NN radius statistic, and the counts planned from a pilot.
#include "host/stages/photons/photon_budget.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <queue>

#include <glm/glm.hpp>

#include "host/base/trace.h"
#include "host/stages/photons/photon_map.h"

namespace rg {
namespace {

float squared_distance(const RgPhoton& a, const float p[3]) {
  const float dx = a.pos[0] - p[0], dy = a.pos[1] - p[1], dz = a.pos[2] - p[2];
  return dx * dx + dy * dy + dz * dz;
}

// The tree's ranges are [lo, hi) with their node at the middle (kd_tree.h); the heap
// holds the k smallest squared distances seen.
void search(const std::vector<RgPhoton>& t, std::size_t lo, std::size_t hi, const float p[3],
            unsigned k, std::priority_queue<float>& heap) {
  while (lo < hi) {
    const std::size_t mid = lo + (hi - lo) / 2;
    const RgPhoton& node = t[mid];
    const float d2 = squared_distance(node, p);
    if (heap.size() < k) {
      heap.push(d2);
    } else if (d2 < heap.top()) {
      heap.pop();
      heap.push(d2);
    }
    if (hi - lo == 1 || node.axis > 2) return;
    const float delta = p[node.axis] - node.pos[node.axis];
    const bool left_first = delta < 0.0f;
    const std::size_t near_lo = left_first ? lo : mid + 1, near_hi = left_first ? mid : hi;
    const std::size_t far_lo = left_first ? mid + 1 : lo, far_hi = left_first ? hi : mid;
    search(t, near_lo, near_hi, p, k, heap);
    if (heap.size() == k && delta * delta >= heap.top()) return;
    lo = far_lo;
    hi = far_hi;
  }
}

}  // namespace

float knn_radius(const std::vector<RgPhoton>& tree, const float p[3], unsigned k) {
  if (k == 0) return 0.0f;
  if (tree.size() < k) return INFINITY;
  std::priority_queue<float> heap;
  search(tree, 0, tree.size(), p, k, heap);
  return std::sqrt(heap.top());
}

float median_knn_radius(const std::vector<RgPhoton>& tree, unsigned k, std::size_t samples) {
  if (tree.size() < std::max<std::size_t>(k, 1) || samples == 0) return INFINITY;
  // Tree order is spatial; key order is the photons' emission order, which covers the
  // lights and their directions evenly.
  std::vector<std::uint32_t> order(tree.size());
  for (std::size_t i = 0; i < tree.size(); ++i) order[i] = static_cast<std::uint32_t>(i);
  std::sort(order.begin(), order.end(),
            [&](std::uint32_t a, std::uint32_t b) { return tree[a].key < tree[b].key; });
  samples = std::min(samples, tree.size());
  std::vector<float> r(samples);
  for (std::size_t s = 0; s < samples; ++s)
    r[s] = knn_radius(tree, tree[order[s * tree.size() / samples]].pos, k);
  std::nth_element(r.begin(), r.begin() + samples / 2, r.end());
  return r[samples / 2];
}

namespace {

// The photons a pass needs for its map's median radius `r` (at `pilot` photons) to fall
// to `target`: r^2 goes as 1 / photons. 0 where the map had too few photons to measure.
double photons_for(float r, unsigned pilot, float target) {
  if (!(r > 0.0f) || !std::isfinite(r)) return 0.0;
  const double f = static_cast<double>(r) / target;
  return pilot * f * f;
}

unsigned clamp_count(double n, unsigned floor) {
  return static_cast<unsigned>(
      std::clamp(std::ceil(n), static_cast<double>(floor), static_cast<double>(kMaxPhotons)));
}

// A count as the log shows it, and where the most binds, that it does.
std::string thousands(unsigned n) {
  const std::string s = n >= 1000000 ? std::to_string(n / 100000 / 10.0).substr(0, 4) + "M"
                                     : std::to_string((n + 500) / 1000) + "k";
  return n >= kMaxPhotons ? s + " (the most)" : s;
}

std::string percent(float r) {
  if (!(r > 0.0f) || !std::isfinite(r)) return "-";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f%%", 100.0 * r);
  return buf;
}

}  // namespace

PhotonBudget plan_photon_budget(const ClContext& cl, const ClScene& cs, const Scene& scene,
                                const PhotonStageSettings& s, unsigned seed) {
  PhotonBudget b;
  b.global_photons = s.global_photons;
  b.caustic_photons = s.caustic_photons;
  const bool plan_global = s.global_photons == kPhotonsFromScene;
  const bool plan_caustic = s.caustic_photons == kPhotonsFromScene;
  if (!plan_global && !plan_caustic) return b;

  trace::Scope scope("photon budget (pilot)");
  PhotonStageSettings pilot = s;
  pilot.global_photons =
      std::max<unsigned>(kPilotPhotons, static_cast<unsigned>(cs.arrays.lights.size()));
  // Both passes, whichever count is planned: the global one's need includes its
  // caustic photons, which are kept only where there is a caustic map.
  pilot.caustic_photons = s.caustic_photons == 0 ? 0 : pilot.global_photons;
  // Seeded apart from the render's own passes, so the pilot's photons are not the
  // first of the render's.
  const PhotonMaps m = trace_photon_maps(cl, cs, scene, pilot, seed ^ 0x5bd1e995u);

  const float diag = glm::length(scene.bounds_max() - scene.bounds_min());
  const float cap = s.max_radius_caustic > 0 ? s.max_radius_caustic : 0.02f * diag;
  constexpr std::size_t kSamples = 4096;
  const float rg = median_knn_radius(m.global, s.k_global, kSamples);
  const float rc = median_knn_radius(m.caustic, s.k_caustic, kSamples);
  const float rv = median_knn_radius(m.caustic_via_diffuse, s.k_caustic, kSamples);
  // Over the diagonal; 0 for a map the pilot did not trace or that holds fewer than its
  // k (too little light to plan for), which the log shows as "-".
  auto relative = [&](float r) { return std::isfinite(r) && diag > 0 ? r / diag : 0.0f; };

  const double need_global = photons_for(rg, pilot.global_photons, kResolvedRadius * diag);
  // The global pass's caustic photons' share of its light: below kViaShare, their need
  // falls as its square (photon_budget.h).
  auto power = [](const std::vector<RgPhoton>& v) {
    double p = 0.0;
    for (const RgPhoton& q : v) p += double(q.power[0]) + q.power[1] + q.power[2];
    return p;
  };
  const double all = power(m.global);
  const double share = all > 0.0 ? power(m.caustic_via_diffuse) / all : 0.0;
  const double weight = std::min(1.0, (share / kViaShare) * (share / kViaShare));
  const double need_via = weight * photons_for(rv, pilot.global_photons, kUncappedShare * cap);
  if (plan_global) b.global_photons = clamp_count(std::max(need_global, need_via), kMinPhotons);
  if (plan_caustic)
    b.caustic_photons =
        m.has_caustic_map
            ? clamp_count(photons_for(rc, pilot.caustic_photons, kResolvedRadius * diag),
                          kMinCausticPhotons)
            : 0;
  b.summary = "photon budget from a pilot of " + std::to_string(pilot.global_photons) +
              ": k-NN radius " + percent(relative(rg)) + " of the diagonal (global), " +
              percent(relative(rc)) + " (caustic), " + percent(relative(rv)) +
              " (global pass's caustic photons, " + percent(static_cast<float>(share)) +
              " of its light) -> " + thousands(b.global_photons) + " global, " +
              (m.has_caustic_map ? thousands(b.caustic_photons) + " caustic" : "no caustic map");
  return b;
}

PhotonStageSettings with_photon_budget(const ClContext& cl, const ClScene& cs, const Scene& scene,
                                       const PhotonStageSettings& s, unsigned seed) {
  PhotonStageSettings out = s;
  if (s.global_photons != kPhotonsFromScene && s.caustic_photons != kPhotonsFromScene) return out;
  const PhotonBudget b = plan_photon_budget(cl, cs, scene, s, seed);
  out.global_photons = b.global_photons;
  out.caustic_photons = b.caustic_photons;
  return out;
}

}  // namespace rg
