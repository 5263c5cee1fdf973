// Stage times of the render.
#include "host/render/stage_clock.h"

#include <cstdio>

namespace rg {

void StageClock::begin(const std::string& name) {
  name_ = name;
  if (verbose_) std::fprintf(stderr, "rastergi: %s ...\n", name.c_str());
  t0_ = std::chrono::steady_clock::now();
  scope_.emplace(name);
}

void StageClock::end(double device_seconds) {
  scope_.reset();
  out_.push_back({name_,
                  std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count(),
                  device_seconds});
}

}  // namespace rg
