// The scene JSON (nlohmann-json): camera, resolution, render settings and the shapes,
// each a mesh file placed by a transform with an optional material; and the choice of
// format by the file's extension. Every error names the file and the field or shape.
#include <cfloat>
#include <cmath>
#include <filesystem>
#include <glm/gtc/matrix_transform.hpp>
#include <nlohmann/json.hpp>
#include <optional>

#include "host/base/error.h"
#include "host/scene/gltf_mesh.h"
#include "host/scene/load_log.h"
#include "host/scene/mesh.h"
#include "host/scene/mitsuba_scene.h"
#include "host/scene/obj_mesh.h"
#include "host/scene/ply_mesh.h"
#include "host/scene/scene.h"
#include "host/scene/text_encoding.h"

namespace rg {
namespace {

using json = nlohmann::json;

// --- JSON fields -------------------------------------------------------------------

struct JsonCtx {
  const std::string& file;
  [[noreturn]] void fail(const std::string& field, const std::string& what) const {
    error_at(file, 0, field + ": " + what);
  }
  void only_keys(const json& obj, const std::string& field,
                 std::initializer_list<const char*> allowed) const {
    if (!obj.is_object()) fail(field.empty() ? "top level" : field, "must be an object");
    for (auto it = obj.begin(); it != obj.end(); ++it) {
      bool ok = false;
      for (const char* a : allowed) ok = ok || it.key() == a;
      if (!ok) {
        std::string list;
        for (const char* a : allowed) list += std::string(list.empty() ? "" : ", ") + a;
        fail(field.empty() ? it.key() : field + "." + it.key(),
             "unknown field (expected one of: " + list + ")");
      }
    }
  }
  double number(const json& v, const std::string& field) const {
    if (!v.is_number()) fail(field, "must be a number, got " + v.dump());
    double d = v.get<double>();
    if (!std::isfinite(d)) fail(field, "must be finite");
    return d;
  }
  glm::vec3 vec3(const json& v, const std::string& field) const {
    if (!v.is_array() || v.size() != 3)
      fail(field, "must be an array of 3 numbers, got " + v.dump());
    glm::vec3 out;
    for (int i = 0; i < 3; ++i) {
      const std::string f = field + "[" + std::to_string(i) + "]";
      const double d = number(v[i], f);
      if (std::fabs(d) > static_cast<double>(FLT_MAX)) fail(f, "is out of range for a float");
      out[i] = static_cast<float>(d);
    }
    return out;
  }
  long integer(const json& v, const std::string& field, long lo, long hi) const {
    if (!v.is_number_integer()) fail(field, "must be an integer, got " + v.dump());
    // Read as double first so that 1e30 in JSON does not wrap around silently.
    double d = v.get<double>();
    if (d < static_cast<double>(lo) || d > static_cast<double>(hi))
      fail(field,
           "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + v.dump());
    return v.get<long>();
  }
};

struct ShapeDesc {
  std::string file;
  glm::mat4 to_world{1.0f};
  std::optional<NamedMaterial> material;
  std::string where;  // "scene.json: shapes[2] (walls.ply)"
};

struct SceneDesc {
  std::vector<ShapeDesc> shapes;
  bool single_obj = false;  // the `"obj"` form: its errors keep their historic wording
  std::optional<CameraDesc> camera;
  bool resolution_given = false;
};

CameraDesc parse_camera(const JsonCtx& c, const json& cam) {
  CameraDesc cam_out;
  c.only_keys(cam, "camera", {"eye", "look_at", "up", "fov_y"});
  for (const char* k : {"eye", "look_at", "up", "fov_y"})
    if (!cam.contains(k)) c.fail(std::string("camera.") + k, "missing");
  cam_out.eye = c.vec3(cam["eye"], "camera.eye");
  cam_out.look_at = c.vec3(cam["look_at"], "camera.look_at");
  cam_out.up = c.vec3(cam["up"], "camera.up");
  double fov = c.number(cam["fov_y"], "camera.fov_y");
  if (!(fov > 0.0 && fov < 180.0))
    c.fail("camera.fov_y", "must be in (0, 180) degrees, got " + cam["fov_y"].dump());
  cam_out.fov_y_deg = static_cast<float>(fov);
  glm::vec3 fwd = cam_out.look_at - cam_out.eye;
  if (glm::length(fwd) <= 0.0f) c.fail("camera.look_at", "equals camera.eye");
  if (glm::length(glm::cross(glm::normalize(fwd), cam_out.up)) < 1e-6f)
    c.fail("camera.up", "is zero or parallel to the view direction");

  return cam_out;
}

// A list of operations, each applied to the points after the ones before it.
glm::mat4 parse_transform(const JsonCtx& c, const json& t, const std::string& field) {
  if (!t.is_array())
    c.fail(field,
           "must be a list of operations, each {\"translate\": [x, y, z]}, {\"scale\": s or "
           "[x, y, z]}, {\"rotate\": {\"axis\": [x, y, z], \"degrees\": a}} or "
           "{\"matrix\": [16 numbers, row by row]}");
  glm::mat4 m(1.0f);
  for (std::size_t i = 0; i < t.size(); ++i) {
    const std::string f = field + "[" + std::to_string(i) + "]";
    const json& op = t[i];
    if (!op.is_object() || op.size() != 1)
      c.fail(f, "must be an object with one key: translate, scale, rotate or matrix");
    const std::string key = op.begin().key();
    const json& v = op.begin().value();
    glm::mat4 step(1.0f);
    if (key == "translate") {
      step = glm::translate(glm::mat4(1.0f), c.vec3(v, f + ".translate"));
    } else if (key == "scale") {
      const glm::vec3 s = v.is_number() ? glm::vec3(static_cast<float>(c.number(v, f + ".scale")))
                                        : c.vec3(v, f + ".scale");
      if (s.x == 0.0f || s.y == 0.0f || s.z == 0.0f)
        c.fail(f + ".scale", "is zero (the shape would have no area)");
      step = glm::scale(glm::mat4(1.0f), s);
    } else if (key == "rotate") {
      c.only_keys(v, f + ".rotate", {"axis", "degrees"});
      if (!v.contains("axis") || !v.contains("degrees"))
        c.fail(f + ".rotate", "needs \"axis\" and \"degrees\"");
      const glm::vec3 axis = c.vec3(v["axis"], f + ".rotate.axis");
      if (!(glm::length(axis) > 0.0f)) c.fail(f + ".rotate.axis", "is zero");
      const double deg = c.number(v["degrees"], f + ".rotate.degrees");
      step =
          glm::rotate(glm::mat4(1.0f), glm::radians(static_cast<float>(deg)), glm::normalize(axis));
    } else if (key == "matrix") {
      if (!v.is_array() || v.size() != 16)
        c.fail(f + ".matrix", "must be 16 numbers, the 4x4 matrix row by row");
      for (int r = 0; r < 4; ++r)
        for (int col = 0; col < 4; ++col)
          step[col][r] = static_cast<float>(
              c.number(v[4 * r + col], f + ".matrix[" + std::to_string(4 * r + col) + "]"));
      if (step[0][3] != 0.0f || step[1][3] != 0.0f || step[2][3] != 0.0f || step[3][3] != 1.0f)
        c.fail(f + ".matrix", "its last row must be 0 0 0 1 (an affine transform)");
      if (glm::determinant(glm::mat3(step)) == 0.0f)
        c.fail(f + ".matrix", "is singular (the shape would have no area)");
    } else {
      c.fail(f + "." + key, "unknown operation (expected translate, scale, rotate or matrix)");
    }
    m = step * m;
  }
  return m;
}

// The fields the MTL maps to: a type, its colour, emission on any type, and the IOR of
// glass.
NamedMaterial parse_material(const JsonCtx& c, const json& m, const std::string& field) {
  c.only_keys(m, field, {"type", "color", "emission", "ior"});
  if (!m.contains("type") || !m["type"].is_string())
    c.fail(field + ".type", "missing (\"lambert\", \"mirror\" or \"glass\")");
  const std::string type = m["type"].get<std::string>();
  NamedMaterial out;
  out.name = field;
  RgMaterial& r = out.material;
  r.ior = 1.0f;
  glm::vec3 color(1.0f);
  if (type == "lambert" || type == "mirror") {
    r.type = type == "lambert" ? RG_MAT_DIFFUSE : RG_MAT_MIRROR;
    if (!m.contains("color")) c.fail(field + ".color", "missing (its reflectance, RGB in [0, 1])");
    if (m.contains("ior")) c.fail(field + ".ior", "only glass has an index of refraction");
  } else if (type == "glass") {
    r.type = RG_MAT_GLASS;
    if (!m.contains("ior")) c.fail(field + ".ior", "missing (glass needs one, e.g. 1.5)");
    r.ior = static_cast<float>(c.number(m["ior"], field + ".ior"));
  } else {
    c.fail(field + ".type", "unknown type \"" + type + "\" (expected lambert, mirror or glass)");
  }
  if (m.contains("color")) color = c.vec3(m["color"], field + ".color");
  const glm::vec3 e =
      m.contains("emission") ? c.vec3(m["emission"], field + ".emission") : glm::vec3(0.0f);
  for (int i = 0; i < 3; ++i) {
    r.color[i] = color[i];
    r.emission[i] = e[i];
  }
  try {
    check_material(r, field);
  } catch (const Error& err) {
    error_at(c.file, 0, err.what());
  }
  return out;
}

SceneDesc parse_json(const std::string& text, const std::string& file, Scene& scene) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {
    // parse_error for bad syntax, but also out_of_range for a number that overflows a
    // double (e.g. 1e400): both are the input's fault.
    std::string what = e.what();
    if (auto p = what.find("] "); p != std::string::npos) what = what.substr(p + 2);
    error_at(file, 0, "invalid JSON: " + what);
  }
  JsonCtx c{file};
  c.only_keys(j, "", {"obj", "shapes", "camera", "resolution", "render"});
  SceneDesc desc;
  if (j.contains("obj") == j.contains("shapes"))
    c.fail("obj", j.contains("obj") ? "give either \"obj\" or \"shapes\", not both"
                                    : "missing (the OBJ file, relative to the scene JSON, or "
                                      "\"shapes\": a list of mesh files)");
  if (j.contains("obj")) {
    if (!j["obj"].is_string() || j["obj"].get<std::string>().empty())
      c.fail("obj", "must be a non-empty string");
    desc.single_obj = true;
    desc.shapes.push_back({j["obj"].get<std::string>(), glm::mat4(1.0f), std::nullopt, ""});
  } else {
    const json& list = j["shapes"];
    if (!list.is_array() || list.empty()) c.fail("shapes", "must be a non-empty list of shapes");
    for (std::size_t i = 0; i < list.size(); ++i) {
      const std::string f = "shapes[" + std::to_string(i) + "]";
      const json& sh = list[i];
      c.only_keys(sh, f, {"file", "transform", "material"});
      if (!sh.contains("file") || !sh["file"].is_string() || sh["file"].get<std::string>().empty())
        c.fail(f + ".file", "missing (a mesh file: .obj, .ply, .gltf or .glb)");
      ShapeDesc d;
      d.file = sh["file"].get<std::string>();
      d.where = file + ": " + f + " (" + d.file + ")";
      if (sh.contains("transform"))
        d.to_world = parse_transform(c, sh["transform"], f + ".transform");
      if (sh.contains("material")) d.material = parse_material(c, sh["material"], f + ".material");
      desc.shapes.push_back(d);
    }
  }
  if (j.contains("camera")) desc.camera = parse_camera(c, j["camera"]);

  if (j.contains("resolution")) {
    const json& r = j["resolution"];
    if (!r.is_array() || r.size() != 2) c.fail("resolution", "must be [width, height]");
    scene.settings.width = static_cast<int>(c.integer(r[0], "resolution[0]", 1, 16384));
    scene.settings.height = static_cast<int>(c.integer(r[1], "resolution[1]", 1, 16384));
  }
  if (j.contains("render")) {
    const json& r = j["render"];
    c.only_keys(r, "render", {"spp", "max_depth", "seed"});
    if (r.contains("spp"))
      scene.settings.spp = static_cast<unsigned>(c.integer(r["spp"], "render.spp", 1, 1 << 24));
    if (r.contains("max_depth"))
      scene.settings.max_depth =
          static_cast<unsigned>(c.integer(r["max_depth"], "render.max_depth", 1, 100000));
    if (r.contains("seed"))
      scene.settings.seed =
          static_cast<unsigned>(c.integer(r["seed"], "render.seed", 0, 0xffffffffL));
  }
  desc.resolution_given = j.contains("resolution");
  return desc;
}

// Finite floats can still overflow on the way to the view frame (look_at - eye, or
// the cross product with a huge up): every stage needs a finite camera.
void check_view(const Scene& scene, const std::string& file) {
  const RgCamera view = make_camera(scene.camera, scene.settings.width, scene.settings.height);
  for (const float* v : {view.eye, view.forward, view.right, view.up})
    for (int i = 0; i < 3; ++i)
      if (!std::isfinite(v[i]))
        error_at(file, 0,
                 "camera: eye, look_at and up give no finite view frame (values too large)");
}

// A camera from a glTF file, placed by its shape's transform.
CameraDesc transform_camera(const CameraDesc& c, const glm::mat4& m) {
  CameraDesc out = c;
  out.eye = glm::vec3(m * glm::vec4(c.eye, 1.0f));
  out.look_at = glm::vec3(m * glm::vec4(c.look_at, 1.0f));
  out.up = glm::normalize(glm::vec3(m * glm::vec4(c.up, 0.0f)));
  return out;
}

// `files`: the mesh files read, and the material libraries among them that could not
// be, named where the scene has no emitter (a missing MTL is the usual cause).
void finish(Scene& scene, const std::string& file, const std::vector<std::string>& meshes,
            const std::vector<std::string>& unread) {
  if (scene.triangles.empty()) error_at(file, 0, "no triangles");
  if (scene.num_emissive_triangles() == 0) {
    std::string names;
    for (const std::string& m : meshes) names += (names.empty() ? "" : ", ") + m;
    for (const std::string& m : unread)
      names += (names.empty() ? "mtllib " : "; mtllib ") + m + " could not be read";
    error_at(file, 0,
             "scene has no emitter: no face uses a material with emission > 0" +
                 (names.empty() ? std::string() : " (" + names + ")"));
  }
  check_view(scene, file);
}

Scene load_json_scene(const SceneFiles& files, const std::string& json_path, const LoadLog& log) {
  Scene scene;
  SceneDesc desc = parse_json(decode_text(files.read(json_path), json_path, log), json_path, scene);
  const std::string dir = dir_of(json_path);
  std::vector<std::string> unread, meshes;
  std::optional<GltfCamera> file_camera;
  for (std::size_t i = 0; i < desc.shapes.size(); ++i) {
    const ShapeDesc& shape = desc.shapes[i];
    const std::string path = files.join(dir, shape.file);
    const std::string ext = extension_of(path);
    // The "obj" form names the OBJ as its errors always have; a shape adds its index.
    const std::string where = desc.single_obj ? path : shape.where;
    if (!desc.single_obj && ext != "obj" && ext != "ply" && ext != "gltf" && ext != "glb")
      throw Error(shape.where + ": unknown mesh format '." + ext +
                  "' (expected .obj, .ply, .gltf or .glb)");
    std::string bytes;
    try {
      bytes = files.read(path);
    } catch (const Error& e) {
      error_at(json_path, 0,
               (desc.single_obj ? std::string("obj") : "shapes[" + std::to_string(i) + "].file") +
                   ": " + e.what());
    }
    Mesh mesh;
    try {
      if (ext == "ply") {
        mesh = read_ply_mesh(bytes, path, log);
      } else if (ext == "gltf" || ext == "glb") {
        GltfContent g = read_gltf(files, path, bytes, log);
        mesh = std::move(g.mesh);
        if (g.camera && !file_camera) {
          file_camera = g.camera;
          file_camera->camera = transform_camera(g.camera->camera, shape.to_world);
        }
      } else {
        mesh = read_obj_mesh(files, path, bytes, !shape.material.has_value(), log);
      }
    } catch (const Error& e) {
      if (desc.single_obj) throw;
      throw Error(shape.where + ": " + e.what());
    }
    unread.insert(unread.end(), mesh.unread_libraries.begin(), mesh.unread_libraries.end());
    meshes.push_back(path);
    add_mesh(scene, mesh, shape.to_world, shape.material, where, log);
  }
  if (desc.shapes.size() == 1 || desc.single_obj) {
    std::string stem = std::filesystem::path(files.join(dir, desc.shapes[0].file)).stem().string();
    scene.name = stem.empty() ? "scene" : stem;
  } else {
    std::string stem = std::filesystem::path(json_path).parent_path().filename().string();
    scene.name = stem.empty() ? "scene" : stem;
  }
  if (desc.camera) {
    scene.camera = *desc.camera;
  } else if (file_camera) {
    scene.camera = file_camera->camera;
    if (!desc.resolution_given && file_camera->aspect > 0.0f)
      scene.settings.width =
          std::clamp(static_cast<int>(std::lround(static_cast<float>(scene.settings.height) *
                                                  file_camera->aspect)),
                     1, 16384);
  } else {
    error_at(json_path, 0, "camera: missing (and no glTF shape holds a perspective camera)");
  }
  finish(scene, json_path, meshes, unread);
  return scene;
}

// A glTF file on its own: its meshes, its first perspective camera.
Scene load_gltf_scene(const SceneFiles& files, const std::string& path, const LoadLog& log) {
  Scene scene;
  GltfContent g = read_gltf(files, path, files.read(path), log);
  if (!g.camera)
    error_at(path, 0,
             "no perspective camera: add one to the file, or name the file in a scene JSON's "
             "\"shapes\" with a \"camera\"");
  scene.camera = g.camera->camera;
  if (g.camera->aspect > 0.0f)
    scene.settings.width = std::clamp(
        static_cast<int>(std::lround(static_cast<float>(scene.settings.height) * g.camera->aspect)),
        1, 16384);
  add_mesh(scene, g.mesh, glm::mat4(1.0f), std::nullopt, path, log);
  std::string stem = std::filesystem::path(path).stem().string();
  scene.name = stem.empty() ? "scene" : stem;
  finish(scene, path, {}, {});
  return scene;
}

}  // namespace

Scene load_scene_from(const SceneFiles& files, const std::string& path,
                      const LoadOptions& options) {
  std::vector<std::string> warnings;
  const LoadLog log(warnings, options);
  const std::string ext = extension_of(path);
  if (ext == "obj" || ext == "ply")
    error_at(path, 0,
             "a mesh file holds no camera: name it in a scene JSON (\"obj\", or \"shapes\" with "
             "a \"camera\")");
  Scene scene;
  if (ext == "gltf" || ext == "glb") {
    scene = load_gltf_scene(files, path, log);
  } else if (ext == "xml") {
    scene = load_mitsuba_scene(files, path, log, Scene());
    finish(scene, path, {}, {});
  } else {
    scene = load_json_scene(files, path, log);
  }
  // A file named for its role ("scene.xml") says less than its folder does.
  if (scene.name == "scene" && !dir_of(path).empty())
    scene.name = std::filesystem::path(dir_of(path)).filename().string();
  scene.source = path;
  scene.warnings = std::move(warnings);
  return scene;
}

Scene load_scene(const std::string& path, const LoadOptions& options) {
  std::error_code ec;
  std::string json_path = path;
  if (std::filesystem::is_directory(path, ec))
    json_path = (std::filesystem::path(path) / "scene.json").string();
  return load_scene_from(*disk_files(), json_path, options);
}

Scene load_default_scene() {
  Scene s = load_scene_from(*embedded_scene_files(), "scenes/cornell-box/scene.json");
  s.source = "<embedded>/scenes/cornell-box/scene.json";
  return s;
}

}  // namespace rg
