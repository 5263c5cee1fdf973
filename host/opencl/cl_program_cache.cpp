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
  std::uint64_t h = kFnv1aBasis;
  const unsigned char separator = 0xff;  // no text byte equals it
  for (const std::string& p : parts) {
    h = fnv1a(p.data(), p.size(), h);
    h = fnv1a(&separator, 1, h);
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
  std::error_code ec;
  std::filesystem::create_directories(std::filesystem::path(file).parent_path(), ec);
  if (!ec) write_file_replacing(file, bytes.data(), bytes.size());
}

std::uint64_t fnv1a(const void* data, std::size_t size, std::uint64_t h) {
  const auto* b = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < size; ++i) h = (h ^ b[i]) * 1099511628211ull;
  return h;
}

std::string write_file_replacing(const std::string& file, const void* data, std::size_t size) {
  namespace fs = std::filesystem;
  // Two threads of one process (the caustic stage has its own) may write the same file.
  static std::atomic<unsigned> serial{0};
  const std::string part =
      file + ".part" + std::to_string(::getpid()) + "." + std::to_string(serial++);
  std::error_code ec;
  {
    std::ofstream out(part, std::ios::binary);
    out.write(static_cast<const char*>(data), static_cast<std::streamsize>(size));
    if (!out) {
      out.close();
      fs::remove(part, ec);
      return "cannot write " + part;
    }
  }
  fs::rename(part, file, ec);
  if (!ec) return {};
  const std::string why = ec.message();
  fs::remove(part, ec);
  return why;
}

}  // namespace rg
