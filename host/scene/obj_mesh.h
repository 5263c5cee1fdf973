// OBJ/MTL meshes (tinyobjloader, behind the line-by-line checks of obj_check.h).
#pragma once

#include <string>

#include "host/scene/load_log.h"
#include "host/scene/mesh.h"
#include "host/scene/scene_files.h"

namespace rg {

// The OBJ at `path` (its bytes read already) with the materials of its `mtllib`s (read
// through `files`, relative to the OBJ), or, without `with_materials` (its shape gives
// every face a material), with none read or warned about. Throws rg::Error naming the
// file and line.
Mesh read_obj_mesh(const SceneFiles& files, const std::string& path, const std::string& bytes,
                   bool with_materials, const LoadLog& log);

}  // namespace rg
