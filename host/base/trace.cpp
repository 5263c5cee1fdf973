// The trace recorder of trace.h and its Chrome trace event output.
#include "host/base/trace.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <utility>

namespace rg::trace {
namespace {

using Clock = std::chrono::steady_clock;
const Clock::time_point g_epoch = Clock::now();
std::atomic<bool> g_on{false};
std::mutex g_mutex;
std::vector<Slice> g_slices;
thread_local std::string t_thread_name = "main";

void record(Slice s) {
  std::lock_guard lock(g_mutex);
  g_slices.push_back(std::move(s));
}

const char* kind_name(Kind k) {
  switch (k) {
    case Kind::host:
      return "host threads";
    case Kind::opencl:
      return "OpenCL queues";
    case Kind::vulkan:
      return "Vulkan queues";
  }
  return "?";
}

// Sorted, merged intervals of one kind.
std::vector<std::pair<double, double>> union_of(const std::vector<Slice>& slices, Kind k) {
  std::vector<std::pair<double, double>> v;
  for (const Slice& s : slices)
    if (s.kind == k && s.dur_us > 0.0) v.emplace_back(s.start_us, s.start_us + s.dur_us);
  std::sort(v.begin(), v.end());
  std::vector<std::pair<double, double>> merged;
  for (const auto& iv : v) {
    if (!merged.empty() && iv.first <= merged.back().second)
      merged.back().second = std::max(merged.back().second, iv.second);
    else
      merged.push_back(iv);
  }
  return merged;
}

double length(const std::vector<std::pair<double, double>>& v) {
  double sum = 0.0;
  for (const auto& iv : v) sum += iv.second - iv.first;
  return sum;
}

}  // namespace

void enable(bool on) {
  std::lock_guard lock(g_mutex);
  g_slices.clear();
  g_on = on;
}

bool enabled() {
  return g_on.load(std::memory_order_relaxed);
}

std::vector<Slice> slices() {
  std::lock_guard lock(g_mutex);
  return g_slices;
}

double now_us() {
  return std::chrono::duration<double, std::micro>(Clock::now() - g_epoch).count();
}

void set_thread_name(const std::string& name) {
  t_thread_name = name;
}

Scope::Scope(std::string name) : name_(std::move(name)), start_us_(now_us()) {}

Scope::~Scope() {
  if (!enabled()) return;
  record({Kind::host, t_thread_name, std::move(name_), start_us_, now_us() - start_us_});
}

void device_slice(Kind kind, const std::string& track, const std::string& name, double submit_us,
                  double done_us, double device_seconds) {
  if (!enabled() || device_seconds < 0.0) return;
  const double dur = device_seconds * 1e6;
  const double start = std::max(submit_us, done_us - dur);
  record({kind, track, name, start, dur});
}

std::string chrome_json(const std::vector<Slice>& slices) {
  using nlohmann::json;
  json events = json::array();
  std::map<std::pair<int, std::string>, int> tids;
  for (int k = 0; k < 3; ++k)
    events.push_back({{"ph", "M"},
                      {"name", "process_name"},
                      {"pid", k + 1},
                      {"tid", 0},
                      {"args", {{"name", kind_name(static_cast<Kind>(k))}}}});
  for (const Slice& s : slices) {
    const int pid = static_cast<int>(s.kind) + 1;
    auto [it, fresh] = tids.try_emplace({pid, s.track}, static_cast<int>(tids.size()) + 1);
    if (fresh)
      events.push_back({{"ph", "M"},
                        {"name", "thread_name"},
                        {"pid", pid},
                        {"tid", it->second},
                        {"args", {{"name", s.track}}}});
    events.push_back({{"ph", "X"},
                      {"name", s.name},
                      {"cat", kind_name(s.kind)},
                      {"pid", pid},
                      {"tid", it->second},
                      {"ts", s.start_us},
                      {"dur", s.dur_us}});
  }
  return json{{"traceEvents", events}, {"displayTimeUnit", "ms"}}.dump(1);
}

Overlap overlap(const std::vector<Slice>& slices, Kind a, Kind b) {
  const auto ua = union_of(slices, a), ub = union_of(slices, b);
  Overlap o;
  o.a_seconds = length(ua) * 1e-6;
  o.b_seconds = length(ub) * 1e-6;
  double both = 0.0;
  std::size_t i = 0, j = 0;
  while (i < ua.size() && j < ub.size()) {
    const double lo = std::max(ua[i].first, ub[j].first);
    const double hi = std::min(ua[i].second, ub[j].second);
    if (hi > lo) both += hi - lo;
    if (ua[i].second < ub[j].second)
      ++i;
    else
      ++j;
  }
  o.both_seconds = both * 1e-6;
  return o;
}

}  // namespace rg::trace
