// Times the render's stages one after another on the host clock, each also as a slice
// of the trace (host/base/trace.h), with the device time the stage reports.
#pragma once

#include <chrono>
#include <optional>
#include <string>
#include <vector>

#include "host/base/trace.h"
#include "host/render/render.h"

namespace rg {

class StageClock {
 public:
  StageClock(std::vector<StageTime>& out, bool verbose) : out_(out), verbose_(verbose) {}
  void begin(const std::string& name);
  void end(double device_seconds);

 private:
  std::vector<StageTime>& out_;
  bool verbose_;
  std::string name_;
  std::chrono::steady_clock::time_point t0_;
  std::optional<trace::Scope> scope_;
};

}  // namespace rg
