// The scene loader on inputs the fuzz target (tests/fuzz/scene_fuzz.cpp) found or
// aimed at: each must be refused with an rg::Error that names the file, never crash;
// and on what other tools write (material names with spaces, no or unknown materials,
// byte-order marks, UTF-16), which loads with a warning, or under --strict is refused.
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

std::string load_error_with(const test::MemoryFiles& f, const LoadOptions& options) {
  try {
    load_scene_from(f, "s.json", options);
  } catch (const Error& e) {
    return e.what();
  }
  return "(loaded)";
}

std::string load_error(const test::MemoryFiles& f) {
  return load_error_with(f, {});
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

const char* kTri = "v -1 -1 0\nv 1 -1 0\nv 1 1 0\nf 1 2 3\n";

std::string joined_warnings(const Scene& s) {
  std::string all;
  for (const std::string& w : s.warnings) all += w + "\n";
  return all;
}

// The fuzz target found an up vector whose float overflowed: the camera frame the
// stages use was not finite. Out-of-float-range vectors and frames that overflow are
// refused.
TEST(SceneLoader, CameraBeyondFloatRangeIsAnError) {
  const std::string huge = "9" + std::string(110, '9');
  EXPECT_THAT(
      load_error(files(R"({"obj": "s.obj", "camera": {"eye": [0, 0, -3], "look_at": [0, 0, 0],)"
                       R"( "up": [0, 1, )" +
                           huge + R"(], "fov_y": 60}})",
                       kTri)),
      HasSubstr("s.json: camera.up[2]: is out of range for a float"));
  EXPECT_THAT(
      load_error(files(R"({"obj": "s.obj", "camera": {"eye": [0, 0, -3e38], "look_at": [0, 0, )"
                       R"(3e38], "up": [0, 1, 0], "fov_y": 60}})",
                       kTri)),
      HasSubstr("s.json: camera: eye, look_at and up give no finite view frame"));
}

// 3ds Max and others write names with spaces; the name is the rest of the line, trimmed.
TEST(SceneLoader, MaterialNamesAreTheRestOfTheLine) {
  test::MemoryFiles f;
  f.files["s.json"] = kJson;
  f.files["s.obj"] = std::string("mtllib s.mtl\nusemtl   my  lamp \t\n") + kTri;
  f.files["s.mtl"] = "newmtl my  lamp   \nKe 1 1 1\n";
  const Scene s = load_scene_from(f, "s.json");
  ASSERT_EQ(s.material_names.size(), 1u);
  EXPECT_EQ(s.material_names[0], "my  lamp");
  EXPECT_GT(s.materials[0].emission[0], 0.0f);
  EXPECT_EQ(s.warnings.size(), 0u) << joined_warnings(s);
}

// Faces with no `usemtl`, with an unknown name, or whose library is missing get the
// default material (Lambert, 0.8), one warning per cause with its line and face count;
// --strict refuses each; a scene with no emitter left stays an error.
TEST(SceneLoader, DefaultMaterialWhereNoneIsKnown) {
  test::MemoryFiles f;
  f.files["s.json"] = kJson;
  f.files["s.obj"] = std::string(kTri) + "f 1 2 3\nmtllib s.mtl\nmtllib gone.mtl\nusemtl lamp\n" +
                     "f 1 2 3\nusemtl nothere\nf 1 2 3\nf 1 2 3\nf 1 2 3\n";
  f.files["s.mtl"] = kMtl;
  const Scene s = load_scene_from(f, "s.json");
  ASSERT_EQ(s.triangles.size(), 6u);
  ASSERT_EQ(s.materials.size(), 2u);
  const int def = s.material_names[0] == "default" ? 0 : 1;
  EXPECT_EQ(s.material_names[def], "default");
  EXPECT_EQ(s.materials[def].type, RG_MAT_DIFFUSE);
  for (int c = 0; c < 3; ++c) EXPECT_FLOAT_EQ(s.materials[def].color[c], 0.8f);
  std::size_t on_default = 0;
  for (int m : s.tri_material) on_default += m == def;
  EXPECT_EQ(on_default, 5u);
  const std::string w = joined_warnings(s);
  EXPECT_THAT(w, HasSubstr("s.obj:4: 2 faces before any 'usemtl' get the default material"));
  EXPECT_THAT(w, HasSubstr("s.obj:7: mtllib: gone.mtl: no such file (its materials are unknown)"));
  EXPECT_THAT(w, HasSubstr("s.obj:10: usemtl 'nothere': no such material in the mtllib file(s) "
                           "(mtllib 'gone.mtl' could not be read); its 3 faces get the default"));
  EXPECT_THAT(load_error_with(f, LoadOptions{.strict = true}),
              HasSubstr("s.obj:7: mtllib: gone.mtl: no such file"));
  f.files["s.mtl"] = "newmtl lamp\nKd 0.5 0.5 0.5\n";
  EXPECT_THAT(load_error(f), HasSubstr("scene has no emitter"));
}

// Empty names are names (a warning each), and a second definition of a name loses.
TEST(SceneLoader, EmptyAndRepeatedMaterialNamesWarn) {
  test::MemoryFiles f;
  f.files["s.json"] = kJson;
  f.files["s.obj"] = std::string("mtllib s.mtl\nusemtl\n") + kTri + "usemtl lamp\nf 1 2 3\n";
  f.files["s.mtl"] = "newmtl\nKd 0.2 0.2 0.2\nnewmtl lamp\nKe 1 1 1\nnewmtl lamp\nKe 2 2 2\n";
  const Scene s = load_scene_from(f, "s.json");
  ASSERT_EQ(s.materials.size(), 2u);
  EXPECT_FLOAT_EQ(s.materials[0].color[0], 0.2f);
  EXPECT_FLOAT_EQ(s.materials[1].emission[0], 1.0f);  // the first 'lamp'
  const std::string w = joined_warnings(s);
  EXPECT_THAT(w, HasSubstr("s.mtl:1: 'newmtl' without a name"));
  EXPECT_THAT(w, HasSubstr("s.obj:2: 'usemtl' without a name: it names the material whose"));
  EXPECT_THAT(w, HasSubstr("s.mtl:5: material 'lamp' is defined again; the first, s.mtl:3"));
}

std::string utf16(const std::string& text, bool big_endian, bool mark) {
  std::string out = mark ? (big_endian ? "\xfe\xff" : "\xff\xfe") : "";
  for (char c : text) out += big_endian ? std::string{'\0', c} : std::string{c, '\0'};
  return out;
}

// A UTF-8 byte-order mark is skipped; UTF-16 in either order, with or without a mark,
// is read with a warning (refused under --strict); malformed UTF-16 is refused.
TEST(SceneLoader, ByteOrderMarksAndUtf16) {
  test::MemoryFiles f = files(std::string("\xef\xbb\xbf") + kJson, kTri);
  f.files["s.obj"] = "\xef\xbb\xbf" + f.files["s.obj"];
  EXPECT_EQ(load_scene_from(f, "s.json").warnings.size(), 0u);
  for (bool be : {false, true})
    for (bool mark : {false, true}) {
      test::MemoryFiles g = files(kJson, kTri);
      g.files["s.obj"] = utf16(g.files["s.obj"], be, mark);
      const Scene s = load_scene_from(g, "s.json");
      EXPECT_EQ(s.triangles.size(), 1u);
      EXPECT_THAT(joined_warnings(s),
                  HasSubstr(std::string("s.obj: UTF-16 (") + (be ? "big" : "little") +
                            "-endian) text read as UTF-8"));
      EXPECT_THAT(load_error_with(g, LoadOptions{.strict = true}), HasSubstr("UTF-16"));
    }
  test::MemoryFiles odd = files(kJson, kTri);
  odd.files["s.obj"] = utf16(odd.files["s.obj"], true, true) + "x";
  EXPECT_THAT(load_error(odd), HasSubstr("s.obj: UTF-16 (big-endian) text of an odd number"));
  test::MemoryFiles lone = files(kJson, kTri);
  lone.files["s.obj"] = utf16(lone.files["s.obj"], false, true) + std::string("\x00\xdc", 2);
  EXPECT_THAT(load_error(lone), HasSubstr("s.obj: malformed UTF-16 (little-endian): a lone"));
}

// Numbers as tinyobjloader reads them: forms it would read as another value (a
// hexadecimal 0x10 it reads as 0) or not at all are refused, with the accepted forms.
TEST(SceneLoader, OnlyNumbersTinyobjloaderReadsAlikeAreAccepted) {
  EXPECT_EQ(
      load_scene_from(files(kJson, "v -1 -1 0\nv 1. -1 +0\nv .5 1e0 -0.0E-3\nf 1 2 3\n"), "s.json")
          .triangles.size(),
      1u);
  for (const char* bad : {"0x10", "3.1+e2", "1e", "+", "."})
    EXPECT_THAT(load_error(files(kJson, std::string("v ") + bad + " -1 0\nv 1 -1 0\nv 1 1 0\n")),
                HasSubstr("s.obj:3: malformed vertex coordinate '" + std::string(bad) +
                          "': not a number (numbers are decimal, with an optional exponent"));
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
