// Scenes made in memory for tests: a SceneFiles backed by a map, and generators for
// the analytic furnace boxes.
#pragma once

#include <map>
#include <string>

#include "error.h"
#include "scene.h"

namespace rg::test {

class MemoryFiles : public SceneFiles {
 public:
  std::map<std::string, std::string> files;
  std::string read(const std::string& path) const override {
    auto it = files.find(path);
    if (it == files.end()) throw Error(path + ": no such file");
    return it->second;
  }
  std::string join(const std::string& dir, const std::string& name) const override {
    return dir.empty() ? name : dir + "/" + name;
  }
};

// An inward-facing box [-1,1]^3 whose walls have albedo 0.5 and emission 0.5 (radiance
// 1 everywhere, analytically), optionally with a small octahedron of `inner` material
// ("mirror" or "glass") at the centre. Camera inside, `res` x `res`.
MemoryFiles furnace_scene(const std::string& inner, int res, int spp);

// The repository's scene folder, e.g. source_path("scenes/cornell-box").
std::string source_path(const std::string& rel);

}  // namespace rg::test
