// The Cycles peer: the export carries rastergi's scene exactly, and Cycles renders the
// same scene as our reference path tracer (within the two renders' noise), so a speed
// ratio against it compares renders of one scene.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "bench/harness/cycles_peer.h"
#include "host/base/image.h"
#include "host/base/metrics.h"
#include "tests/test_scenes.h"

namespace rg {
namespace {

namespace fs = std::filesystem;

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("rastergi-cycles-test-" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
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

// Cycles at a few independent seeds against the stored reference, per pixel and
// channel: the mean over seeds m, their sample variance s^2 and the reference's own
// variance v. Without a bias, E[(m - ref)^2] = s^2 / N + v, so the relMSE observed over
// the relMSE those variances predict is 1 within its noise; a wrong camera, emitter,
// material or image orientation puts it far outside. The image means hold within 1%
// besides (a bias of 1% in the mean alone would barely move the ratio at these spp).
TEST(CyclesPeer, RendersTheCornellScenesAsTheStoredReferencesWithinNoise) {
  const std::string blender = find_blender();
  ASSERT_FALSE(blender.empty()) << "no blender on PATH: install the Debian package blender "
                                   "(.ci/install-deps does)";
  constexpr int kSeeds = 4;
  constexpr unsigned kSpp = 16;
  for (const char* name : {"cornell-box", "cornell-caustics"}) {
    const Scene s = load_scene(test::source_path(std::string("scenes/") + name));
    const std::string ref_dir = test::source_path(std::string("scenes/") + name + "/reference");
    const Image ref = read_image(ref_dir + "/total.exr");
    const Image var = read_image(ref_dir + "/variance.exr");
    std::vector<CyclesJobRender> jobs;
    for (int k = 0; k < kSeeds; ++k) jobs.push_back({.spp = kSpp, .seed = 101u + k});
    const std::vector<CyclesRender> r =
        render_cycles(s, ref.width, ref.height, jobs, CyclesSettings{.blender = blender},
                      fresh_dir(name).string());
    ASSERT_EQ(r.size(), jobs.size());
    Image mean(ref.width, ref.height);
    double observed = 0.0, expected = 0.0;
    for (std::size_t i = 0; i < ref.rgb.size(); ++i) {
      double m = 0.0, m2 = 0.0;
      for (const CyclesRender& c : r) m += c.image.rgb[i];
      m /= kSeeds;
      for (const CyclesRender& c : r) m2 += (c.image.rgb[i] - m) * (c.image.rgb[i] - m);
      mean.rgb[i] = static_cast<float>(m);
      const double w = 1.0 / (static_cast<double>(ref.rgb[i]) * ref.rgb[i] + 0.01);
      observed += (m - ref.rgb[i]) * (m - ref.rgb[i]) * w;
      expected += (m2 / (kSeeds - 1) / kSeeds + var.rgb[i]) * w;
    }
    const double ratio = observed / expected, n = static_cast<double>(ref.rgb.size());
    const FluxStats f = flux_stats(mean, ref, &var);
    std::printf(
        "%s: Cycles %d x %u spp, relMSE %.3g observed over %.3g expected from the "
        "noise: %.3f; image mean ratio %.4f %.4f %.4f (%.2f s a render)\n",
        name, kSeeds, kSpp, observed / n, expected / n, ratio, f.ratio(0), f.ratio(1), f.ratio(2),
        r[0].seconds);
    EXPECT_GT(ratio, 0.8) << name;
    EXPECT_LT(ratio, 1.25) << name;
    EXPECT_LT(f.worst_ratio_error(), 0.01) << name;
  }
}

}  // namespace
}  // namespace rg
