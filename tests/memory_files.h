// A SceneFiles backed by a map: scenes made in memory, for the tests and the fuzz
// target (which links the scene library alone).
#pragma once

#include <map>
#include <string>

#include "host/base/error.h"
#include "host/scene/scene.h"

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

}  // namespace rg::test
