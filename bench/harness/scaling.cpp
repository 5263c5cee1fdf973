// The one-at-a-time scaling runs of scaling.h and their log-log fits.
#include "bench/harness/scaling.h"

#include <sys/resource.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <sstream>

#include "host/scene/scene_generator.h"

namespace rg {
namespace {

double peak_rss_mib() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;  // KiB on Linux
}

ScalingPoint time_render(vk::Context& vk, const ClContext& cl, const Scene& scene,
                         const RenderOptions& o, double size) {
  const RenderResult r = render(vk, cl, scene, o);
  return {size, r.seconds, r.stages, peak_rss_mib()};
}

}  // namespace

double loglog_slope(const std::vector<double>& x, const std::vector<double>& y) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (x.size() != y.size() || x.size() < 2) return nan;
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (!(x[i] > 0.0) || !(y[i] > 0.0)) return nan;
    const double lx = std::log(x[i]), ly = std::log(y[i]);
    sx += lx;
    sy += ly;
    sxx += lx * lx;
    sxy += lx * ly;
  }
  const double n = static_cast<double>(x.size());
  const double den = n * sxx - sx * sx;
  if (std::abs(den) < 1e-12) return nan;
  return (n * sxy - sx * sy) / den;
}

std::vector<ScalingSeries> run_scaling(vk::Context& vk, const ClContext& cl,
                                       const RenderOptions& base, const ScalingSettings& st) {
  RenderOptions o = base;
  o.progress = false;
  auto say = [&](const std::string& s) {
    if (st.progress) std::fprintf(stderr, "rastergi scaling: %s\n", s.c_str());
  };
  const Scene room = load_default_scene();
  say("warm-up");
  render(vk, cl, room, o);
  std::vector<ScalingSeries> out;

  ScalingSeries tris{"triangles", {}};
  for (unsigned t : st.sphere_triangles) {
    const Scene s = tessellated_room(t);
    say("triangles " + std::to_string(s.triangles.size()));
    tris.points.push_back(time_render(vk, cl, s, o, static_cast<double>(s.triangles.size())));
  }
  out.push_back(tris);

  // One parameter of the options at a time, on the plain room.
  auto vary = [&](const char* name, const auto& values, auto&& set) {
    ScalingSeries ser{name, {}};
    for (const auto v : values) {
      RenderOptions x = o;
      const double size = set(x, v);
      say(std::string(name) + " " + std::to_string(v));
      ser.points.push_back(time_render(vk, cl, room, x, size));
    }
    out.push_back(ser);
  };
  vary("pixels", st.resolutions, [](RenderOptions& x, int r) {
    x.width = x.height = r;
    return double(r) * r;
  });
  vary("photons", st.photons, [](RenderOptions& x, unsigned n) {
    x.photons.global_photons = n;
    return double(n);
  });
  vary("light samples S", st.light_samples, [](RenderOptions& x, unsigned n) {
    x.light_samples = n;
    return double(n);
  });
  vary("directions D", st.directions, [](RenderOptions& x, unsigned n) {
    x.directions = n;
    return double(n);
  });
  return out;
}

std::string scaling_csv(const std::vector<ScalingSeries>& all) {
  std::ostringstream s;
  s.precision(6);
  s << "parameter,size,stage,host_s,device_s,peak_rss_mib\n";
  for (const ScalingSeries& ser : all)
    for (const ScalingPoint& p : ser.points) {
      for (const StageTime& t : p.stages)
        s << '"' << ser.parameter << "\"," << p.size << ",\"" << t.name << "\"," << t.host_seconds
          << ',' << t.device_seconds << ',' << p.peak_rss_mib << '\n';
      s << '"' << ser.parameter << "\"," << p.size << ",wall," << p.wall << ",," << p.peak_rss_mib
        << '\n';
    }
  return s.str();
}

std::string scaling_table(const std::vector<ScalingSeries>& all) {
  std::vector<std::string> stages;
  for (const ScalingSeries& ser : all)
    for (const ScalingPoint& p : ser.points)
      for (const StageTime& t : p.stages)
        if (std::find(stages.begin(), stages.end(), t.name) == stages.end())
          stages.push_back(t.name);
  stages.push_back("wall");
  std::ostringstream s;
  char buf[64];
  std::snprintf(buf, sizeof buf, "%-30s", "exponent of host time");
  s << buf;
  for (const ScalingSeries& ser : all) {
    std::snprintf(buf, sizeof buf, " %16s", ser.parameter.c_str());
    s << buf;
  }
  s << '\n';
  for (const std::string& name : stages) {
    std::snprintf(buf, sizeof buf, "%-30s", name.c_str());
    s << buf;
    for (const ScalingSeries& ser : all) {
      std::vector<double> x, y;
      for (const ScalingPoint& p : ser.points) {
        double t = -1.0;
        if (name == "wall") t = p.wall;
        for (const StageTime& st : p.stages)
          if (st.name == name) t = st.host_seconds;
        // Stages under a millisecond are launch overhead: no meaningful exponent.
        if (t >= 1e-3) {
          x.push_back(p.size);
          y.push_back(t);
        }
      }
      const double e = x.size() == ser.points.size() ? loglog_slope(x, y)
                                                     : std::numeric_limits<double>::quiet_NaN();
      if (std::isnan(e))
        std::snprintf(buf, sizeof buf, " %16s", "-");
      else
        std::snprintf(buf, sizeof buf, " %16.2f", e);
      s << buf;
    }
    s << '\n';
  }
  s << "size ranges:";
  for (const ScalingSeries& ser : all)
    if (!ser.points.empty()) {
      std::snprintf(buf, sizeof buf, " %s %.3g..%.3g;", ser.parameter.c_str(),
                    ser.points.front().size, ser.points.back().size);
      s << buf;
    }
  s << '\n';
  return s.str();
}

}  // namespace rg
