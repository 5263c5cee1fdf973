// The scene loaders' warnings: what they approximate or ignore. Each goes to the
// scene's list (printed once by the front end), or, under --strict, is an error.
#pragma once

#include <string>
#include <vector>

namespace rg {

struct LoadOptions {
  bool strict = false;  // every warning of the loaders is an error
};

class LoadLog {
 public:
  LoadLog(std::vector<std::string>& out, const LoadOptions& options)
      : out_(out), strict_(options.strict) {}
  // `what` names its file and line; throws rg::Error under --strict.
  void warn(const std::string& what) const;

 private:
  std::vector<std::string>& out_;
  bool strict_;
};

}  // namespace rg
