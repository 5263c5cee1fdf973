// The scene loader on inputs the fuzz target (tests/fuzz/scene_fuzz.cpp) found or
// aimed at: each must be refused with an rg::Error that names the file, never crash.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

#include "host/base/error.h"
#include "host/scene/scene.h"
#include "tests/test_scenes.h"

namespace rg {
namespace {

using ::testing::HasSubstr;

const char* kJson =
    R"({"obj": "s.obj", "camera": {"eye": [0, 0, -3], "look_at": [0, 0, 0], "up": [0, 1, 0],)"
    R"( "fov_y": 60}})";
const char* kMtl = "newmtl lamp\nKd 0.5 0.5 0.5\nKe 1 1 1\n";

test::MemoryFiles files(const std::string& json, const std::string& obj,
                        const std::string& mtl = kMtl) {
  test::MemoryFiles f;
  f.files["s.json"] = json;
  f.files["s.obj"] = "mtllib s.mtl\nusemtl lamp\n" + obj;
  f.files["s.mtl"] = mtl;
  return f;
}

std::string load_error(const test::MemoryFiles& f) {
  try {
    load_scene_from(f, "s.json");
  } catch (const Error& e) {
    return e.what();
  }
  return "(loaded)";
}

TEST(SceneLoader, ValidTriangleLoads) {
  Scene s = load_scene_from(files(kJson, "v -1 -1 0\nv 1 -1 0\nv 1 1 0\nf 1 2 3\n"), "s.json");
  EXPECT_EQ(s.triangles.size(), 1u);
}

// nlohmann::json throws out_of_range, not parse_error, for a number beyond a double.
TEST(SceneLoader, JsonNumberOverflowIsAnError) {
  std::string json = kJson;
  json.replace(json.find("60"), 2, "1e400");
  EXPECT_THAT(load_error(files(json, "")), HasSubstr("s.json: invalid JSON: number overflow"));
}

// A double that is finite but beyond a float became an infinite vertex.
TEST(SceneLoader, CoordinateBeyondFloatRangeIsAnError) {
  EXPECT_THAT(load_error(files(kJson, "v -1 -1 0\nv 1 -1 5e89\nv 1 1 0\nf 1 2 3\n")),
              HasSubstr("s.obj:4: vertex coordinate '5e89' is out of range for a float"));
  EXPECT_THAT(load_error(files(kJson, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
                               "newmtl lamp\nKe 1e39 1 1\n")),
              HasSubstr("s.mtl:2: colour component '1e39' is out of range for a float"));
}

// Finite coordinates whose cross product overflows: the area would be infinite.
TEST(SceneLoader, TriangleAreaOverflowIsAnError) {
  EXPECT_THAT(load_error(files(kJson, "v -1e30 -1e30 0\nv 1e30 -1e30 0\nv 1e30 1e30 0\nf 1 2 3\n")),
              HasSubstr("s.obj: object '': a triangle's area overflows a float"));
}

// tinyobjloader splits tokens at spaces and tabs only and ends lines at a lone CR: a
// vertical tab made it skip a vertex the checks had counted, and the loader then read
// past the end of the vertex array (ASan: heap-buffer-overflow).
TEST(SceneLoader, ControlCharactersAreAnError) {
  EXPECT_THAT(load_error(files(kJson, "v -1 -1 0\nv 1 -1 0\nv\v1 1 0\nf 1 2 3\n")),
              HasSubstr("s.obj:5: control character 0x0b"));
  EXPECT_THAT(load_error(files(kJson, "v -1 -1 0\nv 1 -1 0\n# \rv 1 1 0\nf 1 2 3\n")),
              HasSubstr("s.obj:5: control character 0x0d"));
  EXPECT_THAT(load_error(files(kJson, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
                               std::string("newmtl lamp\nKe 1 1 1\n\0x\n", 24))),
              HasSubstr("s.mtl:3: control character 0x00"));
}

// CRLF line endings stay accepted.
TEST(SceneLoader, CrlfLinesLoad) {
  Scene s = load_scene_from(files(kJson, "v -1 -1 0\r\nv 1 -1 0\r\nv 1 1 0\r\nf 1 2 3\r\n",
                                  "newmtl lamp\r\nKe 1 1 1\r\n"),
                            "s.json");
  EXPECT_EQ(s.triangles.size(), 1u);
}

}  // namespace
}  // namespace rg
