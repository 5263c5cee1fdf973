// `rastergi bench --partitions`: each split of the cores between lavapipe
// (LP_NUM_THREADS) and PoCL (POCL_MAX_PTHREAD_COUNT), each in a child bench process of
// its own (both libraries read their thread counts once, at start-up), with its wall
// time, its --serial time and the share of the wall both devices were busy at once.
#pragma once

#include <string>
#include <vector>

namespace rg {

struct PartitionSettings {
  // The child's arguments after "bench": the scene (if any), the render flags, the
  // device options.
  std::vector<std::string> child_args;
  unsigned reps = 5;
  std::string out;  // the children's outputs go below it
};

struct PartitionTime {
  unsigned lavapipe_threads = 0, pocl_threads = 0;  // 0: the library's default
  double wall = 0.0, serial_wall = 0.0, share_at_once = 0.0;
};

// Runs every partition, printing a row as each finishes; returns them all.
std::vector<PartitionTime> run_partitions(const PartitionSettings& settings);

}  // namespace rg
