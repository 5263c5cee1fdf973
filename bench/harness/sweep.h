// `rastergi bench --sweep`: speed against error. A grid of rastergi's quality settings,
// one run of the reference path tracer snapshotted at a ladder of spp, and with
// `--peer cycles` Blender Cycles at the same ladder, each timed and scored against the
// scene's stored reference (total and per term; Cycles' total only).
#pragma once

#include <array>
#include <functional>
#include <string>
#include <vector>

#include "bench/harness/pareto.h"
#include "host/base/metrics.h"
#include "host/opencl/cl_context.h"
#include "host/render/render.h"
#include "host/scene/scene.h"
#include "vk/context.h"

namespace rg {

struct SweepConfig {
  std::string label;  // names the knob that differs from the defaults, e.g. "S=256"
  RenderOptions options;
};

// "full": a ladder where every knob scales together (each step about twice the cost)
// and one knob at a time around the defaults; "ladder": the defaults and three steps of
// every budget (photons, S, D, R, AA samples) doubled together; "quick": three cheap
// settings (tests).
// The steps scale the base's photon counts, so `base` must give them (planned_base).
std::vector<SweepConfig> sweep_grid(const std::string& grid, const RenderOptions& base);

// `base` with the photon counts it leaves to the scene planned as a render plans them
// (photon_budget.h), so that the sweep's "defaults" step is the default render.
RenderOptions planned_base(const ClContext& cl, const Scene& scene, RenderOptions base);

struct SweepPoint {
  std::string method;  // "rastergi", "path tracer" or "cycles"
  std::string label;
  double seconds = 0.0;  // the render's wall time (warm: after a warm-up render)
  ErrorStats total;
  std::array<ErrorStats, 4> terms;  // emitted, direct, caustic, indirect (NaN: not measured)
  std::string image;                // the total.exr written for it, relative to the output
  std::string machine;              // where it ran: times compare only within one machine
};

struct SweepSettings {
  std::string grid = "full";
  unsigned pt_max_spp = 4096;  // the path tracer's last snapshot
  unsigned pt_min_spp = 16;
  unsigned pt_seed = 7919;  // not the reference's seed: its noise must be independent
  double stop_below = 0.0;  // the path tracer stops once total relMSE is below this
  std::string out;          // folder for the images, the CSV and the plot
  bool progress = false;
  std::string machine;  // this machine's name and devices, for each point
  std::string peer;     // "cycles": Blender Cycles at the path tracer's spp ladder too
  std::string blender;  // its executable ("": blender on PATH)
};

struct SweepResult {
  std::string scene;
  std::vector<SweepPoint> points;
  double reference_noise = 0.0;  // the stored reference's own relMSE (its reference.json)
};

// The folder with the scene's stored reference: reference/ beside its scene.json.
std::string reference_dir(const Scene& scene);

SweepResult run_sweep(vk::Context& vk, const ClContext& cl, const Scene& scene,
                      const RenderOptions& base, const SweepSettings& settings);

// The sweep as independent tasks, for other machines (`bench --sweep --list-tasks`, then
// `--task N` each, then `--collect`): one task per rastergi setting of the grid (each
// after its own warm-up render), one for the path tracer's ladder and, with a peer, a
// last one for Cycles' (which needs blender where it runs). A task's
// points are the in-process sweep's: the same errors, their own times.
std::size_t sweep_task_count(const SweepSettings& settings, const RenderOptions& base);
SweepResult run_sweep_task(vk::Context& vk, const ClContext& cl, const Scene& scene,
                           const RenderOptions& base, const SweepSettings& settings,
                           std::size_t task);
// A task's result as the JSON `--task` writes (sweep-task.json), and the tasks' folders
// read back as one sweep, their images' paths relative to `out`. Throws rg::Error
// naming the folder for a missing or malformed task, or one of another scene.
std::string sweep_task_json(const SweepResult& r, std::size_t task);
SweepResult collect_sweep_tasks(const std::vector<std::string>& dirs, const std::string& out);

std::string sweep_csv(const SweepResult& r);
// Error against time, log-log: every rastergi setting, rastergi's Pareto front, the
// path tracer and Cycles.
std::string sweep_svg(const SweepResult& r, const std::vector<double>& levels);
// Per error level: the time each method needs (log-log interpolation on its front) and
// each other method's ratio to rastergi's; for points from several machines, one such table per
// machine that ran both methods (a ratio of times from two machines would mean nothing).
std::string sweep_table(const SweepResult& r, const std::vector<double>& levels);

}  // namespace rg
