// The photon kd-tree (host/scene/kd_tree.h) and its k-NN search (cl/knn.h) against
// brute force over a million photons, both regimes: k found and the radius cap.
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

// 1M photons on the six faces of a unit cube and one slanted plane through it, with
// their faces' normals: the normal test has to reject the neighbours across an edge.
std::vector<RgPhoton> synthetic_photons(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  std::vector<RgPhoton> p(n);
  for (std::size_t i = 0; i < n; ++i) {
    RgPhoton& ph = p[i];
    ph = {};
    int face = static_cast<int>(u(rng) * 7.0f) % 7;
    float a = u(rng), b = u(rng);
    glm::vec3 pos, nrm;
    if (face < 6) {
      int axis = face / 2;
      pos[axis] = face % 2 ? 1.0f : 0.0f;
      pos[(axis + 1) % 3] = a;
      pos[(axis + 2) % 3] = b;
      nrm = glm::vec3(0.0f);
      nrm[axis] = face % 2 ? -1.0f : 1.0f;
    } else {
      pos = glm::vec3(a, b, 0.5f * a + 0.25f);
      nrm = glm::normalize(glm::vec3(-0.5f, 0.0f, 1.0f));
    }
    for (int k = 0; k < 3; ++k) {
      ph.pos[k] = pos[k];
      ph.normal[k] = nrm[k];
      ph.power[k] = 1.0f;
    }
    ph.key = static_cast<rg_u32>(i);
  }
  return p;
}

// 1M photons on the unit sphere, with their outward normals: every direction, so the
// queries' normals sit on every border between the tree's normal buckets.
std::vector<RgPhoton> sphere_photons(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> g(0.0f, 1.0f);
  std::vector<RgPhoton> p(n);
  for (std::size_t i = 0; i < n; ++i) {
    RgPhoton& ph = p[i];
    ph = {};
    const glm::vec3 d = glm::normalize(glm::vec3(g(rng), g(rng), g(rng)));
    for (int k = 0; k < 3; ++k) {
      ph.pos[k] = d[k];
      ph.normal[k] = d[k];
      ph.power[k] = 1.0f;
    }
    ph.key = static_cast<rg_u32>(i);
  }
  return p;
}

// k-NN from the kernel against brute force over `photons` (a million, before the tree
// build), queries at photons jittered off them by `jitter` with their normals.
void expect_knn_matches_brute_force(std::vector<RgPhoton> photons, float radius, float jitter) {
  const std::size_t kPhotons = photons.size(), kQueries = 10000;
  constexpr unsigned kK = 50;
  build_kd_tree(photons);
  // Queries at photon positions (so on the surfaces), jittered off them a little.
  std::mt19937 rng(2);
  std::uniform_int_distribution<std::size_t> pick(0, kPhotons - 1);
  std::uniform_real_distribution<float> jit(-jitter, jitter);
  std::vector<RgQuery> q(kQueries);
  for (RgQuery& x : q) {
    const RgPhoton& p = photons[pick(rng)];
    x = {};
    for (int k = 0; k < 3; ++k) {
      x.pos[k] = p.pos[k] + jit(rng);
      x.normal[k] = p.normal[k];
    }
  }
  ClContext cl;
  PhotonDensity dens(cl, photons);
  DensitySettings s;
  s.k = kK;
  s.max_radius = radius;
  std::vector<int> got = dens.neighbours(q, s);

  // Brute force on two threads: every photon within the radius that passes the normal
  // and slab tests, sorted by distance, the first k.
  std::vector<std::vector<std::pair<float, int>>> want(kQueries);
  auto work = [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      const glm::vec3 qp(q[i].pos[0], q[i].pos[1], q[i].pos[2]);
      const glm::vec3 qn(q[i].normal[0], q[i].normal[1], q[i].normal[2]);
      auto& w = want[i];
      for (std::size_t j = 0; j < kPhotons; ++j) {
        const RgPhoton& p = photons[j];
        const float dx = p.pos[0] - qp.x, dy = p.pos[1] - qp.y, dz = p.pos[2] - qp.z;
        const float d2 = dx * dx + dy * dy + dz * dz;
        // The kernel's normal test and its slab (RG_SLAB_FRACTION of the radius).
        if (d2 < radius * radius &&
            p.normal[0] * qn.x + p.normal[1] * qn.y + p.normal[2] * qn.z >= 0.9f &&
            std::fabs(dx * qn.x + dy * qn.y + dz * qn.z) <= 0.1f * radius)
          w.push_back({d2, static_cast<int>(j)});
      }
      std::sort(w.begin(), w.end());
    }
  };
  std::thread t(work, 0, kQueries / 2);
  work(kQueries / 2, kQueries);
  t.join();

  int mismatched = 0, full = 0;
  for (std::size_t i = 0; i < kQueries; ++i) {
    const auto& w = want[i];
    const std::size_t n = std::min<std::size_t>(kK, w.size());
    full += w.size() >= kK;
    std::vector<int> g;
    for (unsigned j = 0; j < kK; ++j)
      if (got[i * kK + j] >= 0) g.push_back(got[i * kK + j]);
    bool ok = g.size() == n;
    if (ok) {
      // Equal sets, except that photons tied with the k-th distance may swap.
      const float kth = n ? w[n - 1].first : 0.0f;
      std::vector<int> ws;
      for (std::size_t j = 0; j < n; ++j) ws.push_back(w[j].second);
      std::sort(ws.begin(), ws.end());
      for (int idx : g)
        if (!std::binary_search(ws.begin(), ws.end(), idx)) {
          const RgPhoton& p = photons[idx];
          const float dx = p.pos[0] - q[i].pos[0], dy = p.pos[1] - q[i].pos[1],
                      dz = p.pos[2] - q[i].pos[2];
          ok = ok && std::fabs(dx * dx + dy * dy + dz * dz - kth) <= 1e-6f * kth;
        }
    }
    if (!ok && mismatched++ < 5)
      ADD_FAILURE() << "query " << i << ": kernel found " << g.size() << ", brute force " << n;
  }
  EXPECT_EQ(mismatched, 0);
  // Both regimes must occur: k found inside the radius, and the radius cap biting.
  EXPECT_GT(full, static_cast<int>(kQueries / 4));
  EXPECT_LT(full, static_cast<int>(kQueries));
}

TEST(Knn, NeighbourSetsEqualBruteForceOverAMillionPhotons) {
  // About 55 photons a disc of 0.012 here: the cap matters too.
  expect_knn_matches_brute_force(synthetic_photons(1000000, 1), 0.012f, 0.003f);
}

TEST(Knn, NeighbourSetsEqualBruteForceWithNormalsInEveryDirection) {
  // 80000 photons per unit area: about 56 a disc of 0.015.
  expect_knn_matches_brute_force(sphere_photons(1000000, 3), 0.015f, 0.001f);
}

// The tree (its top levels built on threads of their own) is a median split at every
// node, and the boxes of the bounded levels (made bottom-up from the children's) are
// those of a scan of each node's range.
TEST(KdTree, EveryNodeSplitsAtItsMedianAndItsBoxesAreItsRanges) {
  std::vector<RgPhoton> p = synthetic_photons(300000, 4);
  build_kd_tree(p);
  const std::vector<RgKdBounds> b = kd_tree_bounds(p);
  std::size_t checked = 0;
  auto walk = [&](auto&& self, std::size_t lo, std::size_t hi, std::uint32_t id) -> void {
    if (lo >= hi) return;
    const std::size_t mid = lo + (hi - lo) / 2;
    const int axis = p[mid].axis;
    if (hi - lo == 1) {
      EXPECT_EQ(axis, 3);
      return;
    }
    ASSERT_LT(axis, 3);
    if (id < 1024) {  // every photon of a range, against the node's boxes
      for (int k = 0; k < 3; ++k) {
        float lo_p = INFINITY, hi_p = -INFINITY, lo_n = INFINITY, hi_n = -INFINITY;
        for (std::size_t i = lo; i < hi; ++i) {
          lo_p = std::min(lo_p, p[i].pos[k]);
          hi_p = std::max(hi_p, p[i].pos[k]);
          lo_n = std::min(lo_n, p[i].normal[k]);
          hi_n = std::max(hi_n, p[i].normal[k]);
        }
        EXPECT_EQ(b[id].lo[k], lo_p) << id;
        EXPECT_EQ(b[id].hi[k], hi_p) << id;
        EXPECT_EQ(b[id].normal_lo[k], lo_n) << id;
        EXPECT_EQ(b[id].normal_hi[k], hi_n) << id;
      }
      for (std::size_t i = lo; i < mid; ++i) EXPECT_LE(p[i].pos[axis], p[mid].pos[axis]);
      for (std::size_t i = mid + 1; i < hi; ++i) EXPECT_GE(p[i].pos[axis], p[mid].pos[axis]);
      ++checked;
    }
    self(self, lo, mid, 2 * id);
    self(self, mid + 1, hi, 2 * id + 1);
  };
  walk(walk, 0, p.size(), 1);
  EXPECT_EQ(checked, 1023u);
}

}  // namespace
}  // namespace rg
