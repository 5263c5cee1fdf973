// Blender Cycles as the sweep's peer: the scene exported as rastergi loaded it (its
// triangles in world space, materials, camera), rendered by bench/harness/cycles_render.py
// in `blender -b`, each render timed inside Blender (Cycles' render alone, after a
// warm-up render; not Blender's start-up) and read back as a linear image.
#pragma once

#include <string>
#include <vector>

#include "host/base/image.h"
#include "host/scene/scene.h"

namespace rg {

// The blender executable: `path` if given (a path must be executable; a bare name is
// looked up on PATH), else `blender` on PATH, or "" when there is none. Throws rg::Error
// for a `path` that does not lead to an executable.
std::string find_blender(const std::string& path = {});

struct CyclesSettings {
  std::string blender;   // the executable (find_blender())
  unsigned threads = 0;  // Cycles' fixed thread count; 0: every core, as ours use
  bool quiet = true;     // Blender's own output to /dev/null (its errors still show)
};

struct CyclesJobRender {
  unsigned spp = 1;
  unsigned seed = 1;
};

struct CyclesRender {
  unsigned spp = 0;
  unsigned seed = 0;
  double seconds = 0.0;  // Cycles' render call, as Blender's Python timed it
  Image image;           // linear RGB, top row first
};

// Writes what cycles_render.py reads into `dir`: cycles-job.json (materials, camera,
// settings, the renders) and the triangles' vertices and material indices as raw
// little-endian arrays. Throws rg::Error naming the file it could not write.
void write_cycles_job(const Scene& scene, int width, int height,
                      const std::vector<CyclesJobRender>& renders, unsigned threads,
                      const std::string& dir);

// Renders `renders` of the scene at width x height in one Blender process, working in
// `dir` (created). Throws rg::Error if Blender fails or writes no image.
std::vector<CyclesRender> render_cycles(const Scene& scene, int width, int height,
                                        const std::vector<CyclesJobRender>& renders,
                                        const CyclesSettings& settings, const std::string& dir);

}  // namespace rg
