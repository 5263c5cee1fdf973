// Budgets from a target (`render --target-error`, `--time-limit`): how far to scale each
// of a render's budgets, given what one render measured. Each knob (light samples,
// directions, ...) carries a share e of the estimated relMSE that falls as its scale s to
// the -p (render_error.h: p = 1.5 for the stratified sets, 1 for the photons) and costs
// c s seconds; the rest of the estimate (the floor) and of the time (fixed) stay.
//
// Both problems have the same answer family: at the optimum every knob's error saved per
// second spent is the same (Lagrange's condition), which gives s_k = (lambda p_k e_k /
// c_k)^(1 / (p_k + 1)), clamped to the knob's range; lambda is found by bisection, as the
// predicted error falls and the time grows with it.
#pragma once

#include <span>
#include <vector>

namespace rg {

struct BudgetKnob {
  double error = 0.0;    // its share of the estimated relMSE at scale 1
  double seconds = 0.0;  // what it costs at scale 1
  double exponent = 1.5;
  double min_scale = 1.0, max_scale = 1.0;
};

struct BudgetPlan {
  std::vector<double> scales;         // per knob
  double error = 0.0, seconds = 0.0;  // predicted
  bool met = false;                   // the target is reached within the knobs' ranges
};

// The cheapest scales whose predicted error is at most `target`. Where the floor leaves
// no room (or the ranges bind), met is false and the knobs go as far as is worth it:
// their error to a quarter of the floor, or to the top of their ranges.
BudgetPlan plan_for_error(std::span<const BudgetKnob> knobs, double floor, double fixed_seconds,
                          double target);

// The scales of least predicted error that cost at most `seconds`, fixed included; met is
// false where even the knobs' least scales cost more (and those are returned).
BudgetPlan plan_for_time(std::span<const BudgetKnob> knobs, double floor, double fixed_seconds,
                         double seconds);

}  // namespace rg
