// `rastergi bench`: a warm-up render and N timed repetitions of the same render, per
// stage the median, min and max of host and device time, and the CPU/GPU overlap read
// off the trace of each repetition; the same with --serial for the gain.
#pragma once

#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "host/base/trace.h"
#include "host/render/render.h"

namespace rg {

// Median, min and max of a sample; a device time below 0 (no timer on that queue)
// anywhere makes the whole summary -1.
struct Summary {
  double median = 0.0, min = 0.0, max = 0.0;
};
Summary summarize(std::vector<double> values);

struct StageSummary {
  std::string name;
  Summary host, device;
};

struct OverlapSummary {
  Summary wall;            // the render's wall time
  Summary sum_of_stages;   // host seconds of all stages added up
  Summary both;            // seconds in which OpenCL kernels and Vulkan work ran at once
  Summary caustics_under;  // seconds of the caustics stage under Vulkan work
  std::vector<StageSummary> stages;
};

struct BenchReport {
  std::string scene;
  unsigned reps = 0;
  OverlapSummary parallel, serial;  // serial: --serial; empty (reps 0) when not run
  bool has_serial = false;
  std::vector<trace::Slice> trace;  // of the last parallel repetition
};

struct BenchSettings {
  unsigned reps = 5;
  bool serial_too = true;  // also time --serial
  bool progress = false;
};

BenchReport run_bench(vk::Context& vk, const ClContext& cl, const Scene& scene,
                      const RenderOptions& options, const BenchSettings& settings);

// One row per stage and mode (parallel, serial), then the wall time.
std::string bench_csv(const BenchReport& r);
nlohmann::json bench_json(const BenchReport& r);
void print_bench(std::FILE* out, const BenchReport& r);

}  // namespace rg
