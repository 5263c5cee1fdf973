// The density estimate's visibility star (host/stages/photons/photon_density.h,
// cl/visibility_star.h): no photon or area from beyond a wall.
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

// A floor runs on under a 1 mm wall; photons (20000 W/m^2, uniform) fall only on the
// floor left of it. The normal and slab tests cannot tell the two sides apart (the same
// plane, the same facing): the visibility star must. 1 cm right of the wall the estimate
// is exactly 0; 1 cm left of it, the floor beyond the wall is left out of the area as
// its photons are, so the estimate is the true irradiance. Without occluders both are
// wrong, which shows the test can fail. The whole setup is also turned 30 degrees about
// the vertical, off the star's ray directions.
TEST(Photons, FloorRunningUnderAWallLendsNoPhotonsAcrossIt) {
  for (const float degrees : {0.0f, 30.0f}) {
    const float c = std::cos(degrees * std::numbers::pi_v<float> / 180.0f),
                sn = std::sin(degrees * std::numbers::pi_v<float> / 180.0f);
    auto turn = [&](float* p) {
      const float x = p[0], z = p[2];
      p[0] = c * x - sn * z;
      p[2] = sn * x + c * z;
    };
    auto quad = [&](std::vector<RgTriangle>& out, glm::vec3 a, glm::vec3 b, glm::vec3 cc,
                    glm::vec3 d) {
      auto tri = [&](glm::vec3 p, glm::vec3 q, glm::vec3 r) {
        RgTriangle t{};
        for (int k = 0; k < 3; ++k) t.v0[k] = p[k], t.v1[k] = q[k], t.v2[k] = r[k];
        turn(t.v0), turn(t.v1), turn(t.v2);
        out.push_back(t);
      };
      tri(a, b, cc);
      tri(a, cc, d);
    };
    std::vector<RgTriangle> floor, all;
    quad(floor, {-1, 0, -1}, {-1, 0, 1}, {1, 0, 1}, {1, 0, -1});  // facing +y
    all = floor;
    for (float x : {0.0f, 0.001f}) quad(all, {x, 0, -1}, {x, 1, -1}, {x, 1, 1}, {x, 0, 1});
    quad(all, {0, 1, -1}, {0.001f, 1, -1}, {0.001f, 1, 1}, {0, 1, 1});
    DensityGeometry with;
    const Bvh sb = build_bvh(floor), ob = build_bvh(all);
    with.surface_tris = sb.reorder(floor);
    with.surface_nodes = sb.nodes;
    with.occluder_tris = ob.reorder(all);
    with.occluder_nodes = ob.nodes;
    with.ray_epsilon = 3e-5f;
    DensityGeometry without = with;
    without.occluder_tris.clear();
    without.occluder_nodes.clear();

    constexpr std::size_t kPhotons = 40000;
    constexpr double kE = kPhotons / 2.0;  // W/m^2 on the 2 m^2 left of the wall
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    std::vector<RgPhoton> photons(kPhotons);
    for (std::size_t i = 0; i < kPhotons; ++i) {
      RgPhoton& p = photons[i];
      p = {};
      p.pos[0] = -u(rng);
      p.pos[2] = 2.0f * u(rng) - 1.0f;
      turn(p.pos);
      p.normal[1] = 1.0f;
      p.dir[1] = 1.0f;
      for (float& w : p.power) w = 1.0f;
      p.key = static_cast<rg_u32>(i);
    }
    build_kd_tree(photons);
    std::vector<RgQuery> dark, lit;
    for (int i = 0; i < 50; ++i) {
      RgQuery q{};
      q.normal[1] = 1.0f;
      q.pos[0] = 0.011f;
      q.pos[2] = -0.5f + 0.02f * static_cast<float>(i);
      dark.push_back(q);
      turn(dark.back().pos);
      q.pos[0] = -0.01f;
      lit.push_back(q);
      turn(lit.back().pos);
    }
    DensitySettings d;
    d.k = 100;             // about a 4 cm radius here ...
    d.range_count = 1000;  // ... widened to about 13 cm: 3% noise per estimate
    d.max_radius = 0.2f;
    ClContext cl;
    auto mean = [&](const DensityGeometry& g, const std::vector<RgQuery>& q, float* max_e) {
      const DensityResult r = PhotonDensity(cl, photons, &g).estimate(q, d);
      double sum = 0.0;
      *max_e = 0.0f;
      for (std::size_t i = 0; i < q.size(); ++i) {
        sum += r.irradiance[3 * i];
        *max_e = std::max(*max_e, r.irradiance[3 * i]);
      }
      return sum / static_cast<double>(q.size());
    };
    float max_dark = 0.0f, max_lit = 0.0f;
    const double e_dark = mean(with, dark, &max_dark), e_lit = mean(with, lit, &max_lit);
    std::printf("turned %g: with the star: dark %.4g (max %.4g), lit %.4g (true %.4g)\n", degrees,
                e_dark, max_dark, e_lit, kE);
    EXPECT_EQ(max_dark, 0.0f) << degrees;
    EXPECT_NEAR(e_lit, kE, 0.03 * kE) << degrees;  // 50 estimates, overlapping: ~1% noise
    const double n_dark = mean(without, dark, &max_dark), n_lit = mean(without, lit, &max_lit);
    std::printf("turned %g: without: dark %.4g, lit %.4g\n", degrees, n_dark, n_lit);
    EXPECT_GT(n_dark, 0.1 * kE) << degrees;
    EXPECT_GT(std::abs(n_lit - kE), 0.1 * kE) << degrees;
  }
}

}  // namespace
}  // namespace rg

namespace rg {
namespace {

// 30000 photons on the plane y = 0 in [-1, 1]^2, a third of them in the strip |x| < 0.05
// (density 5000 and 55000 per unit area), powers 1 +- 0.5 per channel.
std::vector<RgPhoton> strip_photons(std::mt19937& rng) {
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::vector<RgPhoton> photons(30000);
  for (std::size_t i = 0; i < photons.size(); ++i) {
    RgPhoton& p = photons[i];
    p = {};
    p.pos[0] = i % 3 == 0 ? 0.05f * u(rng) : u(rng);
    p.pos[2] = u(rng);
    p.normal[1] = p.dir[1] = 1.0f;
    for (float& w : p.power) w = 1.0f + 0.5f * u(rng);
    p.key = static_cast<rg_u32>(i);
  }
  return photons;
}

// `count` queries facing +y at x = x0 + i dx (across the strip), z uniform in +-z_spread.
std::vector<RgQuery> queries_across(std::mt19937& rng, int count, float x0, float dx,
                                    float z_spread) {
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::vector<RgQuery> queries;
  for (int i = 0; i < count; ++i) {
    RgQuery q{};
    q.normal[1] = 1.0f;
    q.pos[0] = x0 + dx * static_cast<float>(i);
    q.pos[2] = z_spread * u(rng);
    queries.push_back(q);
  }
  return queries;
}

// Brute force over `plain`: each photon's distance in the plane y = 0 from the query q,
// and the distance to the k-th nearest.
struct BruteNeighbours {
  std::vector<double> dist;
  double r_k = 0.0;
};
BruteNeighbours brute_neighbours(const std::vector<RgPhoton>& plain, const RgQuery& q, unsigned k) {
  BruteNeighbours b;
  for (const RgPhoton& p : plain)
    b.dist.push_back(std::hypot(p.pos[0] - q.pos[0], p.pos[2] - q.pos[2]));
  std::vector<double> sorted = b.dist;
  std::nth_element(sorted.begin(), sorted.begin() + (k - 1), sorted.end());
  b.r_k = sorted[k - 1];
  return b;
}

// The caustics' estimate as the tests below take it: 128 nearest photons, cone-filtered,
// widened toward `range_count`, choosing its radius where ici_gamma > 0.
DensitySettings cone_settings(unsigned range_count, float ici_gamma) {
  DensitySettings d;
  d.k = 128;
  d.cone = true;
  d.range_count = range_count;
  d.max_radius = 0.3f;
  d.ici_gamma = ici_gamma;
  return d;
}

// The caustic estimate widened past its k-NN radius (DensitySettings::range_count with
// the cone filter, --caustic-count): equal to the brute-force sum, over every photon
// within the widened radius r = r_k sqrt(count / (k - 1)), of its power times
// 1 - d / (cone_k r), over pi r^2 (1 - 2 / (3 cone_k)); r_k being the distance to the
// k-th nearest photon. Photons uniform on a plane with a denser strip, queries on and
// off it, no geometry.
TEST(Photons, ConeFilteredRangeEstimateEqualsBruteForce) {
  std::mt19937 rng(5);
  const std::vector<RgPhoton> plain = strip_photons(rng);  // scene order, for the brute force
  std::vector<RgPhoton> photons = plain;
  build_kd_tree(photons);
  const std::vector<RgQuery> queries = queries_across(rng, 40, -0.5f, 0.025f, 0.3f);
  const DensitySettings d = cone_settings(700, 0.0f);
  ClContext cl;
  const DensityResult r = PhotonDensity(cl, photons).estimate(queries, d);
  for (std::size_t i = 0; i < queries.size(); ++i) {
    const BruteNeighbours b = brute_neighbours(plain, queries[i], d.k);
    const std::vector<double>& dist = b.dist;
    const double rk = b.r_k;
    const double rad =
        std::min(rk * std::sqrt(double(d.range_count) / (d.k - 1)), double(d.max_radius));
    double sum = 0.0;
    int n = 0;
    for (std::size_t j = 0; j < plain.size(); ++j)
      if (dist[j] < rad) {
        sum += plain[j].power[0] * (1.0 - dist[j] / (d.cone_k * rad));
        ++n;
      }
    const double want = sum / (3.14159265358979 * rad * rad * (1.0 - 2.0 / (3.0 * d.cone_k)));
    EXPECT_NEAR(r.irradiance[3 * i] / want, 1.0, 2e-4) << i;
    EXPECT_NEAR(r.found[i], n, 2) << i;  // photons at the radius, to rounding
  }
}

// The radius chosen per query (DensitySettings::ici_gamma, the caustics' default): the
// kernel against a brute-force ICI over the same radii (from r_k to the widened radius,
// nr = round(log2(area ratio)) + 1 of them, areas evenly spaced in log): each radius's
// cone-filtered estimate of R + G + B with its Poisson deviation sqrt(sum of squared
// weighted powers), over pi r^2; the largest radius whose interval (estimate +- gamma
// deviations) meets those of all smaller ones. Queries whose choice is within 1e-3 of a
// tie are skipped (float against double). The same photons as above: by the strip's
// edges, where the widest estimate blurs the step in density (5000 to 55000 per unit
// area), the chosen radii must be smaller and the estimates nearer the true density.
TEST(Photons, RadiusChosenPerQueryMatchesBruteForceAndFollowsEdges) {
  std::mt19937 rng(5);
  const std::vector<RgPhoton> plain = strip_photons(rng);
  std::vector<RgPhoton> photons = plain;
  build_kd_tree(photons);
  const std::vector<RgQuery> queries = queries_across(rng, 81, -0.4f, 0.01f, 0.5f);
  const DensitySettings d = cone_settings(1024, 2.0f);
  ClContext cl;
  const PhotonDensity density(cl, photons);
  const DensityResult r = density.estimate(queries, d);
  DensitySettings widest = d;
  widest.ici_gamma = 0.0f;
  const DensityResult rw = density.estimate(queries, widest);
  const double pi = 3.14159265358979, norm = 1.0 - 2.0 / (3.0 * d.cone_k);
  int judged = 0, near_edge = 0, smaller = 0;
  double err_chosen = 0.0, err_widest = 0.0;
  for (std::size_t i = 0; i < queries.size(); ++i) {
    const BruteNeighbours b = brute_neighbours(plain, queries[i], d.k);
    const std::vector<double>& dist = b.dist;
    const double r2 = b.r_k * b.r_k;
    const double w2 = std::min(r2 * d.range_count / (d.k - 1), double(d.max_radius) * d.max_radius);
    const int nr = std::clamp(static_cast<int>(std::lround(std::log2(w2 / r2))) + 1, 2, 8);
    std::vector<double> rad(static_cast<std::size_t>(nr)), est(rad.size());
    double lo = -1e300, hi = 1e300, margin = 1e300;
    int pick = nr - 1;
    for (int j = 0; j < nr; ++j) {
      const double a2 = j == nr - 1 ? w2 : r2 * std::pow(w2 / r2, double(j) / (nr - 1));
      const double rj = std::sqrt(a2);
      double f = 0.0, var = 0.0, red = 0.0;
      for (std::size_t k = 0; k < plain.size(); ++k)
        if (dist[k] < rj) {
          const double w = 1.0 - dist[k] / (d.cone_k * rj);
          const double l = w * (plain[k].power[0] + plain[k].power[1] + plain[k].power[2]);
          f += l;
          var += l * l;
          red += w * plain[k].power[0];
        }
      rad[static_cast<std::size_t>(j)] = rj;
      est[static_cast<std::size_t>(j)] = red / (pi * a2 * norm);
      lo = std::max(lo, (f - d.ici_gamma * std::sqrt(var)) / (pi * a2));
      hi = std::min(hi, (f + d.ici_gamma * std::sqrt(var)) / (pi * a2));
      margin = std::min(margin, std::abs(hi - lo) / std::max(std::abs(hi), 1e-30));
      if (lo > hi) {
        pick = j - 1;
        break;
      }
    }
    const double truth = std::abs(queries[i].pos[0]) < 0.05f ? 55000.0 : 5000.0;
    const double edge = std::abs(std::abs(queries[i].pos[0]) - 0.05);
    if (edge > 0.005 && edge < 0.1) {
      ++near_edge;
      smaller += pick < nr - 1;
      err_chosen += std::abs(r.irradiance[3 * i] - truth) / truth;
      err_widest += std::abs(rw.irradiance[3 * i] - truth) / truth;
    }
    if (margin < 1e-3) continue;
    ++judged;
    EXPECT_NEAR(r.irradiance[3 * i] / est[static_cast<std::size_t>(pick)], 1.0, 2e-4)
        << i << " (radius " << pick << " of " << nr << ")";
  }
  std::printf(
      "%d of %zu queries judged; by the edges %d of %d chose a narrower radius, mean "
      "|error| %.3f against %.3f at the widest\n",
      judged, queries.size(), smaller, near_edge, err_chosen / near_edge, err_widest / near_edge);
  EXPECT_GE(judged, 70);
  EXPECT_GT(smaller, near_edge / 2);
  EXPECT_LT(err_chosen, 0.75 * err_widest);
}

// The estimate's blur (DensityResult::blur, from two radii about the one chosen): photons
// on the plane y = 0 in [-1, 1]^2 at a density of 10000 per unit area plus a ridge
// 40000 exp(-x^2 / (2 s^2)) high (s = 0.1), power 1; 500 queries at |x| < 0.35, for each
// of 8 photon sets. Against the known density f, the mean of (E - f)^2 - noise^2 is
// the estimates' mean squared bias (the noise's square counted off), and the mean of
// blur^2 - blur_noise^2 must match it within 30% (measured: 0.83 of it). On a uniform
// density (no bias) the latter reads -0.20 of the mean squared noise, not 0: the radii
// are multiples of the k-NN radius, inside which the halves' counts sum to k, so the
// halves' blurs are anti-correlated (cl/photon_density.cl). Held to 0.3 of it: without
// the noise counted off it would read above the noise.
TEST(Photons, BlurFromTwoRadiiMatchesTheTrueBias) {
  const DensitySettings d = cone_settings(1024, 2.0f);
  ClContext cl;
  constexpr double kS = 0.1, kFloor = 10000.0, kRidge = 40000.0;
  for (const bool ridge : {true, false}) {
    double bias2 = 0.0, blur2 = 0.0, noise2 = 0.0;
    int n = 0;
    for (unsigned set = 0; set < 8; ++set) {
      std::mt19937 rng(100 + set);
      std::uniform_real_distribution<float> u(-1.0f, 1.0f);
      std::normal_distribution<float> g(0.0f, static_cast<float>(kS));
      // Uniform 40000 (10000 per unit area), ridge kRidge * sqrt(2 pi) s * 2 of them.
      const int ridge_count =
          ridge
              ? static_cast<int>(std::lround(kRidge * std::sqrt(2.0 * std::numbers::pi) * kS * 2.0))
              : 0;
      std::vector<RgPhoton> photons;
      for (int i = 0; i < 40000 + ridge_count; ++i) {
        RgPhoton p{};
        p.pos[0] = i < 40000 ? u(rng) : g(rng);
        p.pos[2] = u(rng);
        p.normal[1] = p.dir[1] = 1.0f;
        for (float& w : p.power) w = 1.0f;
        p.key = static_cast<rg_u32>(i);
        photons.push_back(p);
      }
      build_kd_tree(photons);
      const std::vector<RgQuery> queries = queries_across(rng, 500, -0.35f, 0.0014f, 0.5f);
      const DensityResult r = PhotonDensity(cl, photons).estimate(queries, d);
      for (std::size_t i = 0; i < queries.size(); ++i) {
        const double x = queries[i].pos[0];
        const double f = kFloor + (ridge ? kRidge * std::exp(-x * x / (2.0 * kS * kS)) : 0.0);
        const double e = r.irradiance[3 * i] - f, dn = r.noise[3 * i];
        bias2 += e * e - dn * dn;
        blur2 += double(r.blur[3 * i]) * r.blur[3 * i] -
                 double(r.blur_noise[3 * i]) * r.blur_noise[3 * i];
        noise2 += dn * dn;
        ++n;
      }
    }
    std::printf("%s: mean squared bias %.4g, blur estimate %.4g, noise %.4g\n",
                ridge ? "ridge" : "uniform", bias2 / n, blur2 / n, noise2 / n);
    if (ridge) {
      EXPECT_GT(bias2, 0.2 * noise2);  // a bias the test can see
      EXPECT_NEAR(blur2 / bias2, 1.0, 0.3);
    } else {
      EXPECT_LT(std::abs(blur2), 0.3 * noise2);
    }
  }
}

}  // namespace
}  // namespace rg
