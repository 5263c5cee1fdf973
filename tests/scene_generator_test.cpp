// The generated scaling scenes (host/scene/scene_generator.h): a tessellated sphere in
// the room, of about the asked count, closed and wound outward.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <set>
#include <sstream>

#include "bench/harness/bench.h"
#include "bench/harness/pareto.h"
#include "bench/harness/scaling.h"
#include "bench/harness/svg_plot.h"
#include "host/base/trace.h"
#include "host/scene/scene_generator.h"

namespace {

TEST(SceneGenerator, TessellatedRoomIsAClosedOutwardSphere) {
  for (unsigned want : {8u, 1000u, 100000u}) {
    const rg::Scene s = rg::tessellated_room(want);
    const rg::Scene room = rg::load_default_scene();
    const std::size_t n = s.triangles.size() - room.triangles.size();
    EXPECT_NEAR(double(n), double(want), 0.05 * want + 8) << want;
    std::map<std::pair<std::array<float, 3>, std::array<float, 3>>, int> edges;
    const glm::vec3 c(420, 80, 130);
    for (std::size_t t = room.triangles.size(); t < s.triangles.size(); ++t) {
      const RgTriangle& tr = s.triangles[t];
      const std::array<float, 3> v[3] = {{tr.v0[0], tr.v0[1], tr.v0[2]},
                                         {tr.v1[0], tr.v1[1], tr.v1[2]},
                                         {tr.v2[0], tr.v2[1], tr.v2[2]}};
      for (int e = 0; e < 3; ++e) ++edges[{v[e], v[(e + 1) % 3]}];
      const glm::vec3 a(v[0][0], v[0][1], v[0][2]), b(v[1][0], v[1][1], v[1][2]),
          d(v[2][0], v[2][1], v[2][2]);
      EXPECT_GT(glm::dot(glm::cross(b - a, d - a), (a + b + d) / 3.0f - c), 0.0f) << t;
    }
    for (const auto& [e, count] : edges) {
      EXPECT_EQ(count, 1);
      EXPECT_EQ(edges.count({e.second, e.first}), 1u) << "open edge";
    }
  }
}

}  // namespace
