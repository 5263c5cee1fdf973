// Scene loading and the announcement line of the subcommands.
#include "host/cli/command.h"

#include <cstdio>

namespace rg::cli {

Scene load(const std::string& path, const Common& common) {
  Scene s = path.empty() ? load_default_scene() : load_scene(path, LoadOptions{common.strict});
  for (const std::string& w : s.warnings)
    std::fprintf(stderr, "rastergi: warning: %s\n", w.c_str());
  return s;
}

void add_scene_and_output(CLI::App& cmd, std::string& scene, std::string& out,
                          const std::string& default_out) {
  cmd.add_option("scene", scene,
                 "Scene: a scene JSON or a folder with scene.json, a glTF (.gltf, .glb) or a "
                 "Mitsuba XML (.xml) (default: the embedded Cornell box)");
  cmd.add_option("-o,--output", out, "Output folder")->default_val(default_out);
}

void announce(const Scene& scene, const ClContext& cl) {
  std::fprintf(stderr, "rastergi: %s: %zu triangles, %zu materials; OpenCL on %s\n",
               scene.source.c_str(), scene.triangles.size(), scene.materials.size(),
               cl.info().device_name.c_str());
}

void announce(const Scene& scene, const ClContext& cl, const vk::Context& vk) {
  std::fprintf(stderr, "rastergi: %s: %zu triangles; OpenCL on %s, Vulkan on %s\n",
               scene.source.c_str(), scene.triangles.size(), cl.info().device_name.c_str(),
               vk.device_name().c_str());
}

}  // namespace rg::cli
