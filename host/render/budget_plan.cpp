// Budgets from a target by Lagrange's condition (host/render/budget_plan.h).
#include "host/render/budget_plan.h"

#include <algorithm>
#include <cmath>

#include "host/base/error.h"

namespace rg {
namespace {

void check(std::span<const BudgetKnob> knobs) {
  for (const BudgetKnob& k : knobs)
    if (!(k.error >= 0.0) || !(k.seconds >= 0.0) || !(k.exponent > 0.0) || !(k.min_scale > 0.0) ||
        !(k.max_scale >= k.min_scale))
      throw Error("internal error: a budget knob with a negative error, cost or range");
}

// The plan at multiplier log_lambda (log, so that bisection spans many decades).
BudgetPlan at(std::span<const BudgetKnob> knobs, double floor, double fixed, double log_lambda) {
  BudgetPlan p;
  p.error = floor;
  p.seconds = fixed;
  for (const BudgetKnob& k : knobs) {
    double s = k.min_scale;
    if (k.error > 0.0) {
      // A free knob goes to the top of its range.
      const double c = std::max(k.seconds, 1e-12);
      s = std::exp((log_lambda + std::log(k.exponent * k.error / c)) / (k.exponent + 1.0));
      s = std::clamp(s, k.min_scale, k.max_scale);
    }
    p.scales.push_back(s);
    p.error += k.error * std::pow(s, -k.exponent);
    p.seconds += k.seconds * s;
  }
  return p;
}

// The plan at the smallest lambda for which `done` holds (done must turn true as lambda
// grows, once and for all); the plan at the top of the range where it never does.
template <typename Done>
BudgetPlan bisect(std::span<const BudgetKnob> knobs, double floor, double fixed, Done done) {
  double lo = -200.0, hi = 200.0;  // e^200: every knob clamped at either end
  if (done(at(knobs, floor, fixed, lo))) return at(knobs, floor, fixed, lo);
  if (!done(at(knobs, floor, fixed, hi))) return at(knobs, floor, fixed, hi);
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (done(at(knobs, floor, fixed, mid)) ? hi : lo) = mid;
  }
  return at(knobs, floor, fixed, hi);
}

}  // namespace

BudgetPlan plan_for_error(std::span<const BudgetKnob> knobs, double floor, double fixed_seconds,
                          double target) {
  check(knobs);
  if (!(target > 0.0)) throw Error("the target error must be positive");
  // Below the floor no scales reach the target: spend until the knobs' part is a quarter
  // of the floor, past which the time grows much faster than the error falls.
  const double goal = target > floor ? target : 1.25 * floor;
  BudgetPlan p = bisect(knobs, floor, fixed_seconds,
                        [&](const BudgetPlan& q) { return q.error <= goal * (1.0 + 1e-9); });
  p.met = target > floor && p.error <= target * (1.0 + 1e-6);
  return p;
}

BudgetPlan plan_for_time(std::span<const BudgetKnob> knobs, double floor, double fixed_seconds,
                         double seconds) {
  check(knobs);
  const auto fits = [&](double log_lambda) {
    return at(knobs, floor, fixed_seconds, log_lambda).seconds <= seconds;
  };
  double lo = -200.0, hi = 200.0;  // the cost grows with lambda: the largest that fits
  if (!fits(lo)) return at(knobs, floor, fixed_seconds, lo);  // met false
  if (!fits(hi)) {
    for (int i = 0; i < 200; ++i) {
      const double mid = 0.5 * (lo + hi);
      (fits(mid) ? lo : hi) = mid;
    }
  } else {
    lo = hi;
  }
  BudgetPlan p = at(knobs, floor, fixed_seconds, lo);
  p.met = true;
  return p;
}

}  // namespace rg
