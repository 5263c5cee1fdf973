// Files compiled into the binary by the build (OpenCL C sources, SPIR-V, the default
// scene), so that rastergi runs from any folder.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace rg {

struct EmbeddedFile {
  const char* path;  // relative to the source root, or "spirv/<name>.spv" for shaders
  const unsigned char* data;
  std::size_t size;
  std::string_view text() const { return {reinterpret_cast<const char*>(data), size}; }
};

const std::vector<EmbeddedFile>& embedded_files();

// The file embedded under `path`; throws rg::Error if the build did not embed it.
const EmbeddedFile& embedded_file(std::string_view path);

}  // namespace rg
