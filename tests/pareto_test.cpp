// The Pareto front and time-to-error (bench/harness/pareto.h) against brute force on
// random points and a known power law.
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

TEST(Pareto, FrontEqualsBruteForceOnRandomPoints) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 50; ++trial) {
    std::vector<rg::CostError> p;
    std::uniform_int_distribution<int> coarse(1, 8);  // coarse values make ties common
    const int n = 1 + trial % 20;
    for (int i = 0; i < n; ++i) p.push_back({double(coarse(rng)), double(coarse(rng))});
    std::set<std::size_t> brute;
    for (std::size_t i = 0; i < p.size(); ++i) {
      bool beaten = false;
      for (std::size_t j = 0; j < p.size(); ++j) {
        const bool no_worse = p[j].seconds <= p[i].seconds && p[j].error <= p[i].error;
        const bool better = p[j].seconds < p[i].seconds || p[j].error < p[i].error;
        // An exact twin beats the later copy, so that one of them stays.
        beaten |= j != i && no_worse && (better || j < i);
      }
      if (!beaten) brute.insert(i);
    }
    const std::vector<std::size_t> front = rg::pareto_front(p);
    EXPECT_EQ(std::set<std::size_t>(front.begin(), front.end()), brute) << "trial " << trial;
    for (std::size_t k = 1; k < front.size(); ++k) {
      EXPECT_GT(p[front[k]].seconds, p[front[k - 1]].seconds);
      EXPECT_LT(p[front[k]].error, p[front[k - 1]].error);
    }
  }
}

TEST(Pareto, TimeToErrorIsExactOnAPowerLaw) {
  // error = 0.3 / t^0.8 at t = 1, 2, 4, ..., 64.
  std::vector<rg::CostError> f;
  for (double t = 1; t <= 64; t *= 2) f.push_back({t, 0.3 * std::pow(t, -0.8)});
  for (double t : {1.5, 3.0, 10.0, 33.0}) {
    const rg::Reach r = rg::time_to_error(f, 0.3 * std::pow(t, -0.8));
    ASSERT_TRUE(r.reached);
    EXPECT_FALSE(r.at_first);
    EXPECT_NEAR(r.seconds, t, 1e-9 * t);
  }
  const rg::Reach first = rg::time_to_error(f, 1.0);
  EXPECT_TRUE(first.reached && first.at_first);
  EXPECT_EQ(first.seconds, 1.0);
  EXPECT_FALSE(rg::time_to_error(f, 1e-4).reached);
}

}  // namespace
