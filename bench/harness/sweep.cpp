// The sweep of sweep.h: settings grid, path-tracer snapshots, scores and outputs.
#include "bench/harness/sweep.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "bench/harness/cycles_peer.h"
#include "bench/harness/svg_plot.h"
#include "host/base/error.h"
#include "host/base/image.h"
#include "host/opencl/cl_scene.h"
#include "host/reference/path_tracer.h"
#include "host/stages/photons/photon_budget.h"

namespace rg {
namespace {

namespace fs = std::filesystem;

struct Reference {
  Image total;
  std::array<Image, 4> terms;
};

Reference load_reference(const std::string& dir) {
  Reference r;
  r.total = read_image(dir + "/total.exr");
  for (int t = 0; t < 4; ++t) r.terms[t] = read_image(dir + "/" + kTermNames[t] + ".exr");
  return r;
}

SweepPoint score(const std::string& method, const std::string& label, double seconds,
                 const Image& total, const std::array<Image, 4>& terms, const Reference& ref) {
  SweepPoint p;
  p.method = method;
  p.label = label;
  p.seconds = seconds;
  p.total = compare_images(total, ref.total);
  for (int t = 0; t < 4; ++t) p.terms[t] = compare_images(terms[t], ref.terms[t]);
  return p;
}

std::string safe(const std::string& label) {
  std::string s;
  for (char c : label) s += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
  return s;
}

std::vector<CostError> front_of(const SweepResult& r, const std::string& method) {
  std::vector<CostError> pts;
  for (const SweepPoint& p : r.points)
    if (p.method == method) pts.push_back({p.seconds, p.total.relmse});
  std::vector<CostError> front;
  for (std::size_t i : pareto_front(pts)) front.push_back(pts[i]);
  return front;
}

}  // namespace

std::vector<SweepConfig> sweep_grid(const std::string& grid, const RenderOptions& base) {
  if (base.photons.global_photons == kPhotonsFromScene ||
      base.photons.caustic_photons == kPhotonsFromScene)
    throw Error("sweep_grid: the photon counts must be planned first (planned_base)");
  std::vector<SweepConfig> g;
  auto scaled = [](unsigned v, double f) {
    return static_cast<unsigned>(std::max(1.0, std::round(v * f)));
  };
  // The base with its photons, S and D all scaled by f.
  auto all = [&](double f) {
    RenderOptions o = base;
    o.photons.global_photons = scaled(base.photons.global_photons, f);
    o.photons.caustic_photons = scaled(base.photons.caustic_photons, f);
    o.light_samples = scaled(base.light_samples, f);
    o.directions = scaled(base.directions, f);
    return o;
  };
  if (grid == "quick") {
    for (int d : {16, 8}) {
      const double f = 1.0 / d;
      RenderOptions o = all(f);
      o.gather_res = 64;
      g.push_back({"quick 1/" + std::to_string(d), o});
    }
    return g;
  }
  if (grid == "ladder") {
    // Convergence (issue 15): every budget doubled together from the defaults, each step
    // about twice the cost: the biased estimator's error must keep falling.
    for (int level = 0; level <= 3; ++level) {
      const double f = std::ldexp(1.0, level);
      RenderOptions o = all(f);
      o.gather_res = scaled(base.gather_res, f);
      o.aa.extra = scaled(base.aa.extra, f);
      g.push_back({level == 0 ? "defaults" : "all x" + std::to_string(1 << level), o});
    }
    return g;
  }
  if (grid != "full") throw Error("--grid must be full, ladder or quick, not '" + grid + "'");
  // Everything at once: photons, S and D by 2 per step (about twice the time), from a
  // sixteenth, so that the cheapest point sits above the table's levels on the Cornell
  // scenes (at an eighth, cornell-caustics was already at 2.0e-3).
  for (int level = -4; level <= 1; ++level) {
    const double f = std::ldexp(1.0, level);
    RenderOptions o = all(f);
    if (level <= -2) o.gather_res = std::max(64u, base.gather_res / 2);
    const std::string step = level < 0 ? "/" + std::to_string(1 << -level) : " x2";
    g.push_back({level == 0 ? "defaults" : "all" + step, o});
  }
  // The cheap steps once more with four times their directions: the irradiance cache
  // gathers only at its records, so D is the cheapest knob, and at these steps the
  // indirect error is D's (cornell-box at a quarter: 4x the photons leave the total at
  // 1.4e-3, 4x D take it to 3.9e-4, for 1.5 s more).
  for (int level = -4; level <= -2; ++level) {
    const double f = std::ldexp(1.0, level);
    RenderOptions o = all(f);
    o.directions = scaled(base.directions, 4.0 * f);
    o.gather_res = std::max(64u, base.gather_res / 2);
    g.push_back({"all/" + std::to_string(1 << -level) + " D x4", o});
  }
  // One knob at a time around the defaults.
  auto add = [&](const std::string& label, auto&& change) {
    RenderOptions o = base;
    change(o);
    g.push_back({label, o});
  };
  for (double f : {0.25, 4.0}) {
    const std::string x = f < 1 ? "/4" : "x4";
    add("photons" + x, [&](RenderOptions& o) {
      o.photons.global_photons = scaled(base.photons.global_photons, f);
    });
    add("caustic photons" + x, [&](RenderOptions& o) {
      o.photons.caustic_photons = scaled(base.photons.caustic_photons, f);
    });
    add("S" + x, [&](RenderOptions& o) { o.light_samples = scaled(base.light_samples, f); });
    add("D" + x, [&](RenderOptions& o) { o.directions = scaled(base.directions, f); });
  }
  add("R/2", [&](RenderOptions& o) { o.gather_res = base.gather_res / 2; });
  add("R x2", [&](RenderOptions& o) { o.gather_res = base.gather_res * 2; });
  add("no AA", [&](RenderOptions& o) { o.aa.extra = 0; });
  add("AA x4", [&](RenderOptions& o) { o.aa.extra = base.aa.extra * 4; });
  add("spp 4", [&](RenderOptions& o) { o.spp = 4; });
  return g;
}

std::string reference_dir(const Scene& scene) {
  if (scene.source.rfind("<embedded>", 0) == 0)
    throw Error(
        "the sweep needs a scene with a stored reference; the embedded Cornell box has "
        "none in the binary: pass scenes/cornell-box");
  return (fs::path(scene.source).parent_path() / "reference").string();
}

namespace {

// What every task and the in-process sweep share: the reference, the output folder and
// how a point keeps its image.
struct SweepRun {
  const Scene& scene;
  const SweepSettings& st;
  Reference ref;
  SweepResult result;
  std::vector<SweepConfig> grid;

  SweepRun(const Scene& s, const RenderOptions& base, const SweepSettings& settings)
      : scene(s), st(settings) {
    const std::string ref_dir = reference_dir(scene);
    if (!fs::exists(ref_dir + "/total.exr"))
      throw Error(scene.source + ": no stored reference at " + ref_dir +
                  "/total.exr (make one with rastergi reference)");
    ref = load_reference(ref_dir);
    result.scene = scene.name;
    std::ifstream f(ref_dir + "/reference.json");
    if (f) {
      try {
        result.reference_noise = nlohmann::json::parse(f).at("noise").at("mean_relmse_total");
      } catch (const std::exception& e) {
        throw Error(ref_dir + "/reference.json: " + e.what());
      }
    }
    std::error_code ec;
    fs::create_directories(fs::path(st.out) / "images", ec);
    if (ec) throw Error(st.out + ": cannot create output folder: " + ec.message());
    grid = sweep_grid(st.grid, base);
    if (ref.total.width != (base.width ? base.width : scene.settings.width) ||
        ref.total.height != (base.height ? base.height : scene.settings.height))
      throw Error("the stored reference is " + std::to_string(ref.total.width) + "x" +
                  std::to_string(ref.total.height) + "; the sweep renders at that size only");
  }

  void keep(SweepPoint p, const Image& total) {
    p.image = "images/" + safe(p.method + " " + p.label) + ".exr";
    p.machine = st.machine;
    write_exr((fs::path(st.out) / p.image).string(), total,
              {{"scene", scene.name}, {"method", p.method}, {"settings", p.label}});
    result.points.push_back(std::move(p));
  }

  void warm_up(vk::Context& vk, const ClContext& cl, std::size_t i) {
    if (st.progress) std::fprintf(stderr, "rastergi sweep: warm-up render\n");
    RenderOptions o = grid[i].options;
    o.progress = false;
    render(vk, cl, scene, o);
  }

  void rastergi_point(vk::Context& vk, const ClContext& cl, std::size_t i) {
    RenderOptions o = grid[i].options;
    o.progress = false;
    const RenderResult rr = render(vk, cl, scene, o);
    SweepPoint p = score("rastergi", grid[i].label, rr.seconds, rr.total, rr.terms, ref);
    if (st.progress)
      std::fprintf(stderr, "rastergi sweep: %zu/%zu %-20s %7.2f s  relMSE %.3g\n", i + 1,
                   grid.size(), grid[i].label.c_str(), p.seconds, p.total.relmse);
    keep(std::move(p), rr.total);
  }

  // Each ladder step is its own Blender process (its start-up untimed), so the ladder
  // can stop where the path tracer's does.
  void cycles_points(const std::string& blender) {
    const int w = ref.total.width, h = ref.total.height;
    const CyclesSettings cs{.blender = blender, .threads = 0, .quiet = true};
    for (unsigned spp = st.pt_min_spp; spp <= st.pt_max_spp; spp *= 2) {
      const std::string dir = (fs::path(st.out) / "cycles" / std::to_string(spp)).string();
      const CyclesRender c =
          render_cycles(scene, w, h, {{.spp = spp, .seed = st.pt_seed}}, cs, dir).at(0);
      SweepPoint p;
      p.method = "cycles";
      p.label = std::to_string(spp) + " spp";
      p.seconds = c.seconds;
      p.total = compare_images(c.image, ref.total);
      for (ErrorStats& e : p.terms) e = {NAN, NAN};  // Cycles renders the total only
      if (st.progress)
        std::fprintf(stderr, "rastergi sweep: cycles %5u spp %7.2f s  relMSE %.3g\n", spp,
                     p.seconds, p.total.relmse);
      const bool done = p.total.relmse < st.stop_below;
      keep(std::move(p), c.image);
      if (done) break;
    }
  }

  // The peer's blender, or "" (and says so) when the sweep goes on without it.
  std::string peer_blender(bool required) const {
    if (st.peer.empty()) return {};
    if (st.peer != "cycles") throw Error("--peer must be cycles, not '" + st.peer + "'");
    const std::string b = find_blender(st.blender);
    if (b.empty()) {
      const std::string why =
          "no blender on PATH (Debian package blender): the sweep has no Cycles peer";
      if (required) throw Error(why);
      std::fprintf(stderr, "rastergi sweep: %s; it runs without it\n", why.c_str());
    }
    return b;
  }

  void path_tracer_points(const ClContext& cl) {
    ReferenceOptions ro;
    ro.seed = st.pt_seed;
    ro.spp = st.pt_max_spp;
    ro.max_depth = scene.settings.max_depth;
    ro.progress = false;
    std::atomic<bool> stop{false};
    ro.cancel = &stop;
    for (unsigned s = st.pt_min_spp; s <= st.pt_max_spp; s *= 2) ro.checkpoints.push_back(s);
    ro.on_checkpoint = [&](unsigned spp, double seconds, const std::array<Image, 4>& terms,
                           const Image& total) {
      SweepPoint p = score("path tracer", std::to_string(spp) + " spp", seconds, total, terms, ref);
      if (st.progress)
        std::fprintf(stderr, "rastergi sweep: path tracer %5u spp %7.2f s  relMSE %.3g\n", spp,
                     seconds, p.total.relmse);
      if (p.total.relmse < st.stop_below) stop = true;
      keep(std::move(p), total);
    };
    render_reference(cl, scene, ro);
  }
};

}  // namespace

RenderOptions planned_base(const ClContext& cl, const Scene& scene, RenderOptions base) {
  const ClScene cs(cl, scene);
  base.photons = with_photon_budget(cl, cs, scene, base.photons, base.seed);
  return base;
}

SweepResult run_sweep(vk::Context& vk, const ClContext& cl, const Scene& scene,
                      const RenderOptions& base, const SweepSettings& st) {
  SweepRun run(scene, planned_base(cl, scene, base), st);
  const std::string blender = run.peer_blender(false);
  run.warm_up(vk, cl, 0);
  for (std::size_t i = 0; i < run.grid.size(); ++i) run.rastergi_point(vk, cl, i);
  run.path_tracer_points(cl);
  // The peer failing costs its rows, not the sweep already measured.
  if (!blender.empty()) {
    try {
      run.cycles_points(blender);
    } catch (const Error& e) {
      std::fprintf(stderr,
                   "rastergi sweep: the Cycles peer failed; the sweep goes on without it: %s\n",
                   e.what());
    }
  }
  return run.result;
}

std::size_t sweep_task_count(const SweepSettings& st, const RenderOptions& base) {
  // The grid's size does not depend on the photon counts, so none need planning here.
  RenderOptions counted = base;
  counted.photons.global_photons = counted.photons.caustic_photons = 1;
  return sweep_grid(st.grid, counted).size() + (st.peer.empty() ? 1 : 2);
}

SweepResult run_sweep_task(vk::Context& vk, const ClContext& cl, const Scene& scene,
                           const RenderOptions& base, const SweepSettings& st, std::size_t task) {
  SweepRun run(scene, planned_base(cl, scene, base), st);
  const std::size_t last = sweep_task_count(st, base) - 1;
  if (task > last)
    throw Error("--task " + std::to_string(task) + ": the " + st.grid + " grid has tasks 0 to " +
                std::to_string(last) + " (then the path tracer" +
                (st.peer.empty() ? "" : ", then " + st.peer) + ")");
  if (task == run.grid.size() + 1) {
    run.cycles_points(run.peer_blender(true));
  } else if (task == run.grid.size()) {
    run.path_tracer_points(cl);
  } else {
    run.warm_up(vk, cl, task);
    run.rastergi_point(vk, cl, task);
  }
  return run.result;
}

std::string sweep_task_json(const SweepResult& r, std::size_t task) {
  nlohmann::json j;
  j["what"] = "a task of a rastergi sweep: collect the tasks with `rastergi bench --collect`";
  j["scene"] = r.scene;
  j["task"] = task;
  j["reference_noise"] = r.reference_noise;
  for (const SweepPoint& p : r.points) {
    nlohmann::json q;
    q["method"] = p.method;
    q["settings"] = p.label;
    q["seconds"] = p.seconds;
    q["machine"] = p.machine;
    q["image"] = p.image;
    // NaN (a term the method does not render) as null: JSON has no NaN.
    auto stats = [](const ErrorStats& e) {
      if (!std::isfinite(e.relmse) || !std::isfinite(e.rmse)) return nlohmann::json(nullptr);
      return nlohmann::json::array({e.relmse, e.rmse});
    };
    q["total"] = stats(p.total);
    for (int t = 0; t < 4; ++t) q[kTermNames[t]] = stats(p.terms[t]);
    j["points"].push_back(q);
  }
  return j.dump(2) + "\n";
}

SweepResult collect_sweep_tasks(const std::vector<std::string>& dirs, const std::string& out) {
  SweepResult r;
  std::vector<std::pair<std::size_t, std::vector<SweepPoint>>> tasks;
  for (const std::string& dir : dirs) {
    const std::string file = dir + "/sweep-task.json";
    std::ifstream f(file);
    if (!f) throw Error(dir + ": no sweep-task.json (is it a `bench --sweep --task` folder?)");
    try {
      const nlohmann::json j = nlohmann::json::parse(f);
      const std::string scene = j.at("scene").get<std::string>();
      if (r.scene.empty()) r.scene = scene;
      if (scene != r.scene)
        throw Error(dir + ": a task of scene " + scene + ", not " + r.scene + " as in " + dirs[0]);
      r.reference_noise = j.at("reference_noise").get<double>();
      const std::size_t task = j.at("task").get<std::size_t>();
      for (const auto& [t, points] : tasks)
        if (t == task) throw Error(dir + ": task " + std::to_string(task) + " given twice");
      std::vector<SweepPoint> points;
      for (const nlohmann::json& q : j.at("points")) {
        SweepPoint p;
        p.method = q.at("method").get<std::string>();
        p.label = q.at("settings").get<std::string>();
        p.seconds = q.at("seconds").get<double>();
        p.machine = q.at("machine").get<std::string>();
        p.image = fs::relative(fs::path(dir) / q.at("image").get<std::string>(), out).string();
        auto stats = [&](const nlohmann::json& v) {
          ErrorStats e{NAN, NAN};
          if (v.is_null()) return e;
          e.relmse = v.at(0).get<double>();
          e.rmse = v.at(1).get<double>();
          return e;
        };
        p.total = stats(q.at("total"));
        for (int t = 0; t < 4; ++t) p.terms[t] = stats(q.at(kTermNames[t]));
        points.push_back(std::move(p));
      }
      tasks.emplace_back(task, std::move(points));
    } catch (const nlohmann::json::exception& e) {
      throw Error(file + ": " + e.what());
    }
  }
  // In task order, as the in-process sweep lists its points.
  std::sort(tasks.begin(), tasks.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  for (auto& [t, points] : tasks)
    for (SweepPoint& p : points) r.points.push_back(std::move(p));
  return r;
}

std::string sweep_csv(const SweepResult& r) {
  std::ostringstream s;
  s.precision(6);
  s << "scene,method,settings,seconds,relmse_total,rmse_total";
  for (const char* t : kTermNames) s << ",relmse_" << t << ",rmse_" << t;
  s << ",pareto,image,machine\n";
  std::vector<CostError> pts;
  for (const SweepPoint& p : r.points) pts.push_back({p.seconds, p.total.relmse});
  std::vector<bool> on_front(r.points.size(), false);
  {
    std::vector<CostError> mine;
    std::vector<std::size_t> idx;
    for (std::size_t i = 0; i < r.points.size(); ++i)
      if (r.points[i].method == "rastergi") {
        mine.push_back(pts[i]);
        idx.push_back(i);
      }
    for (std::size_t k : pareto_front(mine)) on_front[idx[k]] = true;
  }
  for (std::size_t i = 0; i < r.points.size(); ++i) {
    const SweepPoint& p = r.points[i];
    s << r.scene << ',' << p.method << ",\"" << p.label << "\"," << p.seconds << ','
      << p.total.relmse << ',' << p.total.rmse;
    // A term the method does not render (Cycles': all but the total) is left empty.
    for (const ErrorStats& e : p.terms)
      if (std::isfinite(e.relmse) && std::isfinite(e.rmse))
        s << ',' << e.relmse << ',' << e.rmse;
      else
        s << ",,";
    s << ',' << (on_front[i] ? 1 : 0) << ',' << p.image << ",\"" << p.machine << "\"\n";
  }
  return s.str();
}

std::string sweep_svg(const SweepResult& r, const std::vector<double>& levels) {
  std::vector<PlotSeries> series;
  PlotSeries all{"rastergi, every setting", "#9ab", {}, false, true};
  for (const SweepPoint& p : r.points)
    if (p.method == "rastergi") all.points.push_back({p.seconds, p.total.relmse});
  series.push_back(all);
  series.push_back({"rastergi, Pareto front", "#1f5fbf", front_of(r, "rastergi"), true, true});
  PlotSeries pt{"path tracer", "#c0392b", {}, true, true};
  for (const SweepPoint& p : r.points)
    if (p.method == "path tracer") pt.points.push_back({p.seconds, p.total.relmse});
  series.push_back(pt);
  PlotSeries cy{"Blender Cycles", "#e67e22", {}, true, true};
  for (const SweepPoint& p : r.points)
    if (p.method == "cycles") cy.points.push_back({p.seconds, p.total.relmse});
  if (!cy.points.empty()) series.push_back(cy);
  PlotSettings ps;
  ps.title = r.scene + ": total relMSE against render time";
  ps.x_label = "seconds (wall, this machine)";
  ps.y_label = "relMSE of the total against the stored reference";
  ps.y_marks = levels;
  return loglog_svg(series, ps);
}

namespace {

std::string one_machine_table(const SweepResult& r, const std::vector<double>& levels) {
  struct Peer {
    const char* method;
    const char* time_head;
    const char* ratio_head;
    std::vector<CostError> front;
  };
  std::vector<Peer> peers = {{"path tracer", "path tracer s", "PT / ours", {}},
                             {"cycles", "Cycles s", "Cycles / ours", {}}};
  for (Peer& p : peers) p.front = front_of(r, p.method);
  // The columns of the methods that ran here; the path tracer's when none did.
  std::erase_if(peers, [](const Peer& p) { return p.front.empty(); });
  if (peers.empty()) peers.push_back({"path tracer", "path tracer s", "PT / ours", {}});
  const std::vector<CostError> ours = front_of(r, "rastergi");
  std::ostringstream s;
  char line[200];
  std::snprintf(line, sizeof line, "%-10s %16s", "relMSE", "rastergi s");
  s << line;
  for (const Peer& p : peers) {
    std::snprintf(line, sizeof line, " %16s %14s", p.time_head, p.ratio_head);
    s << line;
  }
  s << "\n";
  auto cell = [](const Reach& x) -> std::string {
    char b[32];
    if (!x.reached) return "not reached";
    std::snprintf(b, sizeof b, "%s%.2f", x.at_first ? "<=" : "", x.seconds);
    return b;
  };
  for (double e : levels) {
    const Reach a = time_to_error(ours, e);
    std::snprintf(line, sizeof line, "%-10g %16s", e, cell(a).c_str());
    s << line;
    for (const Peer& p : peers) {
      const Reach b = time_to_error(p.front, e);
      // An upper bound on our time makes the ratio a lower bound, and the reverse.
      std::string ratio = "-";
      if (a.reached && b.reached && !(a.at_first && b.at_first)) {
        char b2[32];
        std::snprintf(b2, sizeof b2, "%s%.2f",
                      a.at_first   ? ">="
                      : b.at_first ? "<="
                                   : "",
                      b.seconds / a.seconds);
        ratio = b2;
      }
      std::snprintf(line, sizeof line, " %16s %14s", cell(b).c_str(), ratio.c_str());
      s << line;
    }
    s << "\n";
  }
  if (r.reference_noise > 0.0) {
    std::snprintf(line, sizeof line,
                  "(the stored reference's own relMSE is %.2g: errors near it are its noise)\n",
                  r.reference_noise);
    s << line;
  }
  return s.str();
}

}  // namespace

std::string sweep_table(const SweepResult& r, const std::vector<double>& levels) {
  std::vector<std::string> machines;
  for (const SweepPoint& p : r.points)
    if (std::find(machines.begin(), machines.end(), p.machine) == machines.end())
      machines.push_back(p.machine);
  if (machines.size() <= 1) return one_machine_table(r, levels);
  std::string out;
  for (const std::string& m : machines) {
    SweepResult mine = r;
    mine.points.clear();
    std::size_t ours = 0, pt = 0, cycles = 0;
    for (const SweepPoint& p : r.points)
      if (p.machine == m) {
        mine.points.push_back(p);
        (p.method == "rastergi" ? ours : p.method == "cycles" ? cycles : pt) += 1;
      }
    out += "on " + m + ": " + std::to_string(ours) + " rastergi and " + std::to_string(pt) +
           " path tracer points" +
           (cycles ? " and " + std::to_string(cycles) + " Cycles points" : std::string()) + "\n";
    pt += cycles;
    if (ours && pt)
      out += one_machine_table(mine, levels);
    else
      out += "(no ratio: this machine did not run both methods)\n";
  }
  return out;
}

}  // namespace rg
