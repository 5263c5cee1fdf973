// PLY meshes (ASCII, binary little and big endian): per-vertex positions and polygon
// faces, read by our own strict reader. assimp reads PLY too, and Debian ships it, but
// it does not fit: a truncated ASCII file loads as a wrong mesh without an error, a
// truncated binary one is reported as an index out of range, and its errors name
// neither the line nor the element. This reader names the file, the line (ASCII) or
// the element and its index (binary), and refuses what it cannot read exactly.
#pragma once

#include <string>

#include "host/scene/load_log.h"
#include "host/scene/mesh.h"

namespace rg {

// `bytes`: the whole file; `path` names it in errors. The faces have no material
// (PLY has none): the shape gives one. Normals, colours, texture coordinates and other
// elements are skipped with one warning.
Mesh read_ply_mesh(const std::string& bytes, const std::string& path, const LoadLog& log);

}  // namespace rg
