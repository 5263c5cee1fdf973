// The trace's overlap arithmetic on interval unions and its Chrome trace JSON
// (host/base/trace.h).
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

TEST(Trace, OverlapOfIntervalUnions) {
  using rg::trace::Kind;
  std::vector<rg::trace::Slice> s = {{Kind::opencl, "q", "a", 0, 10},
                                     {Kind::opencl, "q", "b", 5, 10},   // union [0, 15]
                                     {Kind::opencl, "q", "c", 20, 5},   // [20, 25]
                                     {Kind::vulkan, "v", "x", 12, 10},  // [12, 22]
                                     {Kind::host, "main", "h", 0, 100}};
  const rg::trace::Overlap o = rg::trace::overlap(s, Kind::opencl, Kind::vulkan);
  EXPECT_NEAR(o.a_seconds, 20e-6, 1e-15);
  EXPECT_NEAR(o.b_seconds, 10e-6, 1e-15);
  EXPECT_NEAR(o.both_seconds, 5e-6, 1e-15);  // [12, 15] and [20, 22]
  const nlohmann::json j = nlohmann::json::parse(rg::trace::chrome_json(s));
  int slices = 0;
  for (const auto& e : j.at("traceEvents")) slices += e.at("ph") == "X";
  EXPECT_EQ(slices, 5);
}

}  // namespace
