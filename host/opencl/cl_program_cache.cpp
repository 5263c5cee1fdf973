// The on-disk folder of OpenCL program binaries.
#include "host/opencl/cl_program_cache.h"

#include <unistd.h>

#include <atomic>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>

namespace rg {

std::string cl_cache_folder() {
  namespace fs = std::filesystem;
  if (const char* own = std::getenv("RASTERGI_CACHE_DIR"))
    return *own ? (fs::path(own) / "cl").string() : std::string();
  if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg && *xdg)
    return (fs::path(xdg) / "rastergi" / "cl").string();
  if (const char* home = std::getenv("HOME"); home && *home)
    return (fs::path(home) / ".cache" / "rastergi" / "cl").string();
  return {};
}

std::string cl_cache_file(const std::string& folder, const std::vector<std::string>& parts) {
  std::uint64_t h = 1469598103934665603ull;
  for (const std::string& p : parts) {
    for (const char c : p) h = (h ^ static_cast<unsigned char>(c)) * 1099511628211ull;
    h = (h ^ 0xffu) * 1099511628211ull;  // a separator no text byte equals
  }
  char name[32];
  std::snprintf(name, sizeof name, "%016llx.bin", static_cast<unsigned long long>(h));
  return (std::filesystem::path(folder) / name).string();
}

std::optional<std::vector<unsigned char>> read_cl_binary(const std::string& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) return std::nullopt;
  std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)),
                                   std::istreambuf_iterator<char>());
  if (in.bad() || bytes.empty()) return std::nullopt;
  return bytes;
}

void write_cl_binary(const std::string& file, const std::vector<unsigned char>& bytes) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(fs::path(file).parent_path(), ec);
  if (ec) return;
  // Two threads of one process (the caustic stage has its own) may write the same file.
  static std::atomic<unsigned> serial{0};
  const std::string part =
      file + ".part" + std::to_string(::getpid()) + "." + std::to_string(serial++);
  {
    std::ofstream out(part, std::ios::binary);
    out.write(reinterpret_cast<const char*>(bytes.data()),
              static_cast<std::streamsize>(bytes.size()));
    if (!out) {
      out.close();
      fs::remove(part, ec);
      return;
    }
  }
  fs::rename(part, file, ec);
  if (ec) fs::remove(part, ec);
}

}  // namespace rg
