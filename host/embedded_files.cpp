// Lookup into the table that host/embed.cmake generates.
#include "embedded_files.h"

#include "error.h"

namespace rg {

const EmbeddedFile& embedded_file(std::string_view path) {
  for (const EmbeddedFile& f : embedded_files())
    if (path == f.path) return f;
  throw Error("internal error: '" + std::string(path) + "' was not embedded by the build");
}

}  // namespace rg
