// The first full image against the stored references: the direct term from shadow
// maps (and its trend in S), the emitted and caustic terms, exact darkness in a
// sealed box, the contact edges of the Cornell blocks, and no NaN or validation
// message anywhere.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <glm/glm.hpp>
#include <map>
#include <sstream>

#include "host/base/image.h"
#include "host/base/metrics.h"
#include "host/opencl/cl_context.h"
#include "host/opencl/cl_scene.h"
#include "host/reference/path_tracer.h"
#include "host/render/render.h"
#include "host/scene/kd_tree.h"
#include "host/stages/photons/irradiance_lattice.h"
#include "host/stages/photons/photon_density.h"
#include "host/stages/photons/photon_map.h"
#include "tests/test_scenes.h"
#include "vk/context.h"

namespace rg {
namespace {

Image ref_term(const std::string& scene, const char* term) {
  return read_image(test::source_path("scenes/" + scene + "/reference/" + term + ".exr"));
}

using test::render_checked;

// Few photons where a test reads only terms the photon maps do not enter.
RenderOptions few_photons() {
  RenderOptions o;
  o.photons.global_photons = 20000;
  o.photons.caustic_photons = 20000;
  return o;
}

// The direct term's error at S/4, S/2 and the default S: it falls as S doubles (the
// light samples estimate the shadowed share of the exact unshadowed light, so what is
// left is banding in the penumbrae), and at the default S it is well below the bound
// (measured 1.9e-4, 1.4e-4, 7.5e-5; 1e-4 at S when the samples carried the light too).
TEST(Render, CornellBoxDirectMatchesReferenceAndFallsWithS) {
  Scene s = load_scene(test::source_path("scenes/cornell-box"));
  const Image ref = ref_term("cornell-box", "direct");
  const unsigned S = RenderOptions().light_samples;
  double prev = 1e30;
  for (unsigned n : {S / 4, S / 2, S}) {
    RenderOptions o = few_photons();
    o.light_samples = n;
    const double e = relmse(render_checked(s, o).terms[RG_TERM_DIRECT], ref);
    std::printf("cornell-box direct, S = %u: relMSE %.3g\n", n, e);
    EXPECT_LT(e, prev) << "S = " << n;
    prev = e;
  }
  EXPECT_LT(prev, 0.00012);
}

// The emitted term is exact wherever a pixel is all light or all not light (the
// reference's emitted term has no noise there: every sample sees the same emitter).
// Over the whole image, the light seen directly and in a mirror is exact per pixel
// (emitter_images.h), so on cornell-box what is left is the reference's noise on the
// light's edge pixels (measured 2.2e-7; 8.3e-5 when pixels were sampled); on
// cornell-caustics the light seen through the glass sphere, sampled per pixel
// (measured 6.7e-4; 1.9e-3 before).
void expect_emitted_matches(const Image& x, const Image& ref, double whole_bound) {
  std::size_t smooth = 0, off = 0;
  for (int y = 1; y + 1 < ref.height; ++y)
    for (int i = 1; i + 1 < ref.width; ++i) {
      float lo = 1e30f, hi = -1e30f;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          lo = std::min(lo, ref.at(i + dx, y + dy)[0]);
          hi = std::max(hi, ref.at(i + dx, y + dy)[0]);
        }
      if (hi - lo > 1e-3f * hi) continue;
      ++smooth;
      for (int c = 0; c < 3; ++c)
        off += std::fabs(x.at(i, y)[c] - ref.at(i, y)[c]) > 1e-3f * ref.at(i, y)[c] + 1e-6f;
    }
  EXPECT_GT(smooth, std::size_t(ref.width) * ref.height / 2);
  EXPECT_EQ(off, 0u) << "of " << smooth << " smooth pixels";
  const double e = relmse(x, ref);
  std::printf("emitted: relMSE %.3g over the image (bound %.3g)\n", e, whole_bound);
  EXPECT_LT(e, whole_bound);
}

// The provisional indirect term issue 4 shipped, for comparison: the global map's
// photons whose previous vertex was diffuse, k = 128 nearest at each gather point.
Image provisional_indirect(const Scene& s, const RenderResult& r) {
  ClContext cl;
  ClScene cs(cl, s);
  const RenderOptions o;  // the render's defaults, its counts planned as the render plans them
  PhotonMaps maps =
      trace_photon_maps(cl, cs, s, with_photon_budget(cl, cs, s, o.photons, o.seed), o.seed);
  std::vector<RgPhoton> sub;
  for (const RgPhoton& p : maps.global)
    if (p.prev == RG_PREV_DIFFUSE) sub.push_back(p);
  build_kd_tree(sub);
  DensitySettings d;
  d.k = 128;
  d.max_radius = 0.1f * glm::length(s.bounds_max() - s.bounds_min());
  const DensityGeometry geo = density_geometry(s, cs.arrays, d.max_radius);
  PhotonDensity dens(cl, sub, &geo);
  std::vector<RgQuery> q(r.points.size());
  for (std::size_t i = 0; i < q.size(); ++i)
    for (int c = 0; c < 3; ++c) {
      q[i].pos[c] = r.points[i].pos[c];
      q[i].normal[c] = r.points[i].normal[c];
    }
  const DensityResult e = dens.estimate(q, d);
  Image img(r.total.width, r.total.height);
  for (std::size_t i = 0; i < q.size(); ++i)
    for (int c = 0; c < 3; ++c)
      img.rgb[3 * std::size_t(r.points[i].pixel) + c] +=
          r.points[i].weight[c] * r.points[i].albedo[c] / float(M_PI) * e.irradiance[3 * i + c];
  return img;
}

struct TermErrors {
  double emitted, direct, caustic, indirect, total;
};

TermErrors term_errors(const char* name, const RenderResult& r) {
  TermErrors e{};
  e.emitted = relmse(r.terms[RG_TERM_EMITTED], ref_term(name, "emitted"));
  e.direct = relmse(r.terms[RG_TERM_DIRECT], ref_term(name, "direct"));
  e.caustic = relmse(r.terms[RG_TERM_CAUSTIC], ref_term(name, "caustic"));
  e.indirect = relmse(r.terms[RG_TERM_INDIRECT], ref_term(name, "indirect"));
  e.total = relmse(r.total, ref_term(name, "total"));
  std::printf("%s: relMSE emitted %.3g, direct %.3g, caustic %.3g, indirect %.3g, total %.3g\n",
              name, e.emitted, e.direct, e.caustic, e.indirect, e.total);
  return e;
}

// Every term's image mean and the total's against the reference's: within 0.5% (plus 3
// sigma of the reference's noise, for the total) or the bound given, a known bias of
// that term's estimate held where it is (about 1.5x what it measures) until the
// accuracy work removes it.
void expect_means_match(const char* name, const RenderResult& r,
                        const std::map<int, double>& biased = {}) {
  const Image variance = ref_term(name, "variance");
  for (int t = 0; t <= RG_NUM_TERMS; ++t) {
    const bool total = t == RG_NUM_TERMS;
    const char* term = total ? "total" : kTermNames[t];
    const double bound = biased.count(t) ? biased.at(t) : 0.005;
    const FluxStats f =
        flux_stats(total ? r.total : r.terms[t], ref_term(name, term), total ? &variance : nullptr);
    std::printf("%s: %s mean / reference %.4f %.4f %.4f (bound %.3g)\n", name, term, f.ratio(0),
                f.ratio(1), f.ratio(2), bound);
    EXPECT_FALSE(f.mean_differs(bound)) << name << " " << term << " mean";
  }
}

// Default settings on cornell-box: every term and the total against the reference,
// and the final gather against the provisional indirect term it replaced.
TEST(Render, CornellBoxTermsMatchReference) {
  Scene s = load_scene(test::source_path("scenes/cornell-box"));
  RenderResult r = render_checked(s, RenderOptions());
  expect_emitted_matches(r.terms[RG_TERM_EMITTED], ref_term("cornell-box", "emitted"), 5e-7);
  for (float v : r.terms[RG_TERM_CAUSTIC].rgb) ASSERT_EQ(v, 0.0f);  // no mirror or glass
  const TermErrors e = term_errors("cornell-box", r);
  const double prov = relmse(provisional_indirect(s, r), ref_term("cornell-box", "indirect"));
  std::printf("cornell-box: provisional indirect %.3g\n", prov);
  // Measured: direct 7.5e-5, indirect 2.9e-4, total 2.7e-4 (before the direct term's
  // emitters were exact and the one G-buffer pass at the pixel centres: 1.7e-4, 3.1e-4,
  // 3.6e-4); bounds about 1.5x.
  EXPECT_LT(e.direct, 0.00012);
  EXPECT_LT(e.indirect, 0.00045);
  EXPECT_LT(e.indirect, prov);
  EXPECT_LT(e.total, 0.00042);
  // The indirect mean, seeds 1 to 3: -0.25..+0.2%. It was +0.5..+0.9% while the gather's
  // rays started a texel off the surface (final_gather.cpp's kNormalOffsetTexels) and
  // took planes met beyond the open front's rim for hits (closed_edges.h).
  expect_means_match("cornell-box", r);
  test::expect_error_estimate_matches(r, test::source_path("scenes/cornell-box"), "cornell-box");
}

// The irradiance cache (the default) against the full per-point gather on cornell-box
// and on cornell-caustics (its AA samples behind glass and mirror): the full gather
// runs for a small share of the gather points, and the indirect term is no further
// from the reference than the full gather's. Measured at 256x256: records 13.6% of
// the points (box) and 5.9% (caustics), indirect relMSE 2.3e-4 against 2.9e-4 (box)
// and 1.8e-4 against 2.0e-4 (caustics): the interpolation also smooths the gather's
// banding.
TEST(Render, IrradianceCacheGathersAFewRecordsAndLosesNoAccuracy) {
  for (const char* name : {"cornell-box", "cornell-caustics"}) {
    Scene s = load_scene(test::source_path(std::string("scenes/") + name));
    const Image ref = ref_term(name, "indirect");
    RenderOptions o;
    o.light_samples = 4;  // only the indirect term is read
    const RenderResult cached = render_checked(s, o);
    o.gather_cache.accuracy = 0.0f;
    const RenderResult full = render_checked(s, o);
    const double ec = relmse(cached.terms[RG_TERM_INDIRECT], ref);
    const double ef = relmse(full.terms[RG_TERM_INDIRECT], ref);
    std::printf("%s: %zu records of %zu gather points; indirect relMSE cached %.3g, full %.3g\n",
                name, cached.gather_records, cached.gather_points, ec, ef);
    EXPECT_LT(cached.gather_records * 5, cached.gather_points) << name;
    EXPECT_LT(ec, 1.05 * ef) << name;
  }
}

// cornell-caustics at defaults: direct, emitted (the light seen in the mirror sphere and
// on the glass one exactly per pixel, through the glass by deterministic specular
// chains per pixel sample), caustic (bound 0.002: 4x the reference's own caustic
// noise, halves relMSE 5.4e-4), indirect and total.
TEST(Render, CornellCausticsTermsMatchReference) {
  Scene s = load_scene(test::source_path("scenes/cornell-caustics"));
  RenderResult r = render_checked(s, RenderOptions());
  expect_emitted_matches(r.terms[RG_TERM_EMITTED], ref_term("cornell-caustics", "emitted"), 0.001);
  const TermErrors e = term_errors("cornell-caustics", r);
  // Measured: direct 6.5e-5, caustic 3.0e-4, indirect 1.7e-4, total 3.44e-4 (1.8e-4 and
  // 3.56e-4 while the gather saw through the spheres' outlines; 4.1e-4 and 4.3e-4 at
  // caustic k 64; before that: 2.5e-4, 6.1e-4, 2.1e-4, 7.7e-4); bounds about 1.5x, the
  // caustic's as above.
  EXPECT_LT(e.direct, 0.0001);
  EXPECT_LT(e.caustic, 0.002);
  EXPECT_LT(e.indirect, 0.00026);
  EXPECT_LT(e.total, 0.00052);
  // caustic +0.6..+0.75% (seeds 2 and 3: -0.4..+0.1%: the caustic map's own noise in
  // the mean, about 0.5%). The indirect mean, seeds 1 to 3, is -0.3..+0.1% (it was
  // +0.3..+0.55% while the gather's rays started a texel off the surface, and
  // +1.3..+1.6% while they passed through the spheres' outlines to the walls behind:
  // FinalGather.DoesNotSeeThroughTheSpheresOutlines).
  expect_means_match("cornell-caustics", r, {{RG_TERM_CAUSTIC, 0.011}});
  test::expect_error_estimate_matches(r, test::source_path("scenes/cornell-caustics"),
                                      "cornell-caustics");
}

// The final gather's indirect term converges as the directions D and the resolution R
// grow (each step closer to the reference; what remains is the photon map's blur).
TEST(Render, IndirectConvergesWithDirectionsAndResolution) {
  Scene s = load_scene(test::source_path("scenes/cornell-box"));
  const Image ref = ref_term("cornell-box", "indirect");
  double prev = 1e30;
  for (auto [d, res] : {std::pair{16u, 64u}, std::pair{64u, 128u}, std::pair{256u, 256u}}) {
    RenderOptions o;
    o.light_samples = 4;  // only the indirect term is read
    o.directions = d;
    o.gather_res = res;
    const double e = relmse(render_checked(s, o).terms[RG_TERM_INDIRECT], ref);
    std::printf("cornell-box indirect, D = %u, R = %u: relMSE %.4g\n", d, res, e);
    EXPECT_LT(e, prev);
    prev = e;
  }
}

// Where world point p lands in the image (pixel coordinates, y down).
glm::vec2 project(const RgCamera& c, const glm::vec3& p) {
  const glm::vec3 d = p - glm::vec3(c.eye[0], c.eye[1], c.eye[2]);
  const glm::vec3 f(c.forward[0], c.forward[1], c.forward[2]),
      r(c.right[0], c.right[1], c.right[2]), u(c.up[0], c.up[1], c.up[2]);
  const float z = glm::dot(d, f);
  const float su = glm::dot(d, r) / (glm::dot(r, r) * z),
              sv = glm::dot(d, u) / (glm::dot(u, u) * z);
  return {0.5f * (su + 1.0f) * float(c.width), 0.5f * (1.0f - sv) * float(c.height)};
}

// Profiles across the bottom edges of the Cornell blocks, where they stand on the
// floor: the direct term on either side of each contact edge against the reference,
// pixel by pixel. Light leaking under a block shows as a bright floor next to it, a
// dark gap (too much bias) as a dark band along the edge, each of the order of the
// floor's brightness. The bound, 4% of the brightest reference value in the profiles,
// leaves room for the light sampling's banding at S = 256 (1.9% measured); the pixel
// on the edge itself is left out (its error is pixel sampling: it is half floor, half
// block).
TEST(Render, BlockContactEdgesMatchReference) {
  Scene s = load_scene(test::source_path("scenes/cornell-box"));
  const Image ref = ref_term("cornell-box", "direct");
  RenderOptions o = few_photons();
  o.light_samples = 256;  // banding 1.9% of the peak here (5.7% at the default 64)
  o.spp = 4;              // every pixel area-sampled: this test is about the shadow test
  const Image x = render_checked(s, o).terms[RG_TERM_DIRECT];
  const RgCamera cam = make_camera(s.camera, x.width, x.height);
  // Bottom edges facing the camera: the tall block's front, the short block's front
  // and left faces.
  const glm::vec3 edges[3][2] = {
      {{265, 0, 296}, {423, 0, 247}}, {{130, 0, 65}, {290, 0, 114}}, {{82, 0, 225}, {130, 0, 65}}};
  // The scale: the brightest floor next to an edge in the reference.
  float peak = 0.0f;
  for (const auto& e : edges)
    for (float t = 0.15f; t <= 0.86f; t += 0.1f) {
      const glm::vec2 p = project(cam, e[0] + t * (e[1] - e[0]));
      for (int dy = -6; dy <= 6; ++dy) peak = std::max(peak, ref.at(int(p.x), int(p.y) + dy)[0]);
    }
  double worst = 0.0;
  int profiles = 0;
  for (const auto& e : edges)
    for (float t = 0.15f; t <= 0.86f; t += 0.1f) {
      const glm::vec2 p = project(cam, e[0] + t * (e[1] - e[0]));
      const int px = int(p.x), py = int(p.y);
      for (int dy = -6; dy <= 6; ++dy) {
        const float a = x.at(px, py + dy)[0], b = ref.at(px, py + dy)[0];
        if (dy != 0) worst = std::max(worst, double(std::fabs(a - b)) / peak);
      }
      ++profiles;
    }
  std::printf("%d profiles, worst |ours - ref| / peak %.3f off the edge pixel\n", profiles, worst);
  EXPECT_LT(worst, 0.04);
}

// Where the floor meets the back wall and the side walls: profiles of the indirect
// term across each corner line against the reference. The final gather's rays from a
// point next to a corner run along the other wall; a leak (rays slipping under the
// wall) or a dark seam would show there. The bound is relative to the brightest
// reference value in the profiles and allows the photon map's blur (the lattice's
// noise is ~10% a sample, averaged over many directions).
TEST(Render, CornersWhereFloorMeetsWallsMatchReference) {
  Scene s = load_scene(test::source_path("scenes/cornell-box"));
  const Image ref = ref_term("cornell-box", "indirect");
  RenderOptions o = RenderOptions();
  o.light_samples = 4;
  const Image x = render_checked(s, o).terms[RG_TERM_INDIRECT];
  const RgCamera cam = make_camera(s.camera, x.width, x.height);
  const glm::vec3 lines[3][2] = {{{10, 0, 559}, {546, 0, 559}},   // floor / back wall
                                 {{556, 0, 400}, {549, 0, 540}},  // floor / green wall
                                 {{0, 0, 400}, {0, 0, 540}}};     // floor / red wall
  float peak = 0.0f;
  std::vector<std::pair<int, int>> where;
  for (const auto& l : lines)
    for (float t = 0.1f; t <= 0.91f; t += 0.1f) {
      const glm::vec2 p = project(cam, l[0] + t * (l[1] - l[0]));
      where.push_back({int(p.x), int(p.y)});
      for (int dy = -6; dy <= 6; ++dy)
        for (int c = 0; c < 3; ++c) peak = std::max(peak, ref.at(int(p.x), int(p.y) + dy)[c]);
    }
  double worst = 0.0, mean = 0.0;
  int n = 0;
  for (auto [px, py] : where)
    for (int dy = -6; dy <= 6; ++dy) {
      if (dy == 0) continue;
      for (int c = 0; c < 3; ++c) {
        const double d = std::fabs(x.at(px, py + dy)[c] - ref.at(px, py + dy)[c]) / peak;
        worst = std::max(worst, d);
        mean += d;
        ++n;
      }
    }
  std::printf("%zu corner profiles: |ours - ref| / peak worst %.3f, mean %.3f\n", where.size(),
              worst, mean / n);
  EXPECT_LT(worst, 0.15);
  EXPECT_LT(mean / n, 0.05);
}

// Emitted + direct over the pixels selective AA touches, with and without it: the
// extra samples must bring those pixels closer to the reference (the pixel-area
// average the path tracer estimates).
TEST(Render, SelectiveAaLowersTheErrorOnEdgePixels) {
  for (const char* name : {"cornell-box", "cornell-caustics"}) {
    Scene s = load_scene(test::source_path(std::string("scenes/") + name));
    Image ref = ref_term(name, "emitted");
    const Image rd = ref_term(name, "direct");
    for (std::size_t i = 0; i < ref.rgb.size(); ++i) ref.rgb[i] += rd.rgb[i];
    RenderOptions o = few_photons();
    const RenderResult with = render_checked(s, o);
    o.aa.extra = 0;
    const RenderResult without = render_checked(s, o);
    auto masked_relmse = [&](const RenderResult& r) {
      double e = 0.0;
      std::size_t n = 0;
      for (std::size_t p = 0; p < with.aa_mask.size(); ++p) {
        if (!with.aa_mask[p]) continue;
        for (int c = 0; c < 3; ++c) {
          const double x = double(r.terms[RG_TERM_EMITTED].rgb[3 * p + c]) +
                           r.terms[RG_TERM_DIRECT].rgb[3 * p + c];
          const double y = ref.rgb[3 * p + c];
          e += (x - y) * (x - y) / (y * y + 0.01);
          ++n;
        }
      }
      return e / double(std::max<std::size_t>(n, 1));
    };
    const double a = masked_relmse(with), b = masked_relmse(without);
    std::printf(
        "%s: %zu pixels anti-aliased; their emitted + direct relMSE %.3g without, %.3g "
        "with %u extra samples\n",
        name, with.aa_pixels, b, a, RenderOptions().aa.extra);
    EXPECT_GT(with.aa_pixels, 1000u);
    EXPECT_LT(with.aa_pixels, with.aa_mask.size() / 4);  // selective: a minority of pixels
    EXPECT_LT(a, 0.5 * b);
  }
}

// The Cornell box translated by 1e5 and scaled by 1e-3 and 1e3, camera with it: every
// epsilon is relative to the scene (or to the coordinates' magnitude), so the direct
// term is the same image. Measured: 2e-6 (translated), ~1e-7 (scaled); before the light
// samples were lifted off their triangle, the translated box lost 6% of its direct
// light to the light occluding itself (relMSE 4.6e-4). The whole image goes through
// photon paths that rounding sends elsewhere, so it is not the same image to the bit:
// each must be as close to the stored path-traced reference as the original is (8
// directions and 20k photons make most of the error), within 10%. Measured: 0.0262 for
// the original, 0.0263, 0.0262, 0.0262 for the three.
TEST(Render, TranslatedAndScaledCornellBoxGivesTheSameDirectTermAndError) {
  const Scene base = load_scene(test::source_path("scenes/cornell-box"));
  const Image truth = read_image(test::source_path("scenes/cornell-box/reference/total.exr"));
  RenderOptions o = few_photons();
  o.light_samples = 16;
  o.directions = 8;
  const RenderResult r0 = render_checked(base, o);
  const Image& ref = r0.terms[RG_TERM_DIRECT];
  const double e0 = relmse(r0.total, truth);
  std::printf("cornell-box: total relMSE %.3g against the reference\n", e0);
  for (auto [scale, shift] :
       {std::pair{1.0f, 1e5f}, std::pair{1e-3f, 0.0f}, std::pair{1e3f, 0.0f}}) {
    Scene s = base;
    auto move = [&](float* v) {
      for (int c = 0; c < 3; ++c) v[c] = v[c] * scale + shift;
    };
    for (RgTriangle& t : s.triangles) {
      move(t.v0);
      move(t.v1);
      move(t.v2);
    }
    for (glm::vec3* p : {&s.camera.eye, &s.camera.look_at}) *p = *p * scale + glm::vec3(shift);
    const RenderResult r = render_checked(s, o);
    const double e = relmse(r.terms[RG_TERM_DIRECT], ref), et = relmse(r.total, truth);
    std::printf(
        "cornell-box x %g + %g: direct relMSE %.3g against the original, total %.3g "
        "against the reference\n",
        scale, shift, e, et);
    EXPECT_LT(e, 1e-4) << scale << " " << shift;
    EXPECT_LT(et, 1.1 * e0) << scale << " " << shift;
  }
}

// An axis-aligned box's six faces as OBJ quads, facing in or out.
std::string box_obj(const float lo[3], const float hi[3], bool inward, int& nv,
                    bool open_top = false) {
  std::ostringstream o;
  for (int axis = 0; axis < 3; ++axis)
    for (int side = 0; side < 2; ++side) {
      if (open_top && axis == 1 && side == 1) continue;
      const int a = (axis + 1) % 3, b = (axis + 2) % 3;
      float q[4][3];
      const int uv[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
      for (int k = 0; k < 4; ++k) {
        q[k][axis] = side ? hi[axis] : lo[axis];
        q[k][a] = uv[k][0] ? hi[a] : lo[a];
        q[k][b] = uv[k][1] ? hi[b] : lo[b];
      }
      // (a, b, axis) is right-handed, so this order faces +axis; flip as needed.
      const bool faces_plus = (side == 0) == inward;
      for (int k = 0; k < 4; ++k) o << "v " << q[k][0] << " " << q[k][1] << " " << q[k][2] << "\n";
      if (faces_plus)
        o << "f " << nv + 1 << " " << nv + 2 << " " << nv + 3 << " " << nv + 4 << "\n";
      else
        o << "f " << nv + 4 << " " << nv + 3 << " " << nv + 2 << " " << nv + 1 << "\n";
      nv += 4;
    }
  return o.str();
}

// A lit room with a sealed box inside it and the camera inside the sealed box: no
// light can arrive, so every term must be exactly zero (the shadow test may not leak
// at the box's inner edges and corners, the photon maps may not leak through its
// walls). With the box's lid removed, the same render is not black: the check can fail.
Scene sealed_scene(bool open_top) {
  int nv = 0;
  const float olo[3] = {-1, -1, -1}, ohi[3] = {1, 1, 1};
  const float ilo[3] = {-0.5f, -0.9f, -0.5f}, ihi[3] = {0.5f, 0.4f, 0.5f};
  std::string obj = "mtllib m.mtl\nusemtl white\n" + box_obj(olo, ohi, true, nv);
  obj += "usemtl white\n" + box_obj(ilo, ihi, true, nv, open_top);
  obj +=
      "usemtl light\nv -0.3 0.95 -0.3\nv 0.3 0.95 -0.3\nv 0.3 0.95 0.3\nv -0.3 0.95 0.3\n"
      "f " +
      std::to_string(nv + 1) + " " + std::to_string(nv + 2) + " " + std::to_string(nv + 3) + " " +
      std::to_string(nv + 4) + "\n";
  test::MemoryFiles f;
  f.files["s/s.obj"] = obj;
  f.files["s/m.mtl"] = "newmtl white\nKd 0.7 0.7 0.7\nnewmtl light\nKd 0 0 0\nKe 10 10 10\n";
  f.files["s/scene.json"] =
      R"({"obj": "s.obj", "camera": {"eye": [0.2, -0.4, 0.3], "look_at": [-0.5, 0.4, -0.5],
          "up": [0, 1, 0], "fov_y": 100}, "resolution": [96, 96]})";
  return load_scene_from(f, "s/scene.json");
}

// Depth peeling and fragment lists compute the same quantity: their indirect terms
// agree within 1e-4 relMSE on every test scene. Point by point, so at 128x128 (a
// quarter of the Cornell scenes' gather points; at 256x256 these full gathers took 2
// minutes of the suite).
TEST(Render, PeelAndListsAgree) {
  std::vector<Scene> scenes = {load_scene(test::source_path("scenes/cornell-box")),
                               load_scene(test::source_path("scenes/cornell-caustics")),
                               sealed_scene(true)};
  for (const Scene& s : scenes) {
    RenderOptions o = few_photons();
    o.light_samples = 4;
    o.directions = 64;
    o.gather_cache.accuracy = 0.0f;  // the gathers themselves, point by point
    o.width = std::min(s.settings.width, 128);
    o.height = std::min(s.settings.height, 128);
    o.gather_method = GatherMethod::lists;
    const Image a = render_checked(s, o).terms[RG_TERM_INDIRECT];
    o.gather_method = GatherMethod::peel;
    const Image b = render_checked(s, o).terms[RG_TERM_INDIRECT];
    const double e = relmse(a, b);
    std::printf("%s: peel vs lists relMSE %.3g\n", s.name.c_str(), e);
    EXPECT_LT(e, 1e-4) << s.name;
  }
}

TEST(Render, SealedBoxIsExactlyBlack) {
  RenderOptions o;
  o.photons.global_photons = 200000;
  RenderResult r = render_checked(sealed_scene(false), o);
  ASSERT_GT(r.gather_points, 0u);
  for (int t = 0; t < RG_NUM_TERMS; ++t) {
    std::size_t lit = 0;
    std::size_t first = 0;
    for (std::size_t i = 0; i < r.terms[t].rgb.size(); ++i)
      if (r.terms[t].rgb[i] != 0.0f && lit++ == 0) first = i / 3;
    EXPECT_EQ(lit, 0u) << kTermNames[t] << ": first lit pixel " << first % 96 << "," << first / 96;
  }
  RenderResult open = render_checked(sealed_scene(true), o);
  double direct = 0.0;
  for (float v : open.terms[RG_TERM_DIRECT].rgb) direct += v;
  EXPECT_GT(direct, 0.0);
}

}  // namespace
}  // namespace rg
