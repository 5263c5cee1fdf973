// libFuzzer target for the scene loaders: load_scene_from() on in-memory files.
//
// The input is up to seven parts separated by the byte 0x01 (so a part may hold any
// other byte, NUL included):
//   scene.json 0x01 scene.obj 0x01 scene.mtl 0x01 mesh.ply 0x01 scene.gltf 0x01 scene.bin
//   0x01 scene.xml
// A missing part is a missing file. scene.json is loaded (its shapes may name any of
// the others), then scene.gltf and scene.xml on their own where they are not empty. The loader must
// turn every input into a valid Scene or an rg::Error: any other exception, a sanitizer report, a
// timeout, or a Scene that breaks the invariants below (checked with abort) is a finding.
//
//   cmake -B build-fuzz -DCMAKE_CXX_COMPILER=clang++ -DRASTERGI_FUZZ=ON
//   cmake --build build-fuzz --target scene_fuzz
//   build-fuzz/tests/fuzz/scene_fuzz -max_total_time=60 NEW_DIR tests/fuzz/corpus
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <glm/glm.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "host/base/error.h"
#include "host/scene/scene.h"
#include "tests/memory_files.h"

namespace {

constexpr char kSeparator = '\x01';

void require(bool ok, const char* what) {
  if (!ok) {
    std::fprintf(stderr, "scene_fuzz: loaded scene breaks an invariant: %s\n", what);
    std::abort();
  }
}

bool finite3(const float* v) {
  return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
}

// What every stage downstream assumes of a loaded scene.
void check_scene(const rg::Scene& s) {
  const std::size_t n = s.triangles.size();
  require(n > 0, "no triangles");
  require(s.tri_material.size() == n && s.tri_object.size() == n, "per-triangle array sizes");
  require(s.material_names.size() == s.materials.size(), "material names");
  for (std::size_t i = 0; i < n; ++i) {
    const RgTriangle& t = s.triangles[i];
    require(finite3(t.v0) && finite3(t.v1) && finite3(t.v2), "vertex not finite");
    const glm::vec3 a(t.v0[0], t.v0[1], t.v0[2]), b(t.v1[0], t.v1[1], t.v1[2]),
        c(t.v2[0], t.v2[1], t.v2[2]);
    const float area2 = glm::length(glm::cross(b - a, c - a));
    require(std::isfinite(area2) && area2 > 0.0f, "triangle area zero or not finite");
    require(
        s.tri_material[i] >= 0 && static_cast<std::size_t>(s.tri_material[i]) < s.materials.size(),
        "material index");
    require(
        s.tri_object[i] >= 0 && static_cast<std::size_t>(s.tri_object[i]) < s.object_names.size(),
        "object index");
  }
  for (const RgMaterial& m : s.materials) {
    require(finite3(m.color) && finite3(m.emission), "material colour not finite");
    for (int c = 0; c < 3; ++c) {
      require(m.color[c] >= 0.0f && m.color[c] <= 1.0f, "colour outside [0, 1]");
      require(m.emission[c] >= 0.0f, "negative emission");
    }
    require(m.type != RG_MAT_GLASS || (std::isfinite(m.ior) && m.ior > 1.0f), "glass IOR");
  }
  require(s.num_emissive_triangles() > 0, "no emitter");
  require(s.settings.width >= 1 && s.settings.height >= 1, "resolution");
  const RgCamera cam = rg::make_camera(s.camera, s.settings.width, s.settings.height);
  require(finite3(cam.eye) && finite3(cam.forward) && finite3(cam.right) && finite3(cam.up),
          "camera not finite");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view in(reinterpret_cast<const char*>(data), size);
  rg::test::MemoryFiles files;
  const char* names[] = {"scene.json", "scene.obj", "scene.mtl", "mesh.ply",
                         "scene.gltf", "scene.bin", "scene.xml"};
  constexpr int kParts = 7;
  std::size_t start = 0;
  for (int i = 0; i < kParts; ++i) {
    const std::size_t end = i < kParts - 1 ? in.find(kSeparator, start) : std::string_view::npos;
    files.files[names[i]] = std::string(in.substr(start, end - start));
    if (end == std::string_view::npos) break;
    start = end + 1;
  }
  for (const char* entry : {"scene.json", "scene.gltf", "scene.xml"}) {
    const auto it = files.files.find(entry);
    if (it == files.files.end() || (it->first != "scene.json" && it->second.empty())) continue;
    try {
      check_scene(rg::load_scene_from(files, entry));
    } catch (const rg::Error&) {
      // A refused input: the expected outcome for most of them.
    }
  }
  return 0;
}
