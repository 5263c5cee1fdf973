// The scene formats beside the single OBJ: a scene JSON of several shapes with
// transforms and materials, PLY meshes (ASCII, binary little and big endian) and glTF
// 2.0 (.gltf with its .bin, and .glb): what each loads, checked vertex by vertex, and
// each kind of bad input refused with the file, the line or object, and the reason.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstring>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "host/base/error.h"
#include "host/scene/scene.h"
#include "tests/memory_files.h"
#include "tests/test_scenes.h"

namespace rg {
namespace {

using ::testing::HasSubstr;
using json = nlohmann::json;

const char* kCamera =
    R"("camera": {"eye": [0, 0, -3], "look_at": [0, 0, 0], "up": [0, 1, 0], "fov_y": 60})";
// A unit quad in z = 0 as one OBJ polygon, with a lamp material.
const char* kQuadObj = "mtllib q.mtl\nusemtl lamp\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n";
const char* kQuadMtl = "newmtl lamp\nKd 0.5 0.5 0.5\nKe 1 1 1\n";

std::string error_of(const test::MemoryFiles& f, const std::string& path,
                     const LoadOptions& options = {}) {
  try {
    load_scene_from(f, path, options);
  } catch (const Error& e) {
    return e.what();
  }
  return "(loaded)";
}

glm::vec3 normal(const Scene& s, std::size_t t) {
  const RgTriangle& r = s.triangles[t];
  const glm::vec3 a(r.v0[0], r.v0[1], r.v0[2]), b(r.v1[0], r.v1[1], r.v1[2]),
      c(r.v2[0], r.v2[1], r.v2[2]);
  return glm::normalize(glm::cross(b - a, c - a));
}
bool has_vertex(const Scene& s, glm::vec3 p) {
  for (const RgTriangle& t : s.triangles)
    for (const float* v : {t.v0, t.v1, t.v2})
      if (glm::length(glm::vec3(v[0], v[1], v[2]) - p) < 1e-5f) return true;
  return false;
}

test::MemoryFiles shapes_scene(const std::string& shapes) {
  test::MemoryFiles f;
  f.files["s.json"] = std::string("{\"shapes\": ") + shapes + ", " + kCamera + "}";
  f.files["q.obj"] = kQuadObj;
  f.files["q.mtl"] = kQuadMtl;
  return f;
}

// --- several shapes ----------------------------------------------------------------

TEST(SceneShapes, TransformsApplyInTheOrderListed) {
  // Scale by 2 then move by +1 in x: (1, 0, 0) goes to (3, 0, 0); the other order to (4, 0, 0).
  const Scene a = load_scene_from(
      shapes_scene(R"([{"file": "q.obj", "transform": [{"scale": 2}, {"translate": [1, 0, 0]}]}])"),
      "s.json");
  EXPECT_TRUE(has_vertex(a, {3, 0, 0}));
  EXPECT_TRUE(has_vertex(a, {1, 2, 0}));
  const Scene b = load_scene_from(
      shapes_scene(R"([{"file": "q.obj", "transform": [{"translate": [1, 0, 0]}, {"scale": 2}]}])"),
      "s.json");
  EXPECT_TRUE(has_vertex(b, {4, 0, 0}));
  EXPECT_TRUE(has_vertex(b, {2, 2, 0}));
}

TEST(SceneShapes, RotateAndMatrixPlaceTheMesh) {
  // 90 degrees about +z takes +x to +y; the matrix (row by row) moves by (0, 0, 5).
  const Scene s = load_scene_from(
      shapes_scene(
          R"([{"file": "q.obj", "transform": [{"rotate": {"axis": [0, 0, 2], "degrees": 90}},
        {"matrix": [1, 0, 0, 0,  0, 1, 0, 0,  0, 0, 1, 5,  0, 0, 0, 1]}]}])"),
      "s.json");
  EXPECT_TRUE(has_vertex(s, {0, 1, 5}));
  EXPECT_TRUE(has_vertex(s, {-1, 1, 5}));
  EXPECT_TRUE(has_vertex(s, {0, 0, 5}));
}

TEST(SceneShapes, EachShapeKeepsItsMaterialOrTakesTheOverride) {
  const Scene s = load_scene_from(shapes_scene(R"([{"file": "q.obj"},
      {"file": "q.obj", "transform": [{"translate": [0, 0, 1]}],
       "material": {"type": "mirror", "color": [0.9, 0.8, 0.7]}},
      {"file": "q.obj", "transform": [{"translate": [0, 0, 2]}],
       "material": {"type": "glass", "ior": 1.33}}])"),
                                  "s.json");
  ASSERT_EQ(s.triangles.size(), 6u);
  const RgMaterial& own = s.materials[s.tri_material[0]];
  EXPECT_EQ(own.type, RG_MAT_DIFFUSE);
  EXPECT_FLOAT_EQ(own.emission[0], 1.0f);
  const RgMaterial& mirror = s.materials[s.tri_material[2]];
  EXPECT_EQ(mirror.type, RG_MAT_MIRROR);
  EXPECT_FLOAT_EQ(mirror.color[1], 0.8f);
  EXPECT_FLOAT_EQ(mirror.emission[0], 0.0f);
  const RgMaterial& glass = s.materials[s.tri_material[4]];
  EXPECT_EQ(glass.type, RG_MAT_GLASS);
  EXPECT_FLOAT_EQ(glass.ior, 1.33f);
  EXPECT_FLOAT_EQ(glass.color[2], 1.0f);
  EXPECT_EQ(s.object_names.size(), 3u);
}

// With its material given by the shape, an OBJ's own libraries are not read, and a
// missing one is no warning.
TEST(SceneShapes, AnOverriddenObjReadsNoMaterialLibrary) {
  test::MemoryFiles f = shapes_scene(R"([{"file": "q.obj", "material": {"type": "lambert",
      "color": [0.2, 0.3, 0.4], "emission": [2, 2, 2]}}])");
  f.files.erase("q.mtl");
  const Scene s = load_scene_from(f, "s.json");
  EXPECT_TRUE(s.warnings.empty()) << s.warnings[0];
  EXPECT_FLOAT_EQ(s.materials[s.tri_material[0]].color[2], 0.4f);
}

TEST(SceneShapes, ErrorsNameTheShapeByIndexAndFile) {
  EXPECT_THAT(error_of(shapes_scene(R"([{"file": "q.obj"}, {"file": "gone.ply"}])"), "s.json"),
              HasSubstr("s.json: shapes[1].file: gone.ply: no such file"));
  EXPECT_THAT(error_of(shapes_scene(R"([{"file": "q.obj"}, {"file": "q.stl"}])"), "s.json"),
              HasSubstr("s.json: shapes[1] (q.stl): unknown mesh format '.stl'"));
  EXPECT_THAT(
      error_of(shapes_scene(R"([{"file": "q.obj", "material": {"type": "plastic"}}])"), "s.json"),
      HasSubstr("shapes[0].material.type: unknown type \"plastic\""));
  EXPECT_THAT(error_of(shapes_scene(R"([{"file": "q.obj", "material": {"type": "lambert",
                       "color": [1.5, 0, 0]}}])"),
                       "s.json"),
              HasSubstr("shapes[0].material: colour above 1"));
  EXPECT_THAT(error_of(shapes_scene(R"([{"file": "q.obj", "transform":
                       [{"matrix": [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,1,1]}]}])"),
                       "s.json"),
              HasSubstr("shapes[0].transform[0].matrix: its last row must be 0 0 0 1"));
  EXPECT_THAT(error_of(shapes_scene(R"([{"file": "q.obj", "transform": {"scale": 2}}])"), "s.json"),
              HasSubstr("shapes[0].transform: must be a list of operations"));
  test::MemoryFiles both = shapes_scene(R"([{"file": "q.obj"}])");
  both.files["s.json"] = std::string(R"({"obj": "q.obj", "shapes": [], )") + kCamera + "}";
  EXPECT_THAT(error_of(both, "s.json"), HasSubstr("either \"obj\" or \"shapes\""));
  // A mesh's own error comes after the shape it belongs to.
  test::MemoryFiles bad = shapes_scene(R"([{"file": "q.obj"}, {"file": "b.obj"}])");
  bad.files["b.obj"] = "v 0 0 0\nf 1 2 3\n";
  EXPECT_THAT(error_of(bad, "s.json"), HasSubstr("s.json: shapes[1] (b.obj): b.obj:2:"));
}

TEST(SceneShapes, AMeshFileAloneIsRefusedForItsMissingCamera) {
  test::MemoryFiles f = shapes_scene("[]");
  EXPECT_THAT(error_of(f, "q.obj"), HasSubstr("q.obj: a mesh file holds no camera"));
}

// --- PLY ---------------------------------------------------------------------------

std::string ply_header(const std::string& format, int vertices, int faces,
                       const std::string& extra_vertex_props = "") {
  return "ply\nformat " + format + " 1.0\ncomment a quad\nelement vertex " +
         std::to_string(vertices) + "\nproperty float x\nproperty float y\nproperty float z\n" +
         extra_vertex_props + "element face " + std::to_string(faces) +
         "\nproperty list uchar int vertex_indices\nend_header\n";
}
const char* kQuadAsciiBody = "0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n";

template <class T>
void put(std::string& out, T v, bool big) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof v);
  if (big) std::reverse(b, b + sizeof v);
  out.append(b, sizeof v);
}
std::string quad_binary(bool big, std::uint32_t last_index = 3) {
  std::string s = ply_header(big ? "binary_big_endian" : "binary_little_endian", 4, 1);
  const float p[12] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
  for (float x : p) put(s, x, big);
  s.push_back(4);
  for (std::int32_t i : {0, 1, 2, static_cast<std::int32_t>(last_index)}) put(s, i, big);
  return s;
}

test::MemoryFiles ply_scene(const std::string& ply, const std::string& material =
                                                        R"(, "material": {"type": "lambert",
    "color": [0.5, 0.5, 0.5], "emission": [1, 1, 1]})") {
  test::MemoryFiles f;
  f.files["s.json"] =
      std::string(R"({"shapes": [{"file": "m.ply")") + material + "}], " + kCamera + "}";
  f.files["m.ply"] = ply;
  return f;
}

TEST(Ply, AsciiAndBothBinaryOrdersGiveTheSameQuad) {
  for (const std::string& ply :
       {ply_header("ascii", 4, 1) + kQuadAsciiBody, quad_binary(false), quad_binary(true)}) {
    const Scene s = load_scene_from(ply_scene(ply), "s.json");
    ASSERT_EQ(s.triangles.size(), 2u);
    EXPECT_TRUE(has_vertex(s, {1, 1, 0}));
    EXPECT_TRUE(has_vertex(s, {0, 1, 0}));
    // Counter-clockwise seen from +z: the front faces +z, as in the file.
    EXPECT_NEAR(normal(s, 0).z, 1.0f, 1e-6f);
    EXPECT_NEAR(normal(s, 1).z, 1.0f, 1e-6f);
    EXPECT_TRUE(s.warnings.empty()) << s.warnings[0];
  }
}

TEST(Ply, NormalsAndColoursAreIgnoredWithOneWarning) {
  const std::string ply =
      ply_header("ascii", 4, 1,
                 "property float nx\nproperty float ny\nproperty float nz\nproperty uchar red\n") +
      "0 0 0 0 0 1 255\n1 0 0 0 0 1 255\n1 1 0 0 0 1 255\n0 1 0 0 0 1 255\n4 0 1 2 3\n";
  const Scene s = load_scene_from(ply_scene(ply), "s.json");
  EXPECT_EQ(s.triangles.size(), 2u);
  ASSERT_EQ(s.warnings.size(), 1u);
  EXPECT_THAT(s.warnings[0], HasSubstr("m.ply: vertex property 'nx', vertex property 'ny'"));
  EXPECT_THAT(error_of(ply_scene(ply), "s.json", {true}), HasSubstr("--strict"));
}

TEST(Ply, WithoutAMaterialTheDefaultIsWarnedAbout) {
  // The default is no emitter, so the scene is refused; the warning came first.
  test::MemoryFiles f = ply_scene(ply_header("ascii", 4, 1) + kQuadAsciiBody, "");
  EXPECT_THAT(error_of(f, "s.json", {true}), HasSubstr("get the default (Lambert, albedo 0.8)"));
}

TEST(Ply, BadFilesNameTheLineOrTheElement) {
  const std::string ascii = ply_header("ascii", 4, 1);  // 10 header lines
  EXPECT_THAT(error_of(ply_scene(ascii + "0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 7\n"), "s.json"),
              HasSubstr("m.ply:15: vertex index 7 out of range (the file has 4 vertices)"));
  EXPECT_THAT(error_of(ply_scene(ascii + "0 0 0\n1 0 0\n1 1 0\n"), "s.json"),
              HasSubstr("m.ply:13: the file ends at vertex 3 of 4 (truncated)"));
  EXPECT_THAT(error_of(ply_scene(ascii + "0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2\n"), "s.json"),
              HasSubstr("m.ply:15: 'vertex_indices' missing"));
  EXPECT_THAT(error_of(ply_scene(ascii + "0 0 0\n1 0 x\n1 1 0\n0 1 0\n4 0 1 2 3\n"), "s.json"),
              HasSubstr("m.ply:12: 'z': 'x' is not a number"));
  std::string cut = quad_binary(false);
  cut.resize(cut.size() - 6);
  EXPECT_THAT(error_of(ply_scene(cut), "s.json"), HasSubstr("m.ply: face[0] (byte"));
  EXPECT_THAT(error_of(ply_scene(cut), "s.json"), HasSubstr("(truncated)"));
  EXPECT_THAT(error_of(ply_scene(quad_binary(true, 9)), "s.json"), HasSubstr("face[0] (byte"));
  EXPECT_THAT(error_of(ply_scene(quad_binary(true, 9)), "s.json"),
              HasSubstr("vertex index 9 out of range"));
  EXPECT_THAT(
      error_of(ply_scene("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n"), "s.json"),
      HasSubstr("the header ends without 'end_header'"));
  EXPECT_THAT(error_of(ply_scene("solid cube\n"), "s.json"), HasSubstr("m.ply:1: not a PLY file"));
  // A count far beyond what the bytes can hold is refused before anything is reserved.
  EXPECT_THAT(error_of(ply_scene(ply_header("binary_little_endian", 2000000000, 1)), "s.json"),
              HasSubstr("declares 2000000000 records but the file is too short"));
  EXPECT_THAT(error_of(ply_scene(ascii + "0 0 0\n1 0 0\n1 1 0\n0 1 0\n2 0 1\n"), "s.json"),
              HasSubstr("m.ply:15: a face of 2 vertices"));
}

TEST(Ply, ConcavePolygonsAreEarClipped) {
  // An L of six vertices: a fan from vertex 0 would cover the notch.
  const std::string ply =
      ply_header("ascii", 6, 1) + "0 0 0\n2 0 0\n2 1 0\n1 1 0\n1 2 0\n0 2 0\n6 0 1 2 3 4 5\n";
  const Scene s = load_scene_from(ply_scene(ply), "s.json");
  ASSERT_EQ(s.triangles.size(), 4u);
  float area = 0.0f;
  for (std::size_t t = 0; t < 4; ++t) {
    const RgTriangle& r = s.triangles[t];
    const glm::vec3 a(r.v0[0], r.v0[1], r.v0[2]), b(r.v1[0], r.v1[1], r.v1[2]),
        c(r.v2[0], r.v2[1], r.v2[2]);
    area += 0.5f * glm::length(glm::cross(b - a, c - a));
    EXPECT_GT(glm::cross(b - a, c - a).z, 0.0f);
  }
  EXPECT_NEAR(area, 3.0f, 1e-5f);
}

// --- glTF --------------------------------------------------------------------------

// A glTF of one quad (two triangles, indexed) in a .bin, its node placed by `node`, with
// material `material` and, when `camera`, a camera node at (0, 0, 3) looking down -z.
struct Gltf {
  json doc;
  std::string bin;
};
Gltf quad_gltf(const json& material, const json& node = json::object(), int mode = 4) {
  Gltf g;
  const float p[12] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
  g.bin.assign(reinterpret_cast<const char*>(p), sizeof p);
  const std::uint16_t idx[6] = {0, 1, 2, 0, 2, 3};
  g.bin.append(reinterpret_cast<const char*>(idx), sizeof idx);
  json mesh_node = node;
  mesh_node["mesh"] = 0;
  g.doc = {
      {"asset", {{"version", "2.0"}}},
      {"scene", 0},
      {"scenes", {{{"nodes", {0, 1}}}}},
      {"nodes", {mesh_node, {{"camera", 0}, {"translation", {0, 0, 3}}}}},
      {"cameras",
       {{{"type", "perspective"},
         {"perspective", {{"yfov", 0.5}, {"znear", 0.1}, {"aspectRatio", 2.0}}}}}},
      {"meshes",
       {{{"name", "quad"},
         {"primitives",
          {{{"attributes", {{"POSITION", 0}}},
            {"indices", 1},
            {"material", 0},
            {"mode", mode}}}}}}},
      {"materials", {material}},
      {"accessors",
       {{{"bufferView", 0},
         {"componentType", 5126},
         {"count", 4},
         {"type", "VEC3"},
         {"min", {0, 0, 0}},
         {"max", {1, 1, 0}}},
        {{"bufferView", 1}, {"componentType", 5123}, {"count", 6}, {"type", "SCALAR"}}}},
      {"bufferViews",
       {{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", 48}},
        {{"buffer", 0}, {"byteOffset", 48}, {"byteLength", 12}}}},
      {"buffers", {{{"uri", "q.bin"}, {"byteLength", 60}}}},
  };
  return g;
}
const json kLamp = {
    {"name", "lamp"},
    {"pbrMetallicRoughness",
     {{"baseColorFactor", {0.5, 0.6, 0.7, 1}}, {"metallicFactor", 0}, {"roughnessFactor", 1}}},
    {"emissiveFactor", {1, 0.5, 0.25}},
    {"extensions", {{"KHR_materials_emissive_strength", {{"emissiveStrength", 4}}}}}};

test::MemoryFiles gltf_files(const Gltf& g) {
  test::MemoryFiles f;
  f.files["q.gltf"] = g.doc.dump();
  f.files["q.bin"] = g.bin;
  return f;
}

std::string glb_of(const Gltf& g) {
  json doc = g.doc;
  doc["buffers"][0].erase("uri");
  std::string js = doc.dump();
  while (js.size() % 4) js.push_back(' ');
  std::string bin = g.bin;
  while (bin.size() % 4) bin.push_back('\0');
  std::string out = "glTF";
  put<std::uint32_t>(out, 2, false);
  put<std::uint32_t>(out, static_cast<std::uint32_t>(12 + 8 + js.size() + 8 + bin.size()), false);
  put<std::uint32_t>(out, static_cast<std::uint32_t>(js.size()), false);
  out += "JSON" + js;
  put<std::uint32_t>(out, static_cast<std::uint32_t>(bin.size()), false);
  out += std::string("BIN\0", 4) + bin;
  return out;
}

TEST(Gltf, QuadCameraAndEmitterLoad) {
  const Scene s = load_scene_from(gltf_files(quad_gltf(kLamp)), "q.gltf");
  ASSERT_EQ(s.triangles.size(), 2u);
  const RgMaterial& m = s.materials[s.tri_material[0]];
  EXPECT_EQ(m.type, RG_MAT_DIFFUSE);
  EXPECT_FLOAT_EQ(m.color[1], 0.6f);
  EXPECT_FLOAT_EQ(m.emission[0], 4.0f);  // emissive factor x emissive strength
  EXPECT_FLOAT_EQ(m.emission[2], 1.0f);
  EXPECT_EQ(s.material_names[s.tri_material[0]], "lamp");
  EXPECT_NEAR(s.camera.eye.z, 3.0f, 1e-6f);
  EXPECT_NEAR(s.camera.look_at.z, 2.0f, 1e-6f);
  EXPECT_NEAR(s.camera.up.y, 1.0f, 1e-6f);
  EXPECT_NEAR(s.camera.fov_y_deg, 0.5f * 180.0f / 3.14159265f, 1e-4f);
  EXPECT_EQ(s.settings.width, 512);  // aspect ratio 2 at the default height 256
  EXPECT_EQ(s.settings.height, 256);
  EXPECT_TRUE(s.warnings.empty()) << s.warnings[0];
}

TEST(Gltf, GlbGivesTheSameScene) {
  const Gltf g = quad_gltf(kLamp);
  test::MemoryFiles f;
  f.files["q.glb"] = glb_of(g);
  const Scene a = load_scene_from(f, "q.glb");
  const Scene b = load_scene_from(gltf_files(g), "q.gltf");
  ASSERT_EQ(a.triangles.size(), b.triangles.size());
  for (std::size_t t = 0; t < a.triangles.size(); ++t)
    EXPECT_EQ(std::memcmp(&a.triangles[t], &b.triangles[t], sizeof(RgTriangle)), 0);
}

TEST(Gltf, NodeTransformsApplyAndAMirroringOneKeepsTheFrontFace) {
  json node = {{"translation", {0, 0, -1}}, {"scale", {-2, 1, 1}}};
  const Scene s = load_scene_from(gltf_files(quad_gltf(kLamp, node)), "q.gltf");
  EXPECT_TRUE(has_vertex(s, {-2, 1, -1}));
  // The file's quad faces +z; mirrored in x it still faces +z (glTF reverses the winding).
  EXPECT_NEAR(normal(s, 0).z, 1.0f, 1e-6f);
  // A child inherits its parent's transform.
  Gltf g = quad_gltf(kLamp);
  g.doc["nodes"][0].erase("mesh");
  g.doc["nodes"][0]["translation"] = {10, 0, 0};
  g.doc["nodes"][0]["children"] = {2};
  g.doc["nodes"].push_back({{"mesh", 0}, {"translation", {0, 5, 0}}});
  const Scene c = load_scene_from(gltf_files(g), "q.gltf");
  EXPECT_TRUE(has_vertex(c, {11, 6, 0}));
}

TEST(Gltf, MaterialsMapOntoMirrorGlassAndLambertWithWarnings) {
  Gltf g = quad_gltf(kLamp);
  g.doc["meshes"][0]["primitives"].push_back(g.doc["meshes"][0]["primitives"][0]);
  g.doc["meshes"][0]["primitives"].push_back(g.doc["meshes"][0]["primitives"][0]);
  g.doc["meshes"][0]["primitives"].push_back(g.doc["meshes"][0]["primitives"][0]);
  g.doc["meshes"][0]["primitives"][1]["material"] = 1;
  g.doc["meshes"][0]["primitives"][2]["material"] = 2;
  g.doc["meshes"][0]["primitives"][3]["material"] = 3;
  g.doc["materials"].push_back(
      {{"name", "chrome"},
       {"pbrMetallicRoughness",
        {{"baseColorFactor", {0.9, 0.9, 0.9, 1}}, {"roughnessFactor", 0}}}});
  g.doc["materials"].push_back(
      {{"name", "water"},
       {"pbrMetallicRoughness", {{"metallicFactor", 0}, {"roughnessFactor", 0}}},
       {"extensions",
        {{"KHR_materials_transmission", {{"transmissionFactor", 1}}},
         {"KHR_materials_ior", {{"ior", 1.33}}}}}});
  g.doc["materials"].push_back({{"name", "blender default"},
                                {"pbrMetallicRoughness",
                                 {{"baseColorFactor", {0.8, 0.8, 0.8, 1}},
                                  {"metallicFactor", 0},
                                  {"roughnessFactor", 0.5},
                                  {"baseColorTexture", {{"index", 0}}}}}});
  g.doc["textures"] = {{{"source", 0}}};
  g.doc["images"] = {{{"uri", "wood.png"}}};
  const Scene s = load_scene_from(gltf_files(g), "q.gltf");
  ASSERT_EQ(s.triangles.size(), 8u);
  EXPECT_EQ(s.materials[s.tri_material[2]].type, RG_MAT_MIRROR);  // metallic defaults to 1
  EXPECT_FLOAT_EQ(s.materials[s.tri_material[2]].color[0], 0.9f);
  EXPECT_EQ(s.materials[s.tri_material[4]].type, RG_MAT_GLASS);
  EXPECT_FLOAT_EQ(s.materials[s.tri_material[4]].ior, 1.33f);
  EXPECT_EQ(s.materials[s.tri_material[6]].type, RG_MAT_DIFFUSE);
  std::string all;
  for (const std::string& w : s.warnings) all += w + "\n";
  EXPECT_THAT(all, HasSubstr("material 3 'blender default': metallic 0.000000, roughness 0.500000 "
                             "rendered as Lambertian"));
  EXPECT_THAT(all, HasSubstr("material 3 'blender default': base colour texture replaced by its "
                             "factor"));
  EXPECT_EQ(s.warnings.size(), 2u) << all;
  EXPECT_THAT(error_of(gltf_files(g), "q.gltf", {true}), HasSubstr("--strict"));
}

TEST(Gltf, BadFilesNameTheObjectAndTheReason) {
  test::MemoryFiles no_bin = gltf_files(quad_gltf(kLamp));
  no_bin.files.erase("q.bin");
  EXPECT_THAT(error_of(no_bin, "q.gltf"), HasSubstr("q.gltf: glTF: "));
  EXPECT_THAT(error_of(no_bin, "q.gltf"), HasSubstr("q.bin"));

  Gltf past = quad_gltf(kLamp);
  past.doc["bufferViews"][1]["byteOffset"] = 52;
  EXPECT_THAT(error_of(gltf_files(past), "q.gltf"),
              HasSubstr("buffer view 1: bytes 52 to 64 are past the end of buffer 0 (60 bytes)"));

  Gltf long_accessor = quad_gltf(kLamp);
  long_accessor.doc["accessors"][0]["count"] = 5;
  EXPECT_THAT(error_of(gltf_files(long_accessor), "q.gltf"),
              HasSubstr("accessor 0: 5 elements from byte 0 run past the end of buffer view 0"));

  EXPECT_THAT(error_of(gltf_files(quad_gltf(kLamp, json::object(), 1)), "q.gltf"),
              HasSubstr("q.gltf: mesh 0 'quad' primitive 0: mode 1 is not triangles"));

  Gltf bad_index = quad_gltf(kLamp);
  bad_index.bin[48 + 10] = 4;  // the last index: 3 -> 4
  EXPECT_THAT(error_of(gltf_files(bad_index), "q.gltf"),
              HasSubstr("index 4 (element 5) out of range (4 vertices)"));

  Gltf cycle = quad_gltf(kLamp);
  cycle.doc["nodes"][0]["children"] = {0};
  EXPECT_THAT(error_of(gltf_files(cycle), "q.gltf"), HasSubstr("the node hierarchy has a cycle"));

  Gltf no_camera = quad_gltf(kLamp);
  no_camera.doc["scenes"][0]["nodes"] = {0};
  EXPECT_THAT(error_of(gltf_files(no_camera), "q.gltf"), HasSubstr("no perspective camera"));

  test::MemoryFiles junk;
  junk.files["q.gltf"] = "{\"asset\": ";
  EXPECT_THAT(error_of(junk, "q.gltf"), HasSubstr("q.gltf: glTF: "));
}

TEST(Gltf, AShapeOfAJsonSceneGivesItsCameraThroughTheShapesTransform) {
  test::MemoryFiles f = gltf_files(quad_gltf(kLamp));
  f.files["s.json"] =
      R"({"shapes": [{"file": "q.gltf", "transform": [{"translate": [0, 0, 10]}]}]})";
  const Scene s = load_scene_from(f, "s.json");
  EXPECT_NEAR(s.camera.eye.z, 13.0f, 1e-5f);
  EXPECT_TRUE(has_vertex(s, {1, 1, 10}));
  EXPECT_EQ(s.settings.width, 512);
  // A camera in the JSON wins over the file's.
  f.files["s.json"] = std::string(R"({"shapes": [{"file": "q.gltf"}], )") + kCamera + "}";
  EXPECT_NEAR(load_scene_from(f, "s.json").camera.eye.z, -3.0f, 1e-6f);
}

// --- the Cornell scenes in every format ---------------------------------------------

// A triangle with what its material makes of it, comparable across formats (which
// order and name materials differently).
using Key = std::array<float, 17>;
std::vector<Key> triangle_keys(const Scene& s) {
  std::vector<Key> keys;
  for (std::size_t t = 0; t < s.triangles.size(); ++t) {
    const RgTriangle& r = s.triangles[t];
    const RgMaterial& m = s.materials[s.tri_material[t]];
    keys.push_back({r.v0[0], r.v0[1], r.v0[2], r.v1[0], r.v1[1], r.v1[2], r.v2[0], r.v2[1], r.v2[2],
                    static_cast<float>(m.type), m.color[0], m.color[1], m.color[2], m.emission[0],
                    m.emission[1], m.emission[2], m.ior});
  }
  std::sort(keys.begin(), keys.end());
  return keys;
}

void expect_same_scene(const Scene& a, const Scene& b) {
  EXPECT_EQ(triangle_keys(a), triangle_keys(b)) << a.source << " vs " << b.source;
  EXPECT_NEAR(glm::length(a.camera.eye - b.camera.eye), 0.0f, 1e-3f);
  EXPECT_NEAR(glm::length(glm::normalize(a.camera.look_at - a.camera.eye) -
                          glm::normalize(b.camera.look_at - b.camera.eye)),
              0.0f, 1e-6f);
  EXPECT_NEAR(glm::length(a.camera.up - b.camera.up), 0.0f, 1e-6f);
  EXPECT_NEAR(a.camera.fov_y_deg, b.camera.fov_y_deg, 1e-4f);
  EXPECT_EQ(a.settings.width, b.settings.width);
  EXPECT_EQ(a.settings.height, b.settings.height);
  EXPECT_TRUE(b.warnings.empty()) << b.source << ": " << b.warnings[0];
}

// scenes/generate_formats.py writes them from the OBJs; the loaders must give back the
// same triangles (vertices, winding, materials), camera and resolution, so that the
// three render the same image.
TEST(SceneFormats, CornellBoxIsTheSameSceneAsObjGltfAndMitsuba) {
  const Scene obj = load_scene(test::source_path("scenes/cornell-box"));
  expect_same_scene(obj, load_scene(test::source_path("scenes/cornell-box-gltf/cornell-box.gltf")));
  expect_same_scene(obj, load_scene(test::source_path("scenes/cornell-box-mitsuba/scene.xml")));
}

TEST(SceneFormats, CornellCausticsIsTheSameSceneAsObjAndGlb) {
  const Scene obj = load_scene(test::source_path("scenes/cornell-caustics"));
  const Scene glb =
      load_scene(test::source_path("scenes/cornell-caustics-glb/cornell-caustics.glb"));
  expect_same_scene(obj, glb);
  std::size_t mirror = 0, glass = 0;
  for (int m : glb.tri_material) {
    mirror += glb.materials[m].type == RG_MAT_MIRROR;
    glass += glb.materials[m].type == RG_MAT_GLASS;
  }
  EXPECT_EQ(mirror, 20480u);
  EXPECT_EQ(glass, 20480u);
}

}  // namespace
}  // namespace rg
