// The re-exec that gives the heap transparent huge pages.
#include "host/base/huge_pages.h"

#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <string>

namespace rg {

void use_huge_pages(char** argv) {
  static constexpr const char* kTunable = "glibc.malloc.hugetlb";
  if (const char* off = std::getenv("RASTERGI_HUGE_PAGES"); off && std::strcmp(off, "0") == 0)
    return;
  const char* now = std::getenv("GLIBC_TUNABLES");
  const std::string tunables = now ? now : "";
  if (tunables.find(kTunable) != std::string::npos) return;  // set: by us or by the user
  const std::string with = (tunables.empty() ? "" : tunables + ":") + kTunable + "=1";
  if (::setenv("GLIBC_TUNABLES", with.c_str(), 1) != 0) return;
  ::execv("/proc/self/exe", argv);
  // The exec failed (no /proc, a sandbox): go on as we are, and keep children from trying.
  if (now)
    ::setenv("GLIBC_TUNABLES", now, 1);
  else
    ::unsetenv("GLIBC_TUNABLES");
  ::setenv("RASTERGI_HUGE_PAGES", "0", 1);
}

}  // namespace rg
