// The photon stage against the stored path-traced references, at 1M photons: the
// precomputed irradiance seen on the Cornell box's floor, back wall and ceiling against
// the reference's direct + caustic + indirect terms, and the caustic estimate on the
// floor under the glass sphere against the reference's caustic term.
#include <gtest/gtest.h>

#include <glm/glm.hpp>

#include "host/base/image.h"
#include "host/opencl/cl_context.h"
#include "host/opencl/cl_scene.h"
#include "host/stages/photons/photon_stage.h"
#include "host/stages/photons/photon_view.h"
#include "tests/test_scenes.h"

namespace rg {
namespace {

constexpr int kRes = 256;
constexpr unsigned kSpp = 4;

struct StageRun {
  Scene scene;
  std::vector<RgSurfaceHit> hits;
  PhotonView view;
};

StageRun run(const std::string& name) {
  StageRun s{load_scene(test::source_path("scenes/" + name)), {}, {}};
  ClContext cl;
  ClScene cs(cl, s.scene);
  PhotonStageSettings ps;  // the defaults: the counts planned from the scene
  PhotonStage st = run_photon_stage(cl, cs, s.scene, ps, 1);
  s.view = render_photon_view(cl, cs, s.scene, st, kRes, kRes, kSpp, 1);
  s.hits = first_diffuse_hits(cl, cs, s.scene, kRes, kRes, kSpp, 1, nullptr);
  return s;
}

Image ref_terms(const std::string& name, std::initializer_list<const char*> terms) {
  Image sum;
  for (const char* t : terms) {
    Image img = read_image(test::source_path("scenes/" + name + "/reference/" + t + ".exr"));
    if (sum.rgb.empty())
      sum = img;
    else
      for (std::size_t i = 0; i < sum.rgb.size(); ++i) sum.rgb[i] += img.rgb[i];
  }
  return sum;
}

// Pixels whose samples, and all four neighbours' samples, land on `objects` (so no
// silhouette or material edge runs through them) and pass `keep`.
template <class Keep>
std::vector<std::size_t> mask(const StageRun& s, std::initializer_list<const char*> objects,
                              Keep keep) {
  auto ok = [&](int x, int y) {
    if (x < 0 || y < 0 || x >= kRes || y >= kRes) return false;
    for (unsigned k = 0; k < kSpp; ++k) {
      const RgSurfaceHit& h = s.hits[(static_cast<std::size_t>(y) * kRes + x) * kSpp + k];
      if (h.triangle < 0) return false;
      const std::string& o = s.scene.object_names[s.scene.tri_object[h.triangle]];
      bool in = false;
      for (const char* name : objects) in = in || o == name;
      if (!in || !keep(h)) return false;
    }
    return true;
  };
  std::vector<std::size_t> px;
  for (int y = 0; y < kRes; ++y)
    for (int x = 0; x < kRes; ++x)
      if (ok(x, y) && ok(x - 1, y) && ok(x + 1, y) && ok(x, y - 1) && ok(x, y + 1))
        px.push_back(static_cast<std::size_t>(y) * kRes + x);
  return px;
}

double relmse_on(const Image& a, const Image& ref, const std::vector<std::size_t>& px) {
  double s = 0.0;
  for (std::size_t p : px)
    for (int c = 0; c < 3; ++c) {
      const double d = static_cast<double>(a.rgb[3 * p + c]) - ref.rgb[3 * p + c];
      s += d * d / (static_cast<double>(ref.rgb[3 * p + c]) * ref.rgb[3 * p + c] + 0.01);
    }
  return s / static_cast<double>(3 * px.size());
}

// Bound 0.01: an estimate from k = 100 photons has relative noise 1/sqrt(k) = 0.1, and
// relMSE weighs it by ref^2 / (ref^2 + 0.01) < 1, so noise alone stays under 0.01; the
// photon map's blur (about 5 mm here) adds little on these smooth surfaces.
TEST(PhotonStage, CornellBoxIrradianceMatchesPathTracer) {
  StageRun s = run("cornell-box");
  Image ref = ref_terms("cornell-box", {"direct", "caustic", "indirect"});
  auto px = mask(s, {"white_0", "white_1", "white_2"}, [](const RgSurfaceHit&) { return true; });
  ASSERT_GT(px.size(), 10000u);
  const double e = relmse_on(s.view.irradiance, ref, px);
  std::printf("floor, ceiling, back wall: %zu pixels, relMSE %.5f\n", px.size(), e);
  EXPECT_LT(e, 0.01);
}

// Bound 0.02: the cone-filtered estimate from k = 64 photons has relative noise about
// 1/sqrt(64) = 0.125 (relMSE ~0.016 where the caustic is bright), and the stored
// reference's own caustic noise adds to it.
TEST(PhotonStage, CausticUnderTheGlassSphereMatchesPathTracer) {
  StageRun s = run("cornell-caustics");
  Image ref = ref_terms("cornell-caustics", {"caustic"});
  const glm::vec2 contact(170.0f, 200.0f);  // the glass sphere touches the floor here
  auto px = mask(s, {"white_0"}, [&](const RgSurfaceHit& h) {
    return glm::length(glm::vec2(h.pos[0], h.pos[2]) - contact) < 150.0f;
  });
  ASSERT_GT(px.size(), 300u);
  const double e = relmse_on(s.view.caustic, ref, px);
  double mean_view = 0.0, mean_ref = 0.0;
  for (std::size_t p : px) {
    mean_view += s.view.caustic.rgb[3 * p];
    mean_ref += ref.rgb[3 * p];
  }
  std::printf("floor under the glass sphere: %zu pixels, relMSE %.5f, mean %.4f vs %.4f\n",
              px.size(), e, mean_view / double(px.size()), mean_ref / double(px.size()));
  EXPECT_LT(e, 0.02);
  EXPECT_NEAR(mean_view / mean_ref, 1.0, 0.05);  // the caustic's power, not just its shape
}

}  // namespace
}  // namespace rg
