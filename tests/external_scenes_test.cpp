// The public scenes in scenes/external/ (made by others: see each SOURCE.md), rendered
// at their defaults against our path tracer's reference (65536 spp), the way the hard
// scenes are: a relMSE bound at about twice what each measures, and every term's image
// mean within 1% of the reference's, except the biases listed, each bounded at about
// 1.5x what it measures (regression bounds for the accuracy work).
#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include "host/base/image.h"
#include "host/base/metrics.h"
#include "host/base/output.h"
#include "host/render/render.h"
#include "host/scene/scene.h"
#include "tests/test_scenes.h"

namespace rg {
namespace {

constexpr int kTotal = RG_NUM_TERMS;  // the total image, after the terms

struct ExternalCase {
  const char* scene;
  double total_relmse;
  std::vector<std::pair<int, double>> mean_bounds = {};  // beyond the default 1%
};

void PrintTo(const ExternalCase& c, std::ostream* os) {
  *os << c.scene;
}

// Both are 64x64. Their direct term's mean was high at the defaults (+1.0%, +1.6..1.9%):
// the one G-buffer pass sat at a seeded sub-pixel offset, the same in every pixel, and
// the direct term's 64 point samples had the near field of the light. With the pass at
// the pixel centres and the emitters exact, it is within 0.3% (figures below, before
// in brackets).
const ExternalCase kExternal[] = {
    // Four ASCII PLYs, z up, materials in the JSON. Measured: total 0.00048 (0.0011);
    // direct +0.09..0.14% (+0.8..1.0%), indirect -0.4..+0.5% (+0.4..1.9% while the final
    // gather's rays started a texel off the surface and took planes met past the open
    // front's rim for hits: final_gather.cpp, closed_edges.h).
    {"luxcore-cornell", 0.00075},
    // OBJ/MTL with negative indices and a face doubled on itself. Measured: total
    // 0.00050 (0.00154); direct -0.1..-0.3% (+1.55..1.86%), indirect +0.4..+0.6%
    // (+1.0..1.5% as above; +1.3..1.8% before the stacked surfaces' area was counted
    // once, stacked_surfaces.h), total +0.0..+0.1% (+0.7..0.84%).
    {"mcguire-cornellbox-original", 0.00075},
};

class ExternalScene : public ::testing::TestWithParam<ExternalCase> {};

TEST_P(ExternalScene, MatchesReference) {
  const ExternalCase& c = GetParam();
  const std::string dir = test::source_path(std::string("scenes/external/") + c.scene);
  const Scene s = load_scene(dir);
  EXPECT_TRUE(s.warnings.empty()) << s.warnings[0];
  const RenderResult r = test::render_checked(s, RenderOptions());
  const double e = relmse(r.total, read_image(dir + "/reference/total.exr"));
  std::printf("%s: total relMSE %.3g (bound %.3g)\n", c.scene, e, c.total_relmse);
  EXPECT_LT(e, c.total_relmse);
  const Image variance = read_image(dir + "/reference/variance.exr");
  for (int t = 0; t <= kTotal; ++t) {
    const char* name = t == kTotal ? "total" : kTermNames[t];
    const Image& img = t == kTotal ? r.total : r.terms[t];
    double bound = 0.01;
    for (const auto& [bt, b] : c.mean_bounds)
      if (bt == t) bound = b;
    const FluxStats f = flux_stats(img, read_image(dir + "/reference/" + name + ".exr"),
                                   t == kTotal ? &variance : nullptr);
    std::printf("%s: %s mean / reference %.4f %.4f %.4f (bound %.3g)\n", c.scene, name, f.ratio(0),
                f.ratio(1), f.ratio(2), bound);
    EXPECT_FALSE(f.mean_differs(bound)) << c.scene << " " << name << " mean";
  }
  test::expect_error_estimate_matches(r, dir, c.scene);
}

INSTANTIATE_TEST_SUITE_P(Scenes, ExternalScene, ::testing::ValuesIn(kExternal),
                         [](const ::testing::TestParamInfo<ExternalCase>& i) {
                           std::string n;
                           for (const char* p = i.param.scene; *p; ++p)
                             if (*p != '-') n += *p;
                           return n;
                         });

}  // namespace
}  // namespace rg
