// Pareto front and log-log interpolation of pareto.h.
#include "bench/harness/pareto.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace rg {

std::vector<std::size_t> pareto_front(const std::vector<CostError>& p) {
  std::vector<std::size_t> order(p.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  // By time, then error, then index: a sweep keeps each point that beats every faster one.
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    if (p[a].seconds != p[b].seconds) return p[a].seconds < p[b].seconds;
    return p[a].error < p[b].error;
  });
  std::vector<std::size_t> front;
  for (std::size_t i : order)
    if (front.empty() || p[i].error < p[front.back()].error) front.push_back(i);
  return front;
}

Reach time_to_error(const std::vector<CostError>& f, double error) {
  Reach r;
  for (std::size_t i = 0; i < f.size(); ++i) {
    if (f[i].error > error) continue;
    r.reached = true;
    if (i == 0) {
      r.at_first = true;
      r.seconds = f[0].seconds;
      return r;
    }
    const CostError& a = f[i - 1];
    const CostError& b = f[i];
    const double u =
        (std::log(error) - std::log(a.error)) / (std::log(b.error) - std::log(a.error));
    r.seconds = std::exp(std::log(a.seconds) + u * (std::log(b.seconds) - std::log(a.seconds)));
    return r;
  }
  return r;
}

}  // namespace rg
