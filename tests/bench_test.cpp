// The bench harness (bench/harness/): the summaries, the plot's refusals, and the
// binary's outputs: a valid Chrome trace with a slice for every stage, a CSV row per
// stage, sweep errors that equal `rastergi compare` on the images the sweep wrote; the
// scaling exponent of a power law.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <set>
#include <sstream>

#include "bench/harness/bench.h"
#include "bench/harness/pareto.h"
#include "bench/harness/scaling.h"
#include "bench/harness/svg_plot.h"
#include "bench/harness/sweep.h"
#include "host/base/error.h"
#include "host/base/trace.h"
#include "host/scene/scene_generator.h"
#include "tests/test_scenes.h"

namespace {

namespace fs = std::filesystem;

std::string run(const std::string& args, int* code) {
  const std::string cmd = std::string(RASTERGI_BIN) + " -q " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  std::array<char, 4096> buf;
  while (std::size_t n = std::fread(buf.data(), 1, buf.size(), p)) out.append(buf.data(), n);
  const int status = pclose(p);
  *code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return out;
}

// Splits one CSV line; quoted fields may hold commas.
std::vector<std::string> fields(const std::string& line) {
  std::vector<std::string> f(1);
  bool quoted = false;
  for (char c : line) {
    if (c == '"')
      quoted = !quoted;
    else if (c == ',' && !quoted)
      f.emplace_back();
    else
      f.back() += c;
  }
  return f;
}

std::vector<std::map<std::string, std::string>> read_csv(const fs::path& path) {
  std::ifstream f(path);
  std::string line;
  std::getline(f, line);
  const std::vector<std::string> head = fields(line);
  std::vector<std::map<std::string, std::string>> rows;
  while (std::getline(f, line)) {
    const std::vector<std::string> v = fields(line);
    EXPECT_EQ(v.size(), head.size()) << line;
    std::map<std::string, std::string> row;
    for (std::size_t i = 0; i < head.size() && i < v.size(); ++i) row[head[i]] = v[i];
    rows.push_back(row);
  }
  return rows;
}

fs::path fresh_dir(const std::string& name) {
  return rg::test::fresh_dir("rastergi_bench_" + name);
}

TEST(Bench, SummaryIsMedianMinMax) {
  const rg::Summary s = rg::summarize({3.0, 1.0, 2.0, 10.0});
  EXPECT_EQ(s.median, 2.5);
  EXPECT_EQ(s.min, 1.0);
  EXPECT_EQ(s.max, 10.0);
  EXPECT_EQ(rg::summarize({1.0, -1.0}).median, -1.0);  // a queue without timestamps
}

TEST(Bench, SvgPlotRefusesNonPositivePoints) {
  rg::PlotSeries s{"s", "red", {{1.0, 0.1}, {2.0, 0.0}}, true, true};
  EXPECT_THROW(rg::loglog_svg({s}, {}), std::exception);
  s.points.pop_back();
  EXPECT_NE(rg::loglog_svg({s}, {}).find("<circle"), std::string::npos);
}

// One small bench of the caustics scene: both devices, the caustics thread, every stage.
TEST(Bench, TraceIsValidAndCsvHasARowPerStage) {
  const fs::path d = fresh_dir("trace");
  int code = 0;
  const std::string out =
      run("bench " + std::string(RASTERGI_SOURCE_DIR) +
              "/scenes/cornell-caustics --reps 2 --width 64 --height 64 --photons 20000 "
              "--caustic-photons 50000 --light-samples 4 --directions 16 --gather-res 64 -o " +
              d.string(),
          &code);
  ASSERT_EQ(code, 0) << out;
  const std::vector<std::string> stages = {"scene upload",
                                           "photon maps",
                                           "irradiance on the model",
                                           "G-buffer",
                                           "selective AA",
                                           "gather points",
                                           "emitted",
                                           "direct light (shadow maps)",
                                           "final gather (lists)",
                                           "caustics",
                                           "composite"};
  const auto rows = read_csv(d / "bench.csv");
  for (const char* mode : {"parallel", "serial"}) {
    std::vector<std::string> got;
    for (const auto& r : rows)
      if (r.at("mode") == mode) {
        got.push_back(r.at("stage"));
        EXPECT_EQ(r.at("reps"), "2");
        const double med = std::stod(r.at("host_median_s")), lo = std::stod(r.at("host_min_s")),
                     hi = std::stod(r.at("host_max_s"));
        EXPECT_LE(lo, med);
        EXPECT_LE(med, hi);
      }
    std::vector<std::string> want = stages;
    want.push_back("wall");
    EXPECT_EQ(got, want) << mode;
  }

  std::ifstream f(d / "trace.json");
  const nlohmann::json j = nlohmann::json::parse(f);  // throws on invalid JSON
  std::map<std::pair<int, int>, std::string> track;
  std::map<int, std::string> process;
  for (const auto& e : j.at("traceEvents"))
    if (e.at("ph") == "M") {
      if (e.at("name") == "thread_name")
        track[{e.at("pid"), e.at("tid")}] = e.at("args").at("name");
      else
        process[e.at("pid")] = e.at("args").at("name");
    }
  std::set<std::string> host_slices;
  std::map<std::string, int> per_process;
  double host_lo = 1e300, host_hi = -1e300;
  std::vector<std::pair<double, double>> device;
  for (const auto& e : j.at("traceEvents")) {
    if (e.at("ph") != "X") continue;
    const std::pair<int, int> key{e.at("pid"), e.at("tid")};
    ASSERT_TRUE(track.count(key)) << "slice on an unnamed track: " << e.dump();
    const double ts = e.at("ts"), dur = e.at("dur");
    EXPECT_GE(dur, 0.0);
    const std::string proc = process.at(key.first);
    ++per_process[proc];
    if (proc == "host threads") {
      host_slices.insert(e.at("name"));
      host_lo = std::min(host_lo, ts);
      host_hi = std::max(host_hi, ts + dur);
    } else {
      device.emplace_back(ts, ts + dur);
    }
  }
  for (const std::string& s : stages) EXPECT_TRUE(host_slices.count(s)) << s;
  EXPECT_GT(per_process["OpenCL queues"], 0);
  EXPECT_GT(per_process["Vulkan queues"], 0);
  std::set<std::string> tracks;
  for (const auto& [k, v] : track) tracks.insert(v);
  EXPECT_TRUE(tracks.count("caustics")) << "the caustics thread has its own track";
  EXPECT_TRUE(tracks.count("OpenCL queue (caustics)"));
  // Device slices sit on the host clock, inside the render's host slices.
  for (const auto& [a, b] : device) {
    EXPECT_GE(a, host_lo - 1.0);
    EXPECT_LE(b, host_hi + 1.0);
  }
  std::ifstream jf(d / "bench.json");
  const nlohmann::json bj = nlohmann::json::parse(jf);
  const double wall = bj.at("parallel").at("wall_seconds").at("median");
  const double both = bj.at("parallel").at("opencl_and_vulkan_at_once_seconds").at("median");
  EXPECT_GT(wall, 0.0);
  EXPECT_GE(both, 0.0);
  EXPECT_LE(both, wall);
}

// The sweep's figures are those `rastergi compare` gives on the images it wrote, Cycles'
// included (it needs blender: .ci/install-deps installs it).
TEST(Bench, SweepErrorsMatchCompare) {
  const fs::path d = fresh_dir("sweep");
  const std::string scene = std::string(RASTERGI_SOURCE_DIR) + "/scenes/cornell-box";
  int code = 0;
  const std::string out =
      run("bench " + scene + " --sweep --grid quick --pt-max-spp 32 --peer cycles -o " + d.string(),
          &code);
  ASSERT_EQ(code, 0) << out;
  EXPECT_NE(out.find("path tracer s"), std::string::npos) << out;
  EXPECT_NE(out.find("Cycles / ours"), std::string::npos) << out;
  EXPECT_TRUE(fs::exists(d / "sweep.svg"));
  const auto rows = read_csv(d / "sweep.csv");
  int ours = 0, pt = 0, cycles = 0;
  std::vector<rg::CostError> mine;
  std::vector<int> flagged;
  for (const auto& r : rows) {
    const std::string img = (d / r.at("image")).string();
    const std::string c = run("compare " + img + " " + scene + "/reference/total.exr", &code);
    ASSERT_EQ(code, 0) << c;
    double relmse = 0, rmse = 0;
    ASSERT_EQ(std::sscanf(c.c_str(), "relMSE %lf RMSE %lf", &relmse, &rmse), 2) << c;
    EXPECT_NEAR(std::stod(r.at("relmse_total")), relmse, 1e-5 * relmse) << r.at("settings");
    EXPECT_NEAR(std::stod(r.at("rmse_total")), rmse, 1e-5 * rmse) << r.at("settings");
    if (r.at("method") == "rastergi") {
      ++ours;
      mine.push_back({std::stod(r.at("seconds")), std::stod(r.at("relmse_total"))});
      flagged.push_back(std::stoi(r.at("pareto")));
    } else if (r.at("method") == "cycles") {
      ++cycles;
      EXPECT_EQ(r.at("pareto"), "0");
      EXPECT_EQ(r.at("relmse_direct"), "") << "Cycles renders no terms";
    } else {
      ++pt;
      EXPECT_EQ(r.at("pareto"), "0");
    }
  }
  EXPECT_EQ(ours, 2);
  EXPECT_EQ(pt, 2);      // 16 and 32 spp
  EXPECT_EQ(cycles, 2);  // likewise
  std::vector<int> want(mine.size(), 0);
  for (std::size_t i : rg::pareto_front(mine)) want[i] = 1;
  EXPECT_EQ(flagged, want);
}

// The convergence ladder: the defaults, then every budget twice the step before's; a
// base whose photon counts are left to the scene is refused (the sweep plans them first).
TEST(Bench, LadderDoublesEveryBudgetTogether) {
  rg::RenderOptions base;
  EXPECT_THROW(rg::sweep_grid("ladder", base), rg::Error);
  base.photons.global_photons = 300000;
  base.photons.caustic_photons = 500000;
  const std::vector<rg::SweepConfig> g = rg::sweep_grid("ladder", base);
  ASSERT_EQ(g.size(), 4u);
  EXPECT_EQ(g[0].label, "defaults");
  for (std::size_t i = 0; i < g.size(); ++i) {
    const rg::RenderOptions& o = g[i].options;
    const unsigned f = 1u << i;
    EXPECT_EQ(o.photons.global_photons, base.photons.global_photons * f) << g[i].label;
    EXPECT_EQ(o.photons.caustic_photons, base.photons.caustic_photons * f) << g[i].label;
    EXPECT_EQ(o.light_samples, base.light_samples * f) << g[i].label;
    EXPECT_EQ(o.directions, base.directions * f) << g[i].label;
    EXPECT_EQ(o.gather_res, base.gather_res * f) << g[i].label;
    EXPECT_EQ(o.aa.extra, base.aa.extra * f) << g[i].label;
    EXPECT_EQ(o.spp, base.spp) << g[i].label;
  }
}

// The sweep as tasks (--list-tasks, each --task, --collect) gives the in-process
// sweep's rows: the same points in the same order with the same errors (the renders are
// seeded); only the times differ.
TEST(Bench, SweepTasksGiveTheInProcessRows) {
  const fs::path d = fresh_dir("sweep-tasks");
  const std::string scene = std::string(RASTERGI_SOURCE_DIR) + "/scenes/cornell-box";
  const std::string sweep = "bench " + scene + " --sweep --grid quick --pt-max-spp 32";
  int code = 0;
  std::string out = run(sweep + " -o " + (d / "in-process").string(), &code);
  ASSERT_EQ(code, 0) << out;
  const std::string list = run(sweep + " --list-tasks -o " + (d / "tasks").string(), &code);
  ASSERT_EQ(code, 0) << list;
  std::vector<std::string> dirs;
  std::size_t pos = 0;
  while (pos < list.size()) {
    const std::size_t end = list.find('\n', pos);
    const std::string line = list.substr(pos, end - pos);
    pos = end == std::string::npos ? list.size() : end + 1;
    ASSERT_EQ(line.rfind("rastergi bench ", 0), 0u) << line;
    out = run(line.substr(std::string("rastergi ").size()), &code);
    ASSERT_EQ(code, 0) << line << "\n" << out;
    dirs.push_back(line.substr(line.rfind(" -o ") + 4));
  }
  ASSERT_EQ(dirs.size(), 3u);  // two rastergi settings and the path tracer
  std::string collect = "bench --sweep -o " + (d / "collected").string() + " --collect";
  for (auto it = dirs.rbegin(); it != dirs.rend(); ++it) collect += " " + *it;  // any order
  out = run(collect, &code);
  ASSERT_EQ(code, 0) << out;
  EXPECT_NE(out.find("path tracer s"), std::string::npos) << out;
  const auto want = read_csv(d / "in-process" / "sweep.csv");
  const auto got = read_csv(d / "collected" / "sweep.csv");
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    for (const auto& [k, v] : want[i]) {
      if (k != "seconds" && k != "image" && k != "pareto") {
        EXPECT_EQ(got[i].at(k), v) << i << " " << k;
      }
    }
    EXPECT_TRUE(fs::exists(d / "collected" / got[i].at("image"))) << got[i].at("image");
  }
  // A folder that is no task is refused by name.
  out = run("bench --sweep -o " + (d / "bad").string() + " --collect " + d.string(), &code);
  EXPECT_EQ(code, 1) << out;
  EXPECT_NE(out.find(d.string() + ": no sweep-task.json"), std::string::npos) << out;
}

// Rows from two machines: each gets its own table, and one that ran only rastergi gets
// no ratio (its times against another machine's would mean nothing).
TEST(Bench, SweepTableComparesTimesWithinOneMachineOnly) {
  rg::SweepResult r;
  r.scene = "s";
  auto point = [](const char* method, const char* machine, double seconds, double relmse) {
    rg::SweepPoint p;
    p.method = method;
    p.machine = machine;
    p.seconds = seconds;
    p.total.relmse = relmse;
    return p;
  };
  r.points = {point("rastergi", "A", 1.0, 0.02), point("rastergi", "A", 2.0, 0.004),
              point("path tracer", "A", 4.0, 0.02), point("path tracer", "A", 8.0, 0.004),
              point("rastergi", "B", 0.1, 0.004)};
  const std::string t = rg::sweep_table(r, {0.005});
  EXPECT_NE(t.find("on A: 2 rastergi and 2 path tracer points"), std::string::npos) << t;
  EXPECT_NE(t.find("on B: 1 rastergi and 0 path tracer points\n(no ratio"), std::string::npos) << t;
  // A's ratio uses A's times only: 7.27 s against 1.82 s (log-log interpolation), 4.00;
  // against B's 0.1 s it would be 72.7.
  EXPECT_NE(t.find(" 4.00\n"), std::string::npos) << t;
  EXPECT_EQ(t.find("72."), std::string::npos) << t;
}

TEST(Scaling, LogLogSlopeOfAPowerLaw) {
  std::vector<double> x, y;
  for (double v : {1e3, 1e4, 1e5, 1e6}) {
    x.push_back(v);
    y.push_back(2e-5 * std::pow(v, 0.7));
  }
  EXPECT_NEAR(rg::loglog_slope(x, y), 0.7, 1e-9);
  EXPECT_TRUE(std::isnan(rg::loglog_slope({1.0}, {1.0})));
  EXPECT_TRUE(std::isnan(rg::loglog_slope({1.0, 2.0}, {1.0, 0.0})));
}

// The generated sphere: about the asked count, closed (every edge in two triangles,

}  // namespace
