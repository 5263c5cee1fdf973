// Scene JSON + OBJ/MTL loading (nlohmann-json, tinyobjloader), with every error
// naming the file and the line, field or object it is about.
#include <tiny_obj_loader.h>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "host/base/embedded_files.h"
#include "host/base/error.h"
#include "host/scene/load_log.h"
#include "host/scene/obj_check.h"
#include "host/scene/scene.h"
#include "host/scene/text_encoding.h"

namespace rg {
namespace {

using json = nlohmann::json;

class DiskFiles : public SceneFiles {
 public:
  std::string read(const std::string& path) const override {
    // A folder opens as a stream that reads as empty: it would pass for an empty file.
    std::error_code dir_ec;
    if (std::filesystem::is_directory(path, dir_ec))
      throw Error(path + ": is a folder, not a file");
    std::ifstream in(path, std::ios::binary);
    if (!in) {
      std::error_code ec;
      const char* why = std::filesystem::exists(path, ec) ? "cannot be read" : "no such file";
      throw Error(path + ": " + why);
    }
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
  }
  std::string join(const std::string& dir, const std::string& name) const override {
    std::filesystem::path p(name);
    if (p.is_absolute() || dir.empty()) return p.string();
    return (std::filesystem::path(dir) / p).lexically_normal().string();
  }
};

// The default scene: files embedded by the build under "scenes/cornell-box/".
class EmbeddedSceneFiles : public SceneFiles {
 public:
  std::string read(const std::string& path) const override {
    return std::string(embedded_file(path).text());
  }
  std::string join(const std::string& dir, const std::string& name) const override {
    return dir.empty() ? name : dir + "/" + name;
  }
};

std::string dir_of(const std::string& path) {
  auto slash = path.find_last_of('/');
  return slash == std::string::npos ? std::string() : path.substr(0, slash);
}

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

void parse_json(const std::string& text, const std::string& file, Scene& scene,
                std::string& obj_name) {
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
  c.only_keys(j, "", {"obj", "camera", "resolution", "render"});
  if (!j.contains("obj")) c.fail("obj", "missing (the OBJ file, relative to the scene JSON)");
  if (!j["obj"].is_string() || j["obj"].get<std::string>().empty())
    c.fail("obj", "must be a non-empty string");
  obj_name = j["obj"].get<std::string>();

  if (!j.contains("camera")) c.fail("camera", "missing");
  const json& cam = j["camera"];
  c.only_keys(cam, "camera", {"eye", "look_at", "up", "fov_y"});
  for (const char* k : {"eye", "look_at", "up", "fov_y"})
    if (!cam.contains(k)) c.fail(std::string("camera.") + k, "missing");
  scene.camera.eye = c.vec3(cam["eye"], "camera.eye");
  scene.camera.look_at = c.vec3(cam["look_at"], "camera.look_at");
  scene.camera.up = c.vec3(cam["up"], "camera.up");
  double fov = c.number(cam["fov_y"], "camera.fov_y");
  if (!(fov > 0.0 && fov < 180.0))
    c.fail("camera.fov_y", "must be in (0, 180) degrees, got " + cam["fov_y"].dump());
  scene.camera.fov_y_deg = static_cast<float>(fov);
  glm::vec3 fwd = scene.camera.look_at - scene.camera.eye;
  if (glm::length(fwd) <= 0.0f) c.fail("camera.look_at", "equals camera.eye");
  if (glm::length(glm::cross(glm::normalize(fwd), scene.camera.up)) < 1e-6f)
    c.fail("camera.up", "is zero or parallel to the view direction");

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
  // Finite floats can still overflow on the way to the view frame (look_at - eye, or
  // the cross product with a huge up): every stage needs a finite camera.
  const RgCamera view = make_camera(scene.camera, scene.settings.width, scene.settings.height);
  for (const float* v : {view.eye, view.forward, view.right, view.up})
    for (int i = 0; i < 3; ++i)
      if (!std::isfinite(v[i]))
        c.fail("camera", "eye, look_at and up give no finite view frame (values too large)");
}

// --- materials ---------------------------------------------------------------------

glm::vec3 rgb(const tinyobj::real_t* v) {
  return {v[0], v[1], v[2]};
}
float max3(glm::vec3 v) {
  return std::max(v.x, std::max(v.y, v.z));
}

// `src`: where the material is defined (its own name; tinyobjloader saw its key).
RgMaterial convert_material(const tinyobj::material_t& m, const MaterialSource& src,
                            const LoadLog& log) {
  const std::string where = src.file.empty() ? "the default material"
                                             : src.file + ":" + std::to_string(src.line) +
                                                   ": material '" + src.name + "'";
  auto fail = [&](const std::string& what) { throw Error(where + ": " + what); };
  RgMaterial out{};
  glm::vec3 color{0.0f}, ks = rgb(m.specular), tf = rgb(m.transmittance);
  const bool glass_by_ior = m.ior > 1.0f && max3(tf) > 0.0f;
  if (m.illum == 3 || m.illum == 5) {
    out.type = RG_MAT_MIRROR;
    color = ks;
    if (max3(ks) <= 0.0f) fail("illum " + std::to_string(m.illum) + " (mirror) needs Ks > 0");
    if (max3(ks) > 1.0f) fail("mirror Ks above 1 would create energy");
  } else if (m.illum == 7 || (glass_by_ior && m.illum <= 2)) {
    out.type = RG_MAT_GLASS;
    if (!(m.ior > 1.0f)) fail("glass (illum 7) needs an index of refraction Ni > 1");
    color = max3(tf) > 0.0f ? tf : glm::vec3(1.0f);
    if (max3(color) > 1.0f) fail("glass Tf above 1 would create energy");
  } else if (m.illum >= 0 && m.illum <= 2) {
    out.type = RG_MAT_DIFFUSE;
    color = rgb(m.diffuse);
    if (max3(color) > 1.0f) fail("Kd above 1 reflects more light than it receives");
    if (m.illum == 2 && max3(ks) > 0.0f)
      log.warn(where +
               ": Ks ignored (illum 2 is treated as Lambertian; use illum 5 for a perfect mirror)");
  } else {
    fail("illum " + std::to_string(m.illum) +
         " is not supported (0-2 Lambertian, 3 or 5 perfect mirror, 7 perfect glass)");
  }
  if (m.dissolve < 1.0f) log.warn(where + ": d/Tr (dissolve) ignored");
  glm::vec3 e = rgb(m.emission);
  for (int i = 0; i < 3; ++i) {
    out.color[i] = color[i];
    out.emission[i] = e[i];
  }
  out.ior = out.type == RG_MAT_GLASS ? static_cast<float>(m.ior) : 1.0f;
  return out;
}

}  // namespace

Scene load_scene_from(const SceneFiles& files, const std::string& json_path,
                      const LoadOptions& options) {
  Scene scene;
  scene.source = json_path;
  const LoadLog log(scene.warnings, options);
  std::string obj_name;
  parse_json(decode_text(files.read(json_path), json_path, log), json_path, scene, obj_name);
  const std::string dir = dir_of(json_path);
  const std::string obj_path = files.join(dir, obj_name);
  {
    std::string stem = std::filesystem::path(obj_path).stem().string();
    scene.name = stem.empty() ? "scene" : stem;
  }
  std::string obj_text;
  try {
    obj_text = decode_text(files.read(obj_path), obj_path, log);
  } catch (const Error& e) {
    error_at(json_path, 0, std::string("obj: ") + e.what());
  }
  // Every library's materials, renamed to their index (obj_check.h), as one text.
  std::string mtl_text;
  std::vector<MaterialSource> materials;
  std::vector<std::string> missing;
  for (const MtllibRef& lib : obj_mtllibs(obj_text)) {
    const std::string mtl_path = files.join(dir_of(obj_path), lib.name);
    std::string t;
    try {
      t = decode_text(files.read(mtl_path), mtl_path, log);
    } catch (const Error& e) {
      log.warn(obj_path + ":" + std::to_string(lib.line) + ": mtllib: " + e.what() +
               " (its materials are unknown)");
      missing.push_back(lib.name);
      continue;
    }
    MtlCheck m = check_mtl_text(t, mtl_path, materials.size(), log);
    materials.insert(materials.end(), m.materials.begin(), m.materials.end());
    mtl_text += m.text;
  }
  const ObjCheck obj = check_obj_text(obj_text, obj_path, materials, missing, log);
  if (obj.uses_default) mtl_text += default_material_mtl();

  tinyobj::ObjReaderConfig cfg;
  cfg.triangulate = true;  // a no-op: check_obj_text hands on triangles only
  cfg.vertex_color = false;
  tinyobj::ObjReader reader;
  if (!reader.ParseFromString(obj.text, mtl_text, cfg))
    error_at(obj_path, 0, "tinyobjloader: " + reader.Error());
  // Its warnings are about what our own checks have already warned about, except a
  // material it could not find, which would mean the renaming went wrong.
  if (reader.Warning().find("not found in .mtl") != std::string::npos)
    error_at(obj_path, 0, "internal error: tinyobjloader: " + reader.Warning());

  const auto& attrib = reader.GetAttrib();
  const auto& mats = reader.GetMaterials();
  std::vector<int> remap(mats.size(), -1);  // tinyobj material -> scene material
  std::size_t degenerate = 0;
  for (const auto& shape : reader.GetShapes()) {
    const auto& mesh = shape.mesh;
    const int object = static_cast<int>(scene.object_names.size());
    scene.object_names.push_back(shape.name);
    for (std::size_t f = 0; f < mesh.material_ids.size(); ++f) {
      const int mid = mesh.material_ids[f];
      // Every face has a material after the renaming: a miss is ours, not the file's.
      if (mid < 0 || static_cast<std::size_t>(mid) >= mats.size())
        error_at(obj_path, 0,
                 "internal error: object '" + shape.name + "': a face without a material");
      if (remap[mid] < 0) {
        const bool is_default = static_cast<std::size_t>(mid) == materials.size();
        const MaterialSource src = is_default ? MaterialSource{"default", "", 0} : materials[mid];
        remap[mid] = static_cast<int>(scene.materials.size());
        scene.materials.push_back(convert_material(mats[mid], src, log));
        scene.material_names.push_back(src.name);
      }
      RgTriangle t{};
      glm::vec3 v[3];
      for (int k = 0; k < 3; ++k) {
        int vi = mesh.indices[3 * f + k].vertex_index;
        // check_obj_text checked every index; this guards against tinyobjloader
        // reading the text differently.
        if (vi < 0 || 3 * static_cast<std::size_t>(vi) + 2 >= attrib.vertices.size())
          error_at(obj_path, 0,
                   "object '" + shape.name + "': face vertex index " + std::to_string(vi + 1) +
                       " out of range (tinyobjloader read " +
                       std::to_string(attrib.vertices.size() / 3) + " vertices)");
        for (int c = 0; c < 3; ++c) v[k][c] = attrib.vertices[3 * vi + c];
      }
      const float area2 = glm::length(glm::cross(v[1] - v[0], v[2] - v[0]));
      if (area2 == 0.0f) {
        ++degenerate;  // zero area: no ray can hit it and no light leaves it
        continue;
      }
      if (!std::isfinite(area2))
        error_at(obj_path, 0,
                 "object '" + shape.name +
                     "': a triangle's area overflows a float (coordinates too large)");
      for (int c = 0; c < 3; ++c) {
        t.v0[c] = v[0][c];
        t.v1[c] = v[1][c];
        t.v2[c] = v[2][c];
      }
      scene.triangles.push_back(t);
      scene.tri_material.push_back(remap[mid]);
      scene.tri_object.push_back(object);
    }
  }
  if (degenerate)
    log.warn(obj_path + ": " + std::to_string(degenerate) + " zero-area triangle(s) skipped");
  if (scene.triangles.empty()) error_at(obj_path, 0, "no triangles");
  if (scene.num_emissive_triangles() == 0) {
    std::string unread;
    for (const std::string& m : missing) unread += (unread.empty() ? "" : ", ") + m;
    error_at(json_path, 0,
             "scene has no emitter: no face uses a material with emission Ke > 0 (" + obj_path +
                 (unread.empty() ? "" : "; mtllib " + unread + " could not be read") + ")");
  }
  return scene;
}

Scene load_scene(const std::string& path, const LoadOptions& options) {
  std::error_code ec;
  std::string json_path = path;
  if (std::filesystem::is_directory(path, ec))
    json_path = (std::filesystem::path(path) / "scene.json").string();
  return load_scene_from(DiskFiles(), json_path, options);
}

Scene load_default_scene() {
  Scene s = load_scene_from(EmbeddedSceneFiles(), "scenes/cornell-box/scene.json");
  s.source = "<embedded>/scenes/cornell-box/scene.json";
  return s;
}

}  // namespace rg
