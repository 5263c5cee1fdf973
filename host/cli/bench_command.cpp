// `rastergi bench`: per-stage timings and the overlap profile, the speed-against-error
// sweep (--sweep), the scaling exponents (--scaling) and the thread partitions
// (--partitions); the harness itself is in bench/harness/.
#include <unistd.h>

#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "bench/harness/bench.h"
#include "bench/harness/partitions.h"
#include "bench/harness/scaling.h"
#include "bench/harness/sweep.h"
#include "host/base/error.h"
#include "host/base/output.h"
#include "host/base/trace.h"
#include "host/cli/command.h"
#include "host/cli/render_flags.h"

namespace rg::cli {
namespace {

struct BenchArgs {
  std::string scene, out;
  RenderOptions options;
  BenchSettings bench;
  bool no_serial = false;
  std::string csv, json, trace;
  bool sweep = false, partitions = false, scaling = false;
  SweepSettings sweep_settings;
  bool list_tasks = false;
  int task = -1;
  std::vector<std::string> collect;
};

const std::vector<double> kSweepLevels = {0.01, 0.005, 0.0026, 0.001};

// The host and the devices: sweep times compare only within one of these.
std::string machine_name(const ClContext& cl, const vk::Context& vk) {
  char host[256] = "unknown host";
  gethostname(host, sizeof host - 1);
  return std::string(host) + " (" + cl.info().device_name + "; " + vk.device_name() + ")";
}

std::string shell_quoted(const std::string& s) {
  if (!s.empty() && s.find_first_of(" \t'\"\\$`*?;&|<>()[]{}#~!") == std::string::npos) return s;
  std::string q = "'";
  for (char ch : s) q += ch == '\'' ? std::string("'\\''") : std::string(1, ch);
  return q + "'";
}

void write_sweep_outputs(const SweepResult& r, const std::string& out) {
  write_text(out + "/sweep.csv", sweep_csv(r));
  write_text(out + "/sweep.svg", sweep_svg(r, kSweepLevels));
  std::printf("%s: time to reach each total relMSE (Pareto fronts, log-log interpolation)\n%s",
              r.scene.c_str(), sweep_table(r, kSweepLevels).c_str());
  std::printf("wrote %s/{sweep.csv,sweep.svg}\n", out.c_str());
}

// One command per task, each self-contained: run them anywhere, then --collect.
int list_sweep_tasks(const BenchArgs& a) {
  if (a.scene.empty())
    throw Error("--list-tasks: name the scene (the sweep needs its stored reference)");
  const std::size_t n = sweep_task_count(a.sweep_settings, a.options);
  std::string common = "rastergi bench " + shell_quoted(a.scene) + " --sweep --grid " +
                       a.sweep_settings.grid + " --pt-max-spp " +
                       std::to_string(a.sweep_settings.pt_max_spp);
  if (!a.sweep_settings.peer.empty()) common += " --peer " + a.sweep_settings.peer;
  if (!a.sweep_settings.blender.empty())
    common += " --blender " + shell_quoted(a.sweep_settings.blender);
  for (const std::string& f : render_args(a.options)) common += " " + shell_quoted(f);
  for (std::size_t i = 0; i < n; ++i)
    std::printf("%s --task %zu -o %s\n", common.c_str(), i,
                shell_quoted(a.out + "/task-" + std::to_string(i)).c_str());
  return 0;
}

int run_sweep_mode(BenchArgs& a, const Common& c, vk::Context& vk, const ClContext& cl,
                   const Scene& scene) {
  a.sweep_settings.out = a.out;
  a.sweep_settings.progress = !c.quiet;
  a.sweep_settings.stop_below = 0.5 * kSweepLevels.back();
  a.sweep_settings.machine = machine_name(cl, vk);
  if (a.task >= 0) {
    const SweepResult r = run_sweep_task(vk, cl, scene, a.options, a.sweep_settings,
                                         static_cast<std::size_t>(a.task));
    write_text(a.out + "/sweep-task.json", sweep_task_json(r, static_cast<std::size_t>(a.task)));
    std::printf("%s: sweep task %d, %zu point(s) on %s\nwrote %s/{sweep-task.json,images/}\n",
                scene.name.c_str(), a.task, r.points.size(), a.sweep_settings.machine.c_str(),
                a.out.c_str());
    return 0;
  }
  write_sweep_outputs(run_sweep(vk, cl, scene, a.options, a.sweep_settings), a.out);
  return 0;
}

int run_scaling_mode(const BenchArgs& a, const Common& c, vk::Context& vk, const ClContext& cl) {
  ScalingSettings st;
  st.progress = !c.quiet;
  const std::vector<ScalingSeries> r = run_scaling(vk, cl, a.options, st);
  write_text(a.out + "/scaling.csv", scaling_csv(r));
  std::printf("%s", scaling_table(r).c_str());
  for (const ScalingPoint& p : r.front().points)
    std::printf("%.0f triangles: wall %.2f s, peak resident memory so far %.0f MiB\n", p.size,
                p.wall, p.peak_rss_mib);
  std::printf("wrote %s/scaling.csv\n", a.out.c_str());
  return 0;
}

int run_bench_command(BenchArgs& a, const Common& c) {
  const bool task_mode = a.list_tasks || a.task >= 0 || !a.collect.empty();
  if (task_mode && !a.sweep) throw Error("--list-tasks, --task and --collect go with --sweep");
  if ((!a.sweep_settings.peer.empty() || !a.sweep_settings.blender.empty()) && !a.sweep)
    throw Error("--peer and --blender go with --sweep");
  if (!a.sweep_settings.blender.empty() && a.sweep_settings.peer.empty())
    throw Error("--blender goes with --peer cycles");
  if (a.list_tasks) return list_sweep_tasks(a);
  check_output_dir(a.out);
  if (!a.collect.empty()) {
    write_sweep_outputs(collect_sweep_tasks(a.collect, a.out), a.out);
    return 0;
  }
  if (a.partitions) {
    PartitionSettings ps;
    if (!a.scene.empty()) ps.child_args.push_back(a.scene);
    for (const std::string& f : render_args(a.options)) ps.child_args.push_back(f);
    if (!c.cl_device.empty())
      ps.child_args.insert(ps.child_args.end(), {"--cl-device", c.cl_device});
    if (!c.vk_device.empty())
      ps.child_args.insert(ps.child_args.end(), {"--vk-device", c.vk_device});
    ps.reps = a.bench.reps;
    ps.out = a.out;
    run_partitions(ps);
    return 0;
  }
  const Scene scene = load(a.scene, c);
  const ClContext cl({c.cl_device});
  vk::Context vk({c.vk_device, false});
  announce(scene, cl, vk);
  if (a.sweep) return run_sweep_mode(a, c, vk, cl, scene);
  if (a.scaling) return run_scaling_mode(a, c, vk, cl);
  a.bench.serial_too = !a.no_serial;
  a.bench.progress = !c.quiet;
  const BenchReport r = run_bench(vk, cl, scene, a.options, a.bench);
  print_bench(stdout, r);
  const std::string csv = a.csv.empty() ? a.out + "/bench.csv" : a.csv;
  const std::string json = a.json.empty() ? a.out + "/bench.json" : a.json;
  const std::string trace = a.trace.empty() ? a.out + "/trace.json" : a.trace;
  write_text(csv, bench_csv(r));
  nlohmann::json j = bench_json(r);
  j["settings"] = render_args(a.options);
  write_text(json, j.dump(2) + "\n");
  write_text(trace, trace::chrome_json(r.trace));
  std::printf("wrote %s, %s and %s (load it in ui.perfetto.dev or chrome://tracing)\n", csv.c_str(),
              json.c_str(), trace.c_str());
  return 0;
}

}  // namespace

Command add_bench_command(CLI::App& app, const Common& common) {
  auto a = std::make_shared<BenchArgs>();
  CLI::App* cmd = app.add_subcommand(
      "bench",
      "Time a render per stage, profile the CPU/GPU overlap, or sweep speed against error");
  add_scene_and_output(*cmd, a->scene, a->out, "bench-out");
  add_render_flags(*cmd, a->options);
  cmd->add_option("--reps", a->bench.reps, "Timed repetitions after the warm-up")
      ->default_val(a->bench.reps)
      ->check(CLI::Range(1u, 1000u));
  cmd->add_flag("--no-serial", a->no_serial, "Do not also time the render with --serial");
  cmd->add_option("--csv", a->csv, "Per-stage CSV (default: OUTPUT/bench.csv)");
  cmd->add_option("--json", a->json, "Per-stage JSON (default: OUTPUT/bench.json)");
  cmd->add_option("--trace", a->trace,
                  "Chrome trace of the last repetition (default: OUTPUT/trace.json)");
  cmd->add_flag("--sweep", a->sweep,
                "Speed against error: a grid of settings and the path tracer, scored against "
                "the scene's stored reference");
  cmd->add_option("--grid", a->sweep_settings.grid,
                  "Sweep grid: full, ladder (every budget doubled together from the defaults, "
                  "three steps: convergence) or quick")
      ->default_val(a->sweep_settings.grid)
      ->check(CLI::IsMember({"full", "ladder", "quick"}));
  cmd->add_option("--pt-max-spp", a->sweep_settings.pt_max_spp,
                  "The sweep's path tracer: its last snapshot, in spp")
      ->default_val(a->sweep_settings.pt_max_spp)
      ->check(CLI::Range(16u, 1u << 20));
  cmd->add_option("--peer", a->sweep_settings.peer,
                  "With --sweep: also render the scene in this peer at the path tracer's spp "
                  "ladder and time it against ours: cycles (Blender Cycles, CPU, our thread "
                  "count, unbiased path tracing; skipped, with a note, without blender)")
      ->check(CLI::IsMember({"cycles"}));
  cmd->add_option("--blender", a->sweep_settings.blender,
                  "With --peer cycles: the blender executable (default: blender on PATH)");
  cmd->add_flag("--list-tasks", a->list_tasks,
                "With --sweep: print the sweep's points as self-contained commands (--task N), "
                "to run on any machines; then --collect their folders");
  cmd->add_option("--task", a->task,
                  "With --sweep: run one point of the sweep (a --list-tasks line) into the "
                  "output folder")
      ->check(CLI::Range(0, 1000));
  cmd->add_option("--collect", a->collect,
                  "With --sweep: build sweep.csv, the plot and the table from these task "
                  "folders (times are compared only within one machine)");
  cmd->add_flag("--scaling", a->scaling,
                "How each stage grows with triangles (a generated room to 1M), resolution, "
                "photons, S and D");
  cmd->add_flag("--partitions", a->partitions,
                "Time each split of the cores between lavapipe and PoCL (child processes)");
  return {cmd, [a, &common] { return run_bench_command(*a, common); }};
}

}  // namespace rg::cli
