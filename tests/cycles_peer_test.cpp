// The Cycles peer: the export carries rastergi's scene exactly, and Cycles renders the
// same scene as our reference path tracer (within the two renders' noise), so a speed
// ratio against it compares renders of one scene.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>

#include "bench/harness/cycles_peer.h"
#include "host/base/image.h"
#include "host/base/metrics.h"
#include "host/opencl/cl_context.h"
#include "host/reference/path_tracer.h"
#include "tests/memory_files.h"
#include "tests/test_scenes.h"

namespace rg {
namespace {

namespace fs = std::filesystem;

fs::path fresh_dir(const std::string& name) {
  return test::fresh_dir("rastergi-cycles-test-" + name);
}

TEST(CyclesPeer, ExportCarriesTheTrianglesMaterialsAndCamera) {
  const Scene s = load_scene(test::source_path("scenes/cornell-caustics"));
  const fs::path d = fresh_dir("export");
  write_cycles_job(s, 96, 64, {{.spp = 8, .seed = 3}}, 2, d.string());
  std::ifstream jf(d / "cycles-job.json");
  const nlohmann::json j = nlohmann::json::parse(jf);
  ASSERT_EQ(j.at("triangles").get<std::size_t>(), s.triangles.size());
  std::vector<float> v(9 * s.triangles.size());
  std::vector<int32_t> m(s.triangles.size());
  std::ifstream(d / "vertices.f32", std::ios::binary)
      .read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(v.size() * 4));
  std::ifstream(d / "materials.i32", std::ios::binary)
      .read(reinterpret_cast<char*>(m.data()), static_cast<std::streamsize>(m.size() * 4));
  for (std::size_t t = 0; t < s.triangles.size(); ++t) {
    const RgTriangle& tri = s.triangles[t];
    const float* w[3] = {tri.v0, tri.v1, tri.v2};
    for (int k = 0; k < 9; ++k) ASSERT_EQ(v[9 * t + k], w[k / 3][k % 3]) << "triangle " << t;
    ASSERT_EQ(m[t], s.tri_material[t]) << "triangle " << t;
  }
  int mirrors = 0, glass = 0, emitters = 0;
  for (std::size_t i = 0; i < s.materials.size(); ++i) {
    const nlohmann::json& mj = j.at("materials").at(i);
    mirrors += mj.at("type") == "mirror";
    glass += mj.at("type") == "glass";
    emitters += mj.at("emission").at(0).get<float>() > 0.0f;
    if (mj.at("type") == "glass") {
      EXPECT_FLOAT_EQ(mj.at("ior").get<float>(), 1.5f);
    }
  }
  EXPECT_EQ(mirrors, 1);
  EXPECT_EQ(glass, 1);
  EXPECT_EQ(emitters, 1);
  // Blender's vertical-fit pinhole through (u, v) is forward + (2u - 1) tan(fov/2) aspect
  // right + (1 - 2v) tan(fov/2) up: it must give our camera's ray at every corner.
  const RgCamera cam = make_camera(s.camera, 96, 64);
  const nlohmann::json& c = j.at("camera");
  const double t = std::tan(0.5 * c.at("fov_y_rad").get<double>()), aspect = 96.0 / 64.0;
  EXPECT_EQ(j.at("width"), 96);
  EXPECT_EQ(j.at("height"), 64);
  for (const auto& [u, vv] : {std::pair{0.0, 0.0}, {1.0, 0.0}, {0.0, 1.0}, {0.3, 0.8}}) {
    for (int k = 0; k < 3; ++k) {
      const double blender = c.at("forward").at(k).get<double>() +
                             (2 * u - 1) * t * aspect * c.at("right").at(k).get<double>() +
                             (1 - 2 * vv) * t * c.at("up").at(k).get<double>();
      const double ours = cam.forward[k] + (2 * u - 1) * cam.right[k] + (1 - 2 * vv) * cam.up[k];
      EXPECT_NEAR(blender, ours, 1e-5) << "u " << u << " v " << vv << " axis " << k;
    }
  }
  EXPECT_LT(c.at("clip_start").get<double>(), 0.01);  // the Cornell box is 556 units
  EXPECT_GT(c.at("clip_end").get<double>(), 1e4);
}

TEST(CyclesPeer, NamesAMissingBlender) {
  try {
    find_blender("/nonexistent/blender");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/blender: not an executable"),
              std::string::npos)
        << e.what();
  }
}

// Cycles at a few independent seeds against a reference, per pixel and channel: the
// mean over seeds m, their sample variance s^2 and the reference's own variance v.
// Without a bias, E[(m - ref)^2] = s^2 / N + v, so the relMSE observed over the relMSE
// those variances predict is 1 within its noise; a wrong camera, emitter, material or
// image orientation puts it far outside. Each channel's image mean is held too, within
// 1% plus 4 standard deviations of the two noises (a bias of 1% in the mean alone
// would barely move the ratio at these spp).
struct Agreement {
  double observed = 0.0, expected = 0.0;             // relMSE
  std::array<double, 3> mean_ratio{}, mean_sigma{};  // ours / reference; its noise, relative
  double ratio() const { return observed / expected; }
};

Agreement agreement(const std::vector<CyclesRender>& r, const Image& ref, const Image& var) {
  Agreement a;
  const double n = static_cast<double>(r.size());
  std::array<double, 3> sum{}, sum_ref{}, var_sum{};
  for (std::size_t i = 0; i < ref.rgb.size(); ++i) {
    double m = 0.0, m2 = 0.0;
    for (const CyclesRender& c : r) m += c.image.rgb[i];
    m /= n;
    for (const CyclesRender& c : r) m2 += (c.image.rgb[i] - m) * (c.image.rgb[i] - m);
    const double w = 1.0 / (static_cast<double>(ref.rgb[i]) * ref.rgb[i] + 0.01);
    const double noise = m2 / (n - 1.0) / n + var.rgb[i];
    a.observed += (m - ref.rgb[i]) * (m - ref.rgb[i]) * w;
    a.expected += noise * w;
    sum[i % 3] += m;
    sum_ref[i % 3] += ref.rgb[i];
    var_sum[i % 3] += noise;
  }
  for (int c = 0; c < 3; ++c) {
    a.mean_ratio[c] = sum[c] / sum_ref[c];
    a.mean_sigma[c] = std::sqrt(var_sum[c]) / sum_ref[c];
  }
  const double px = static_cast<double>(ref.rgb.size());
  a.observed /= px;
  a.expected /= px;
  return a;
}

void expect_agreement(const Agreement& a, const std::string& name) {
  std::printf(
      "%s: relMSE %.3g observed over %.3g expected from the noise: %.3f; image mean "
      "ratio %.4f %.4f %.4f (noise %.4f %.4f %.4f)\n",
      name.c_str(), a.observed, a.expected, a.ratio(), a.mean_ratio[0], a.mean_ratio[1],
      a.mean_ratio[2], a.mean_sigma[0], a.mean_sigma[1], a.mean_sigma[2]);
  EXPECT_GT(a.ratio(), 0.8) << name;
  EXPECT_LT(a.ratio(), 1.25) << name;
  for (int c = 0; c < 3; ++c) {
    EXPECT_LT(std::abs(a.mean_ratio[c] - 1.0), 0.01 + 4.0 * a.mean_sigma[c])
        << name << " channel " << c;
  }
}

std::vector<CyclesJobRender> seeds(int count, unsigned spp) {
  std::vector<CyclesJobRender> jobs;
  for (int k = 0; k < count; ++k)
    jobs.push_back({.spp = spp, .seed = 101u + static_cast<unsigned>(k)});
  return jobs;
}

std::string blender_or_fail() {
  const std::string blender = find_blender();
  EXPECT_FALSE(blender.empty()) << "no blender on PATH: install the Debian package blender "
                                   "(.ci/install-deps does)";
  return blender;
}

// Both Cornell scenes at 4 seeds of 16 spp against their stored references.
TEST(CyclesPeer, RendersTheCornellScenesAsTheStoredReferencesWithinNoise) {
  const std::string blender = blender_or_fail();
  if (blender.empty()) return;
  for (const char* name : {"cornell-box", "cornell-caustics"}) {
    const Scene s = load_scene(test::source_path(std::string("scenes/") + name));
    const std::string ref_dir = test::source_path(std::string("scenes/") + name + "/reference");
    const Image ref = read_image(ref_dir + "/total.exr");
    const Image var = read_image(ref_dir + "/variance.exr");
    const std::vector<CyclesRender> r =
        render_cycles(s, ref.width, ref.height, seeds(4, 16), CyclesSettings{.blender = blender},
                      fresh_dir(name).string());
    ASSERT_EQ(r.size(), 4u);
    expect_agreement(agreement(r, ref, var), name);
  }
}

// What the Cornell scenes leave unchecked: tinted specular surfaces (a mirror's Ks; glass
// that tints only what it transmits) and an image twice as wide as tall, against our own
// path tracer on the same scene. The bounce limit is left where it does not bind: at a
// low max_depth the two cut paths differently (after its last bounce Cycles still
// follows the sampled ray to an emitter, so a caustic seen in a mirror counts there;
// at max_depth 4 Cycles was 0.6 to 0.9% brighter).
TEST(CyclesPeer, TintedSpecularsAndAWideImageAsOurPathTracer) {
  const std::string blender = blender_or_fail();
  if (blender.empty()) return;
  test::MemoryFiles f;
  std::ifstream obj(test::source_path("scenes/cornell-caustics/cornell-caustics.obj"));
  f.files["s/cornell-caustics.obj"].assign(std::istreambuf_iterator<char>(obj), {});
  f.files["s/cornell-caustics.mtl"] =
      "newmtl white\nKd 0.725 0.71 0.68\nnewmtl red\nKd 0.63 0.065 0.05\nnewmtl green\n"
      "Kd 0.14 0.45 0.091\nnewmtl light\nKd 0.78 0.78 0.78\nKe 17 12 4\nnewmtl mirror\n"
      "illum 5\nKs 0.9 0.6 0.3\nnewmtl glass\nillum 7\nNi 1.5\nTf 0.5 0.8 1\n";
  f.files["s/scene.json"] =
      R"({"obj": "cornell-caustics.obj", "camera": {"eye": [278, 273, -800],
          "look_at": [278, 200, 0], "up": [0, 1, 0], "fov_y": 30},
          "resolution": [64, 32]})";
  const Scene s = load_scene_from(f, "s/scene.json");
  ClContext cl;
  ReferenceOptions ro;
  ro.spp = 1024;
  ro.seed = 5;
  ro.max_depth = s.settings.max_depth;
  ro.progress = false;
  const ReferenceResult ref = render_reference(cl, s, ro);
  const std::vector<CyclesRender> r = render_cycles(
      s, 64, 32, seeds(4, 256), CyclesSettings{.blender = blender}, fresh_dir("tinted").string());
  ASSERT_EQ(r.size(), 4u);
  ASSERT_EQ(r[0].image.width, 64);
  expect_agreement(agreement(r, ref.total, ref.variance), "tinted, 64x32");
}

}  // namespace
}  // namespace rg
