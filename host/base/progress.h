// A one-line progress bar on stderr for long stages; silent when stderr is not a
// terminal unless forced, so logs stay readable.
#pragma once

#include <chrono>
#include <string>

namespace rg {

class Progress {
 public:
  Progress(std::string label, double total, bool enabled);
  ~Progress();
  void update(double done, const std::string& extra = {});
  void finish(const std::string& extra = {});

 private:
  std::string label_;
  double total_;
  bool enabled_, tty_, finished_ = false;
  std::chrono::steady_clock::time_point start_, last_;
};

}  // namespace rg
