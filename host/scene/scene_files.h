// Where the scene loaders read files from: the disk, the scene compiled into the
// binary, or memory (tests/memory_files.h). Every format reads through one of these,
// so that the tests and the fuzz target exercise the same code the renderer runs.
#pragma once

#include <memory>
#include <string>

namespace rg {

struct SceneFiles {
  virtual ~SceneFiles() = default;
  // The file's bytes (text or binary); throws rg::Error naming the path and the reason.
  virtual std::string read(const std::string& path) const = 0;
  // `name` as written in a scene file, resolved against the folder `dir` of that file.
  virtual std::string join(const std::string& dir, const std::string& name) const = 0;
  // Whether `path` can be read; by default by reading it (the disk asks the file system).
  virtual bool exists(const std::string& path) const;
};

std::unique_ptr<SceneFiles> disk_files();
// The files embedded by the build (the default scene).
std::unique_ptr<SceneFiles> embedded_scene_files();

// The folder part of `path` ("" for a bare name), and its extension in lower case
// without the dot ("" for none).
std::string dir_of(const std::string& path);
std::string extension_of(const std::string& path);

}  // namespace rg
