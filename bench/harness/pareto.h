// Speed against error: the Pareto front of (time, error) points and the time a front
// needs to reach a given error.
#pragma once

#include <cstddef>
#include <vector>

namespace rg {

struct CostError {
  double seconds = 0.0;
  double error = 0.0;
};

// The points no other point beats on both time and error (at least as fast and as
// accurate, better in one), by ascending time (so descending error). Of exact ties
// the first is kept.
std::vector<std::size_t> pareto_front(const std::vector<CostError>& points);

struct Reach {
  bool reached = false;
  bool at_first = false;  // the cheapest point already had the error: an upper bound
  double seconds = 0.0;
};

// The time `front` (ascending time, descending error) needs to reach `error`: between
// the last point above it and the first at or below it, interpolated linearly in
// log(time) against log(error) (a power law, as Monte Carlo error falls with time).
Reach time_to_error(const std::vector<CostError>& front, double error);

}  // namespace rg
