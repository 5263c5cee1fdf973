// The repetitions, summaries and outputs of bench.h.
#include "bench/harness/bench.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

#include "host/base/error.h"

namespace rg {
namespace {

struct RunTimes {
  std::vector<StageTime> stages;
  double wall = 0.0, sum = 0.0, both = 0.0, caustics_under = 0.0;
};

RunTimes time_one(vk::Context& vk, const ClContext& cl, const Scene& scene, const RenderOptions& o,
                  std::vector<trace::Slice>* keep) {
  trace::enable(true);
  RenderResult r;
  try {
    r = render(vk, cl, scene, o);
  } catch (...) {
    trace::enable(false);
    throw;
  }
  std::vector<trace::Slice> slices = trace::slices();
  trace::enable(false);
  RunTimes t;
  t.stages = r.stages;
  t.wall = r.seconds;
  for (const StageTime& s : r.stages) t.sum += s.host_seconds;
  t.both = trace::overlap(slices, trace::Kind::opencl, trace::Kind::vulkan).both_seconds;
  // The caustics stage's host slice (its thread's track) under any Vulkan work.
  std::vector<trace::Slice> caustics;
  for (const trace::Slice& s : slices)
    if ((s.kind == trace::Kind::host && s.name == "caustics") || s.kind == trace::Kind::vulkan)
      caustics.push_back(s);
  t.caustics_under = trace::overlap(caustics, trace::Kind::host, trace::Kind::vulkan).both_seconds;
  if (keep) *keep = std::move(slices);
  return t;
}

OverlapSummary summarize_runs(const std::vector<RunTimes>& runs) {
  OverlapSummary s;
  std::vector<double> wall, sum, both, under;
  std::vector<std::string> order;
  std::map<std::string, std::pair<std::vector<double>, std::vector<double>>> per;
  for (const RunTimes& r : runs) {
    wall.push_back(r.wall);
    sum.push_back(r.sum);
    both.push_back(r.both);
    under.push_back(r.caustics_under);
    for (const StageTime& st : r.stages) {
      auto [it, fresh] = per.try_emplace(st.name);
      if (fresh) order.push_back(st.name);
      it->second.first.push_back(st.host_seconds);
      it->second.second.push_back(st.device_seconds);
    }
  }
  s.wall = summarize(wall);
  s.sum_of_stages = summarize(sum);
  s.both = summarize(both);
  s.caustics_under = summarize(under);
  for (const std::string& name : order)
    s.stages.push_back({name, summarize(per[name].first), summarize(per[name].second)});
  return s;
}

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

nlohmann::json summary_json(const Summary& s) {
  return {{"median", s.median}, {"min", s.min}, {"max", s.max}};
}

nlohmann::json overlap_json(const OverlapSummary& o) {
  nlohmann::json j;
  j["wall_seconds"] = summary_json(o.wall);
  j["sum_of_stages_seconds"] = summary_json(o.sum_of_stages);
  j["opencl_and_vulkan_at_once_seconds"] = summary_json(o.both);
  j["caustics_under_vulkan_seconds"] = summary_json(o.caustics_under);
  j["wall_over_sum_of_stages"] = o.wall.median / std::max(o.sum_of_stages.median, 1e-12);
  j["share_of_wall_at_once"] = o.both.median / std::max(o.wall.median, 1e-12);
  j["stages"] = nlohmann::json::array();
  for (const StageSummary& st : o.stages)
    j["stages"].push_back({{"name", st.name},
                           {"host_seconds", summary_json(st.host)},
                           {"device_seconds", summary_json(st.device)}});
  return j;
}

void print_overlap(std::FILE* out, const char* mode, const OverlapSummary& o) {
  std::fprintf(out, "%s\n%-34s %25s %25s\n", mode, "stage", "host s: median (min-max)",
               "device s: median (min-max)");
  auto cell = [](const Summary& s) {
    char buf[64];
    if (s.median < 0.0)
      std::snprintf(buf, sizeof buf, "-");
    else
      std::snprintf(buf, sizeof buf, "%.3f (%.3f-%.3f)", s.median, s.min, s.max);
    return std::string(buf);
  };
  for (const StageSummary& st : o.stages)
    std::fprintf(out, "  %-32s %25s %25s\n", st.name.c_str(), cell(st.host).c_str(),
                 cell(st.device).c_str());
  std::fprintf(out, "  %-32s %25s\n", "wall", cell(o.wall).c_str());
  std::fprintf(out,
               "  sum of stages %.3f s, wall / sum %.3f; OpenCL and Vulkan at once %.3f s (%.1f%% "
               "of wall); caustics under Vulkan work %.3f s\n",
               o.sum_of_stages.median, o.wall.median / std::max(o.sum_of_stages.median, 1e-12),
               o.both.median, 100.0 * o.both.median / std::max(o.wall.median, 1e-12),
               o.caustics_under.median);
}

}  // namespace

Summary summarize(std::vector<double> v) {
  if (v.empty()) return {};
  for (double x : v)
    if (x < 0.0 || !std::isfinite(x)) return {-1.0, -1.0, -1.0};
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  const double median = n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
  return {median, v.front(), v.back()};
}

BenchReport run_bench(vk::Context& vk, const ClContext& cl, const Scene& scene,
                      const RenderOptions& options, const BenchSettings& settings) {
  if (settings.reps < 1) throw Error("--reps must be at least 1");
  BenchReport report;
  report.scene = scene.name;
  report.reps = settings.reps;
  RenderOptions o = options;
  o.progress = false;
  auto say = [&](const std::string& what) {
    if (settings.progress) std::fprintf(stderr, "rastergi bench: %s\n", what.c_str());
  };
  // The warm-up pays the one-time costs (program builds, PoCL's kernel cache, lavapipe's
  // shader compiles) that no later render has.
  say("warm-up render");
  o.serial = false;
  time_one(vk, cl, scene, o, nullptr);
  std::vector<RunTimes> par, ser;
  for (unsigned i = 0; i < settings.reps; ++i) {
    say("repetition " + std::to_string(i + 1) + "/" + std::to_string(settings.reps));
    o.serial = false;
    par.push_back(time_one(vk, cl, scene, o, &report.trace));
    if (settings.serial_too) {
      o.serial = true;
      ser.push_back(time_one(vk, cl, scene, o, nullptr));
    }
  }
  report.parallel = summarize_runs(par);
  if (settings.serial_too) {
    report.serial = summarize_runs(ser);
    report.has_serial = true;
  }
  return report;
}

std::string bench_csv(const BenchReport& r) {
  std::ostringstream s;
  s << "scene,mode,stage,reps,host_median_s,host_min_s,host_max_s,device_median_s,device_min_s,"
       "device_max_s\n";
  auto rows = [&](const char* mode, const OverlapSummary& o) {
    for (const StageSummary& st : o.stages)
      s << r.scene << ',' << mode << ",\"" << st.name << "\"," << r.reps << ','
        << num(st.host.median) << ',' << num(st.host.min) << ',' << num(st.host.max) << ','
        << num(st.device.median) << ',' << num(st.device.min) << ',' << num(st.device.max) << '\n';
    s << r.scene << ',' << mode << ",wall," << r.reps << ',' << num(o.wall.median) << ','
      << num(o.wall.min) << ',' << num(o.wall.max) << ",,,\n";
  };
  rows("parallel", r.parallel);
  if (r.has_serial) rows("serial", r.serial);
  return s.str();
}

nlohmann::json bench_json(const BenchReport& r) {
  nlohmann::json j;
  j["scene"] = r.scene;
  j["reps"] = r.reps;
  j["parallel"] = overlap_json(r.parallel);
  if (r.has_serial) {
    j["serial"] = overlap_json(r.serial);
    j["serial_over_parallel_wall"] = r.serial.wall.median / std::max(r.parallel.wall.median, 1e-12);
  }
  return j;
}

void print_bench(std::FILE* out, const BenchReport& r) {
  std::fprintf(out, "%s: %u repetitions after a warm-up\n", r.scene.c_str(), r.reps);
  print_overlap(out, "caustics beside the Vulkan passes (default)", r.parallel);
  if (r.has_serial) {
    print_overlap(out, "--serial (caustics after the Vulkan passes)", r.serial);
    std::fprintf(out, "gain of running at once: serial wall / parallel wall = %.3f\n",
                 r.serial.wall.median / std::max(r.parallel.wall.median, 1e-12));
  }
}

}  // namespace rg
