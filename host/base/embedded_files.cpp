// Lookup into the table that host/base/embed.cmake generates.
#include "host/base/embedded_files.h"

#include "host/base/error.h"

namespace rg {

const EmbeddedFile& embedded_file(std::string_view path) {
  for (const EmbeddedFile& f : embedded_files())
    if (path == f.path) return f;
  throw Error("internal error: '" + std::string(path) + "' was not embedded by the build");
}

}  // namespace rg
