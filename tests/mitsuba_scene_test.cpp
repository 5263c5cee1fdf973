// The Mitsuba 3 XML loader (host/scene/mitsuba_scene.cpp) on small scenes in memory:
// what it reads (camera, film, BSDFs, emitters, built-in shapes, mesh files,
// transforms, $name defaults) against hand-computed values, and what it refuses, each
// refusal an rg::Error naming the file, the line and the element.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <glm/glm.hpp>
#include <string>

#include "host/base/error.h"
#include "host/scene/scene.h"
#include "tests/memory_files.h"

namespace rg {
namespace {

using ::testing::HasSubstr;

// Line 1 the <scene>, line 2 the sensor (with `sensor` inside it), line 3 a lamp (the
// square [-1,1]^2 at z = 0, radiance 1, facing +z): `body` starts on line 4.
std::string xml(const std::string& body, const std::string& sensor = "") {
  return "<scene version=\"3.0.0\">\n"
         "<sensor type=\"perspective\">" +
         sensor +
         "<transform name=\"to_world\"><lookat origin=\"0 0 5\" target=\"0 0 0\" up=\"0 1 0\"/>"
         "</transform></sensor>\n"
         "<shape type=\"rectangle\"><emitter type=\"area\"/></shape>\n" +
         body + "</scene>\n";
}

test::MemoryFiles files_with(const std::string& text) {
  test::MemoryFiles f;
  f.files["s.xml"] = text;
  return f;
}

Scene load(const std::string& text, const LoadOptions& options = {}) {
  return load_scene_from(files_with(text), "s.xml", options);
}

std::string load_error(const test::MemoryFiles& f, const LoadOptions& options = {}) {
  try {
    load_scene_from(f, "s.xml", options);
  } catch (const Error& e) {
    return e.what();
  }
  return "(loaded)";
}

std::string load_error(const std::string& text, const LoadOptions& options = {}) {
  return load_error(files_with(text), options);
}

glm::vec3 vertex(const float* v) {
  return {v[0], v[1], v[2]};
}
glm::vec3 normal(const RgTriangle& t) {
  return glm::normalize(glm::cross(vertex(t.v1) - vertex(t.v0), vertex(t.v2) - vertex(t.v0)));
}
double area(const RgTriangle& t) {
  return 0.5 * glm::length(glm::cross(vertex(t.v1) - vertex(t.v0), vertex(t.v2) - vertex(t.v0)));
}
glm::vec3 centroid(const RgTriangle& t) {
  return (vertex(t.v0) + vertex(t.v1) + vertex(t.v2)) / 3.0f;
}
const RgMaterial& material_of(const Scene& s, std::size_t tri) {
  return s.materials[static_cast<std::size_t>(s.tri_material[tri])];
}

void expect_near(glm::vec3 a, glm::vec3 b, float eps = 1e-5f) {
  EXPECT_NEAR(a.x, b.x, eps);
  EXPECT_NEAR(a.y, b.y, eps);
  EXPECT_NEAR(a.z, b.z, eps);
}

const char* kTwoRectangles = R"(<scene version="3.0.0">
  <sensor type="perspective">
    <float name="fov" value="60"/>
    <transform name="to_world">
      <lookat origin="0, 1, 5" target="0, 1, 0" up="0, 1, 0"/>
    </transform>
    <film type="hdrfilm">
      <integer name="width" value="200"/>
      <integer name="height" value="100"/>
    </film>
  </sensor>
  <shape type="rectangle" id="floor">
    <transform name="to_world">
      <rotate x="1" angle="-90"/>
      <scale value="2"/>
    </transform>
    <bsdf type="diffuse">
      <rgb name="reflectance" value="0.2, 0.4, 0.6"/>
    </bsdf>
  </shape>
  <shape type="rectangle" id="lamp">
    <transform name="to_world">
      <rotate x="1" angle="90"/>
      <translate y="2"/>
    </transform>
    <emitter type="area">
      <rgb name="radiance" value="10 10 10"/>
    </emitter>
  </shape>
</scene>
)";

TEST(MitsubaScene, TwoRectanglesLoad) {
  const Scene s = load(kTwoRectangles);
  EXPECT_EQ(s.name, "s");
  EXPECT_TRUE(s.warnings.empty());
  ASSERT_EQ(s.triangles.size(), 4u);
  EXPECT_EQ(s.num_emissive_triangles(), 2u);
  EXPECT_EQ(s.settings.width, 200);
  EXPECT_EQ(s.settings.height, 100);

  expect_near(s.camera.eye, {0, 1, 5});
  expect_near(glm::normalize(s.camera.look_at - s.camera.eye), {0, 0, -1});
  expect_near(s.camera.up, {0, 1, 0});
  // fov_axis x (the default): tan(fy / 2) = tan(30 deg) / (200 / 100).
  EXPECT_NEAR(s.camera.fov_y_deg, 32.2042275, 1e-4);
  // Mitsuba's camera x axis, left = up x dir (-x here), is the image's left: right is +x.
  const RgCamera view = make_camera(s.camera, s.settings.width, s.settings.height);
  expect_near(glm::normalize(vertex(view.right)), {1, 0, 0});

  for (std::size_t t : {0u, 1u}) {  // the floor: y = 0, [-2, 2] in x and z, facing up
    const RgMaterial& m = material_of(s, t);
    EXPECT_EQ(m.type, RG_MAT_DIFFUSE);
    EXPECT_FLOAT_EQ(m.color[0], 0.2f);
    EXPECT_FLOAT_EQ(m.color[1], 0.4f);
    EXPECT_FLOAT_EQ(m.color[2], 0.6f);
    EXPECT_EQ(m.emission[0], 0.0f);
    expect_near(normal(s.triangles[t]), {0, 1, 0});
    EXPECT_NEAR(s.triangles[t].v0[1], 0.0f, 1e-5f);
    EXPECT_NEAR(std::fabs(s.triangles[t].v0[0]), 2.0f, 1e-5f);
  }
  for (std::size_t t : {2u, 3u}) {  // the lamp: y = 2, facing down, Mitsuba's diffuse 0.5
    const RgMaterial& m = material_of(s, t);
    EXPECT_FLOAT_EQ(m.color[1], 0.5f);
    EXPECT_FLOAT_EQ(m.emission[0], 10.0f);
    EXPECT_FLOAT_EQ(m.emission[2], 10.0f);
    expect_near(normal(s.triangles[t]), {0, -1, 0});
    EXPECT_NEAR(s.triangles[t].v1[1], 2.0f, 1e-5f);
  }
}

float fov_y(const std::string& sensor) {
  return load(xml("", sensor + "<film type=\"hdrfilm\"><integer name=\"width\" value=\"200\"/>"
                               "<integer name=\"height\" value=\"100\"/></film>"))
      .camera.fov_y_deg;
}

TEST(MitsubaScene, FieldOfViewAxes) {
  const std::string fov = "<float name=\"fov\" value=\"60\"/>";
  auto axis = [](const char* a) {
    return std::string("<string name=\"fov_axis\" value=\"") + a + "\"/>";
  };
  EXPECT_NEAR(fov_y(fov + axis("x")), 32.2042275, 1e-4);
  EXPECT_NEAR(fov_y(fov + axis("y")), 60.0, 1e-4);
  // tan(fy / 2) = tan(30 deg) * 100 / sqrt(200^2 + 100^2)
  EXPECT_NEAR(fov_y(fov + axis("diagonal")), 28.9550244, 1e-4);
  EXPECT_NEAR(fov_y(fov + axis("smaller")), 60.0, 1e-4);
  EXPECT_NEAR(fov_y(fov + axis("larger")), 32.2042275, 1e-4);
  // No fov: a 50 mm lens on a 36 x 24 mm frame gives the diagonal, on a 768 x 576 film.
  const Scene s = load(xml(""));
  EXPECT_EQ(s.settings.width, 768);
  EXPECT_EQ(s.settings.height, 576);
  EXPECT_NEAR(s.camera.fov_y_deg, 29.1054609, 1e-4);
}

TEST(MitsubaScene, DefaultsAreSubstituted) {
  const Scene s = load(R"(<scene version="3.0.0">
  <default name="spp" value="16"/>
  <default name="res" value="32"/>
  <sensor type="perspective">
    <sampler type="independent"><integer name="sample_count" value="$spp"/></sampler>
    <film type="hdrfilm">
      <integer name="width" value="$res"/><integer name="height" value="$res"/>
    </film>
  </sensor>
  <shape type="rectangle"><emitter type="area"/></shape>
</scene>
)");
  EXPECT_EQ(s.settings.spp, 16u);
  EXPECT_EQ(s.settings.width, 32);
  EXPECT_EQ(s.settings.height, 32);
}

TEST(MitsubaScene, RefToTwosidedResolves) {
  const Scene s =
      load(xml("<bsdf type=\"twosided\" id=\"white\"><bsdf type=\"diffuse\">"
               "<rgb name=\"reflectance\" value=\"0.7\"/></bsdf></bsdf>\n"
               "<shape type=\"cube\"><ref id=\"white\"/></shape>\n"));
  ASSERT_EQ(s.triangles.size(), 14u);
  for (std::size_t t = 2; t < 14; ++t) {
    EXPECT_EQ(material_of(s, t).type, RG_MAT_DIFFUSE);
    EXPECT_FLOAT_EQ(material_of(s, t).color[0], 0.7f);
    EXPECT_FLOAT_EQ(material_of(s, t).color[2], 0.7f);
  }
  EXPECT_EQ(s.material_names[static_cast<std::size_t>(s.tri_material[2])], "white");
}

TEST(MitsubaScene, DielectricTakesNamedIors) {
  const Scene s =
      load(xml("<shape type=\"cube\"><bsdf type=\"dielectric\"><string name=\"int_ior\" "
               "value=\"diamond\"/><string name=\"ext_ior\" value=\"water\"/></bsdf></shape>\n"
               "<shape type=\"cube\"><bsdf type=\"dielectric\"/></shape>\n"));
  ASSERT_EQ(s.triangles.size(), 26u);
  EXPECT_EQ(material_of(s, 2).type, RG_MAT_GLASS);
  EXPECT_NEAR(material_of(s, 2).ior, 2.419 / 1.3330, 1e-5);
  EXPECT_FLOAT_EQ(material_of(s, 2).color[1], 1.0f);
  EXPECT_NEAR(material_of(s, 14).ior, 1.5046 / 1.000277, 1e-5);  // bk7 in air
}

TEST(MitsubaScene, ConductorIsAMirrorWithAWarning) {
  const Scene s = load(
      xml("<shape type=\"cube\"><bsdf type=\"conductor\"><string name=\"material\" value=\"Au\"/>"
          "<rgb name=\"specular_reflectance\" value=\"0.9 0.8 0.3\"/></bsdf></shape>\n"));
  EXPECT_EQ(material_of(s, 2).type, RG_MAT_MIRROR);
  EXPECT_FLOAT_EQ(material_of(s, 2).color[2], 0.3f);
  ASSERT_EQ(s.warnings.size(), 1u);
  EXPECT_THAT(s.warnings[0], HasSubstr("s.xml:4: <bsdf type=\"conductor\">: the metal's Fresnel"));
}

TEST(MitsubaScene, CubeAndSphereFaceOutward) {
  const Scene s =
      load(xml("<shape type=\"cube\"><transform name=\"to_world\"><scale value=\"0.5\"/>"
               "<translate x=\"3\"/></transform></shape>\n"
               "<shape type=\"sphere\"><point name=\"center\" x=\"1\" y=\"0\" z=\"0\"/>"
               "<float name=\"radius\" value=\"0.5\"/>"
               "<transform name=\"to_world\"><translate y=\"2\"/></transform></shape>\n"));
  ASSERT_GT(s.triangles.size(), 14u + 48u * 46u);
  double cube_area = 0.0;
  for (std::size_t t = 2; t < 14; ++t) {
    EXPECT_GT(glm::dot(normal(s.triangles[t]), centroid(s.triangles[t]) - glm::vec3(3, 0, 0)),
              0.0f);
    cube_area += area(s.triangles[t]);
  }
  EXPECT_NEAR(cube_area, 6.0, 1e-4);  // side 1
  const glm::vec3 centre(1, 2, 0);
  double sphere_area = 0.0;
  for (std::size_t t = 14; t < s.triangles.size(); ++t) {
    const RgTriangle& tri = s.triangles[t];
    EXPECT_GT(glm::dot(normal(tri), centroid(tri) - centre), 0.0f) << "triangle " << t;
    EXPECT_NEAR(glm::length(vertex(tri.v0) - centre), 0.5f, 1e-5f);
    sphere_area += area(tri);
  }
  const double exact = 4.0 * 3.14159265358979 * 0.25;
  EXPECT_LT(sphere_area, exact);  // the polyhedron is inscribed
  EXPECT_GT(sphere_area, 0.99 * exact);
}

TEST(MitsubaScene, FlipNormalsAndMirroredRectangles) {
  const Scene s = load(
      xml("<shape type=\"rectangle\"><boolean name=\"flip_normals\" value=\"true\"/></shape>\n"
          "<shape type=\"rectangle\"><transform name=\"to_world\"><scale x=\"-1\"/></transform>"
          "</shape>\n"));
  ASSERT_EQ(s.triangles.size(), 6u);
  expect_near(normal(s.triangles[2]), {0, 0, -1});
  // Mitsuba's rectangle transforms its normal as a normal: a mirror keeps it +z.
  expect_near(normal(s.triangles[4]), {0, 0, 1});
}

TEST(MitsubaScene, TransformsComposeInOrder) {
  const Scene s =
      load(xml("<shape type=\"rectangle\"><transform name=\"to_world\"><translate x=\"1\"/>"
               "<scale value=\"2\"/></transform></shape>\n"
               "<shape type=\"rectangle\"><transform name=\"to_world\"><scale value=\"2\"/>"
               "<translate x=\"1\"/></transform></shape>\n"
               "<shape type=\"rectangle\"><transform name=\"to_world\">"
               "<matrix value=\"1 0 0 5, 0 1 0 0, 0 0 1 0, 0 0 0 1\"/></transform></shape>\n"));
  ASSERT_EQ(s.triangles.size(), 8u);
  // The rectangle's first vertex, (-1, -1, 0):
  expect_near(vertex(s.triangles[2].v0), {0, -2, 0});   // +1 in x, then times 2
  expect_near(vertex(s.triangles[4].v0), {-1, -2, 0});  // times 2, then +1 in x
  expect_near(vertex(s.triangles[6].v0), {4, -1, 0});   // the matrix row by row: x + 5
  expect_near(vertex(s.triangles[2].v2), {4, 2, 0});    // (1, 1, 0)
  expect_near(vertex(s.triangles[4].v2), {3, 2, 0});
}

TEST(MitsubaScene, ObjIsReadRelativeToTheXmlWithoutItsMaterials) {
  test::MemoryFiles f;
  f.files["dir/s.xml"] =
      xml("<shape type=\"obj\"><string name=\"filename\" value=\"meshes/t.obj\"/>"
          "<bsdf type=\"diffuse\"><rgb name=\"reflectance\" value=\"0.25\"/></bsdf></shape>\n");
  f.files["dir/meshes/t.obj"] =
      "mtllib missing.mtl\nusemtl red\nv 0 0 1\nv 1 0 1\nv 0 1 1\nf 1 2 3\n";
  const Scene s = load_scene_from(f, "dir/s.xml");
  ASSERT_EQ(s.triangles.size(), 3u);
  EXPECT_FLOAT_EQ(material_of(s, 2).color[0], 0.25f);
  EXPECT_TRUE(s.warnings.empty()) << s.warnings[0];
}

TEST(MitsubaScene, PlyWithFlippedNormals) {
  test::MemoryFiles f =
      files_with(xml("<shape type=\"ply\"><string name=\"filename\" value=\"t.ply\"/>"
                     "<boolean name=\"flip_normals\" value=\"true\"/></shape>\n"));
  f.files["t.ply"] =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
      "0 0 1\n1 0 1\n0 1 1\n3 0 1 2\n";
  const Scene s = load_scene_from(f, "s.xml");
  ASSERT_EQ(s.triangles.size(), 3u);
  expect_near(normal(s.triangles[2]), {0, 0, -1});
}

// Mitsuba's max_depth counts one more than ours (its 2 is direct light only); the path
// tracer is what we solve, so it is not warned about, and another integrator is.
TEST(MitsubaScene, IntegratorGivesMaxDepthOnly) {
  const Scene s =
      load(xml("<integrator type=\"path\"><integer name=\"max_depth\" value=\"8\"/></integrator>\n"
               "<integrator type=\"path\"/>\n"));
  EXPECT_EQ(s.settings.max_depth, 7u);
  EXPECT_TRUE(s.warnings.empty());
  const Scene d = load(xml("<integrator type=\"direct\"/>\n"));
  ASSERT_EQ(d.warnings.size(), 1u);
  EXPECT_THAT(d.warnings[0], HasSubstr("s.xml:4: <integrator type=\"direct\">: ignored"));
}

TEST(MitsubaScene, UnreadPropertyWarnsOrUnderStrictFails) {
  const std::string text =
      xml("<shape type=\"cube\"><bsdf type=\"diffuse\"><float name=\"alpha\" value=\"0.1\"/>"
          "</bsdf></shape>\n");
  const Scene s = load(text);
  ASSERT_EQ(s.warnings.size(), 1u);
  EXPECT_THAT(s.warnings[0], HasSubstr("s.xml:4: <float name=\"alpha\">: ignored"));
  EXPECT_THAT(load_error(text, {.strict = true}), HasSubstr("s.xml:4: <float name=\"alpha\">"));
}

// --- refusals ----------------------------------------------------------------------------

TEST(MitsubaScene, UnsupportedPluginIsAnError) {
  EXPECT_THAT(load_error(xml("<shape type=\"cube\"><bsdf type=\"roughplastic\"/></shape>\n")),
              HasSubstr("s.xml:4: <bsdf type=\"roughplastic\">: plugin not supported (supported: "
                        "diffuse, twosided, conductor, dielectric)"));
  EXPECT_THAT(load_error(xml("\n<shape type=\"disk\"/>\n")),
              HasSubstr("s.xml:5: <shape type=\"disk\">: plugin not supported"));
}

TEST(MitsubaScene, UnsupportedEmitterIsAnError) {
  EXPECT_THAT(load_error(xml("<emitter type=\"point\"/>\n")),
              HasSubstr("s.xml:4: <emitter type=\"point\">: plugin not supported"));
  EXPECT_THAT(load_error(xml("<shape type=\"cube\"><emitter type=\"spot\"/></shape>\n")),
              HasSubstr("s.xml:4: <emitter type=\"spot\">: plugin not supported"));
}

TEST(MitsubaScene, UnresolvedRefIsAnError) {
  EXPECT_THAT(load_error(xml("<shape type=\"cube\"><ref id=\"nope\"/></shape>\n")),
              HasSubstr("s.xml:4: <ref id=\"nope\">: unresolved reference"));
}

TEST(MitsubaScene, UnresolvedParameterIsAnError) {
  EXPECT_THAT(load_error(xml("<shape type=\"sphere\"><float name=\"radius\" value=\"$r\"/>"
                             "</shape>\n")),
              HasSubstr("s.xml:4: <float name=\"radius\">: value=\"$r\": unresolved parameter $r"));
}

TEST(MitsubaScene, MalformedXmlIsAnError) {
  EXPECT_THAT(load_error(xml("<shape type=\"cube\"><<</shape>\n")),
              HasSubstr("s.xml:4: malformed XML"));
}

TEST(MitsubaScene, MissingOrUnreadableFileIsAnError) {
  EXPECT_THAT(load_error(xml("<shape type=\"ply\"/>\n")),
              HasSubstr("s.xml:4: <shape type=\"ply\">: missing <string name=\"filename\""));
  EXPECT_THAT(
      load_error(xml("<shape type=\"ply\"><string name=\"filename\" value=\"no.ply\"/></shape>\n")),
      HasSubstr("s.xml:4: <shape type=\"ply\">: no.ply: no such file"));
}

TEST(MitsubaScene, BadNumberIsAnError) {
  EXPECT_THAT(load_error(xml("<shape type=\"cube\"><transform name=\"to_world\">"
                             "<translate x=\"one\"/></transform></shape>\n")),
              HasSubstr("s.xml:4: <translate>: x=\"one\": 'one' is not a number"));
}

TEST(MitsubaScene, NoSensorIsAnError) {
  EXPECT_THAT(load_error("<scene version=\"3.0.0\">\n"
                         "<shape type=\"rectangle\"><emitter type=\"area\"/></shape>\n</scene>\n"),
              HasSubstr("s.xml:1: <scene>: no <sensor"));
}

}  // namespace
}  // namespace rg
