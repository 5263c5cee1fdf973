// Warnings, or errors under --strict.
#include "host/scene/load_log.h"

#include "host/base/error.h"

namespace rg {

void LoadLog::warn(const std::string& what) const {
  if (strict_) throw Error(what + " [--strict: the loaders' warnings are errors]");
  out_.push_back(what);
}

}  // namespace rg
