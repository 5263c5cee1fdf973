// The disk and the embedded files as SceneFiles.
#include "host/scene/scene_files.h"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "host/base/embedded_files.h"
#include "host/base/error.h"

namespace rg {
namespace {

class DiskFiles : public SceneFiles {
 public:
  std::string read(const std::string& path) const override {
    // A folder opens as a stream that reads as empty: it would pass for an empty file.
    std::error_code dir_ec;
    if (std::filesystem::is_directory(path, dir_ec))
      throw Error(path + ": is a folder, not a file");
    std::ifstream in(path, std::ios::binary);
    if (!in) {
      std::error_code ec;
      const char* why = std::filesystem::exists(path, ec) ? "cannot be read" : "no such file";
      throw Error(path + ": " + why);
    }
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
  }
  std::string join(const std::string& dir, const std::string& name) const override {
    std::filesystem::path p(name);
    if (p.is_absolute() || dir.empty()) return p.string();
    return (std::filesystem::path(dir) / p).lexically_normal().string();
  }
  bool exists(const std::string& path) const override {
    std::error_code ec;
    return std::filesystem::is_regular_file(path, ec);
  }
};

class EmbeddedFiles : public SceneFiles {
 public:
  std::string read(const std::string& path) const override {
    return std::string(embedded_file(path).text());
  }
  std::string join(const std::string& dir, const std::string& name) const override {
    return dir.empty() ? name : dir + "/" + name;
  }
};

}  // namespace

bool SceneFiles::exists(const std::string& path) const {
  try {
    read(path);
    return true;
  } catch (const Error&) {
    return false;
  }
}

std::unique_ptr<SceneFiles> disk_files() {
  return std::make_unique<DiskFiles>();
}

std::unique_ptr<SceneFiles> embedded_scene_files() {
  return std::make_unique<EmbeddedFiles>();
}

std::string dir_of(const std::string& path) {
  auto slash = path.find_last_of('/');
  return slash == std::string::npos ? std::string() : path.substr(0, slash);
}

std::string extension_of(const std::string& path) {
  const auto slash = path.find_last_of('/');
  const auto dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return {};
  std::string ext = path.substr(dot + 1);
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

}  // namespace rg
