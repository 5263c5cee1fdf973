// The timeline the bench writes as a Chrome trace (Perfetto, chrome://tracing): host
// stages per thread, OpenCL kernels per queue and Vulkan submissions per queue, all
// on the host's steady clock. Recording is off unless a bench turns it on, and then
// costs one mutex per slice.
#pragma once

#include <string>
#include <vector>

namespace rg::trace {

enum class Kind { host, opencl, vulkan };

struct Slice {
  Kind kind = Kind::host;
  std::string track;  // host thread name, or the queue's name
  std::string name;
  double start_us = 0.0, dur_us = 0.0;  // host steady clock, from the recorder's epoch
};

// Clears what was recorded and starts (or stops) recording.
void enable(bool on);
bool enabled();
// Everything recorded since enable(true), in recording order.
std::vector<Slice> slices();

// Microseconds on the host's steady clock since the process started.
double now_us();

// The name of the calling thread's host track ("main" unless set).
void set_thread_name(const std::string& name);

// A host slice on the calling thread's track, from construction to destruction.
class Scope {
 public:
  explicit Scope(std::string name);
  ~Scope();
  Scope(const Scope&) = delete;
  Scope& operator=(const Scope&) = delete;

 private:
  std::string name_;
  double start_us_ = 0.0;
};

// A device slice of `device_seconds` measured by the device's own clock (OpenCL
// profiling events, Vulkan timestamps). Device clocks are not the host's, so it is
// placed to end when the host saw the work finish (`done_us`), and no earlier than
// when the host submitted it: exact in length, and in place to within the wait's
// wake-up latency.
void device_slice(Kind kind, const std::string& track, const std::string& name, double submit_us,
                  double done_us, double device_seconds);

// The recorded slices in the Chrome trace event format: one process per kind (host,
// OpenCL, Vulkan), one thread per track, "X" events in microseconds.
std::string chrome_json(const std::vector<Slice>& slices);

// Seconds in which at least one slice of kind `a` and one of kind `b` ran at once,
// and the seconds covered by each kind at all (unions of intervals).
struct Overlap {
  double a_seconds = 0.0, b_seconds = 0.0, both_seconds = 0.0;
};
Overlap overlap(const std::vector<Slice>& slices, Kind a, Kind b);

}  // namespace rg::trace
