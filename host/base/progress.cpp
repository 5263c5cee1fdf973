// Progress bar drawing.
#include "host/base/progress.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>

namespace rg {

Progress::Progress(std::string label, double total, bool enabled)
    : label_(std::move(label)),
      total_(total),
      enabled_(enabled),
      tty_(isatty(STDERR_FILENO) != 0),
      start_(std::chrono::steady_clock::now()),
      last_(start_) {}

Progress::~Progress() {
  if (!finished_) finish();
}

void Progress::update(double done, const std::string& extra) {
  if (!enabled_) return;
  auto now = std::chrono::steady_clock::now();
  // A terminal gets a redrawn bar; a log gets a line every 10 s at most.
  if (!tty_ && now - last_ < std::chrono::seconds(10)) return;
  last_ = now;
  const double f = total_ > 0 ? std::clamp(done / total_, 0.0, 1.0) : 1.0;
  const double secs = std::chrono::duration<double>(now - start_).count();
  const double eta = f > 0 ? secs * (1.0 - f) / f : 0.0;
  const int width = 30, fill = static_cast<int>(f * width);
  std::fprintf(stderr, "%s%s [%.*s%*s] %5.1f%%  %.1fs, eta %.1fs  %s%s", tty_ ? "\r" : "",
               label_.c_str(), fill, "==============================", width - fill, "", 100.0 * f,
               secs, eta, extra.c_str(), tty_ ? "\033[K" : "\n");
  std::fflush(stderr);
}

void Progress::finish(const std::string& extra) {
  if (finished_) return;
  finished_ = true;
  if (!enabled_) return;
  const double secs =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  std::fprintf(stderr, "%s%s done in %.2fs  %s%s\n", tty_ ? "\r" : "", label_.c_str(), secs,
               extra.c_str(), tty_ ? "\033[K" : "");
}

}  // namespace rg
