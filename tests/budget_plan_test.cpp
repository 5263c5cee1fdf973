// Budgets from a target (host/render/budget_plan.h) against brute force: over a fine grid
// of every knob's scales, no point meeting the target costs less than the plan, and no
// point within the time has a smaller predicted error; and the cases where the floor, the
// ranges or the time leave no answer.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "host/render/budget_plan.h"

namespace rg {
namespace {

// Three knobs as the Cornell box's pilot measured them (light samples, directions, AA:
// share of the estimate, seconds, exponent), with ranges as the render gives them.
std::vector<BudgetKnob> box_knobs() {
  return {{2.6e-4, 0.11, 1.5, 1.0, 1024.0},
          {1.4e-3, 0.62, 1.5, 0.25, 64.0},
          {1.2e-4, 0.31, 1.0, 0.5, 8.0}};
}

double error_at(const std::vector<BudgetKnob>& k, double floor, const std::vector<double>& s) {
  double e = floor;
  for (std::size_t i = 0; i < k.size(); ++i) e += k[i].error * std::pow(s[i], -k[i].exponent);
  return e;
}

double seconds_at(const std::vector<BudgetKnob>& k, double fixed, const std::vector<double>& s) {
  double t = fixed;
  for (std::size_t i = 0; i < k.size(); ++i) t += k[i].seconds * s[i];
  return t;
}

// Calls f with every point of a grid of 2^(1/16) steps over each knob's range.
template <typename F>
void for_grid(const std::vector<BudgetKnob>& k, F f) {
  std::vector<std::vector<double>> axes;
  for (const BudgetKnob& b : k) {
    std::vector<double> a;
    for (double s = b.min_scale; s <= b.max_scale * 1.0001; s *= std::pow(2.0, 1.0 / 16.0))
      a.push_back(s);
    axes.push_back(a);
  }
  std::vector<double> s(3);
  for (double a : axes[0])
    for (double b : axes[1])
      for (double c : axes[2]) {
        s = {a, b, c};
        f(s);
      }
}

TEST(BudgetPlan, ForAnErrorNoGridPointMeetingItCostsLess) {
  const std::vector<BudgetKnob> k = box_knobs();
  for (const double target : {1e-3, 3e-4, 1e-4}) {
    const BudgetPlan p = plan_for_error(k, 1e-5, 0.2, target);
    ASSERT_TRUE(p.met) << target;
    EXPECT_NEAR(p.error, target, 1e-6 * target);
    EXPECT_NEAR(p.error, error_at(k, 1e-5, p.scales), 1e-12);
    EXPECT_NEAR(p.seconds, seconds_at(k, 0.2, p.scales), 1e-12);
    double cheapest = 1e300;
    for_grid(k, [&](const std::vector<double>& s) {
      if (error_at(k, 1e-5, s) <= target) cheapest = std::min(cheapest, seconds_at(k, 0.2, s));
    });
    EXPECT_LE(p.seconds, cheapest * 1.0001) << target;
    // The grid is fine enough to come close: the plan is not cheap by missing the target.
    EXPECT_LE(cheapest, p.seconds * 1.08) << target;
  }
}

TEST(BudgetPlan, ForATimeNoGridPointWithinItErrsLess) {
  const std::vector<BudgetKnob> k = box_knobs();
  for (const double seconds : {1.5, 4.0, 20.0}) {
    const BudgetPlan p = plan_for_time(k, 1e-5, 0.2, seconds);
    ASSERT_TRUE(p.met) << seconds;
    EXPECT_LE(p.seconds, seconds * (1.0 + 1e-9));
    EXPECT_GE(p.seconds, seconds * 0.999);  // it spends the time it has
    double least = 1e300;
    for_grid(k, [&](const std::vector<double>& s) {
      if (seconds_at(k, 0.2, s) <= seconds) least = std::min(least, error_at(k, 1e-5, s));
    });
    EXPECT_LE(p.error, least * 1.0001) << seconds;
    EXPECT_LE(least, p.error * 1.08) << seconds;
  }
}

TEST(BudgetPlan, ABudgetAlreadyBelowTheTargetIsCutToTheLeastThatMeetsIt) {
  const std::vector<BudgetKnob> k = box_knobs();
  const BudgetPlan p = plan_for_error(k, 0.0, 0.0, 5e-3);  // the knobs give 1.8e-3 at 1
  ASSERT_TRUE(p.met);
  EXPECT_LT(p.seconds, seconds_at(k, 0.0, {1.0, 1.0, 1.0}));
  EXPECT_NEAR(p.error, 5e-3, 5e-9);
}

TEST(BudgetPlan, AFloorAboveTheTargetIsNotMetAndSpendsToAQuarterOfIt) {
  const std::vector<BudgetKnob> k = box_knobs();
  const BudgetPlan p = plan_for_error(k, 4e-4, 0.2, 3e-4);
  EXPECT_FALSE(p.met);
  EXPECT_NEAR(p.error, 1.25 * 4e-4, 1e-9);
}

TEST(BudgetPlan, RangesThatBindLeaveTheTargetUnmetAtTheirTops) {
  std::vector<BudgetKnob> k = box_knobs();
  for (BudgetKnob& b : k) b.max_scale = 2.0;
  const BudgetPlan p = plan_for_error(k, 0.0, 0.0, 1e-4);
  EXPECT_FALSE(p.met);
  for (double s : p.scales) EXPECT_DOUBLE_EQ(s, 2.0);
}

TEST(BudgetPlan, ATimeBelowTheLeastScalesIsNotMet) {
  const std::vector<BudgetKnob> k = box_knobs();
  const BudgetPlan p = plan_for_time(k, 0.0, 0.2, 0.3);
  EXPECT_FALSE(p.met);
  for (std::size_t i = 0; i < k.size(); ++i) EXPECT_DOUBLE_EQ(p.scales[i], k[i].min_scale);
}

TEST(BudgetPlan, AKnobWithNoErrorStaysAtItsLeast) {
  std::vector<BudgetKnob> k = box_knobs();
  k[0].error = 0.0;
  const BudgetPlan p = plan_for_error(k, 0.0, 0.0, 3e-4);
  ASSERT_TRUE(p.met);
  EXPECT_DOUBLE_EQ(p.scales[0], k[0].min_scale);
}

}  // namespace
}  // namespace rg
