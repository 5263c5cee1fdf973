// A subset of Mitsuba 3's XML scene format (pugixml): the sensor, the film's size,
// the BSDFs and area emitters we model, and shapes from mesh files or built in
// (rectangle, cube, sphere). mitsuba_scene.cpp lists what is read; anything else is
// an error naming the element and its line.
#pragma once

#include <string>

#include "host/scene/load_log.h"
#include "host/scene/scene.h"
#include "host/scene/scene_files.h"

namespace rg {

// Fills `scene` (camera, resolution, triangles, materials, name) from the XML at
// `path`; mesh files it names are read through `files`, relative to it. The caller
// checks what every format must give (an emitter, a finite camera).
Scene load_mitsuba_scene(const SceneFiles& files, const std::string& path, const LoadLog& log,
                         Scene scene);

}  // namespace rg
