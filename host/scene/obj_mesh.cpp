// OBJ/MTL meshes: the text checked line by line (obj_check.h), parsed by
// tinyobjloader, and its MTL materials mapped onto what we model.
#include "host/scene/obj_mesh.h"

#include <tiny_obj_loader.h>

#include <algorithm>

#include "host/base/error.h"
#include "host/scene/obj_check.h"
#include "host/scene/text_encoding.h"

namespace rg {
namespace {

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

Mesh read_obj_mesh(const SceneFiles& files, const std::string& obj_path, const std::string& bytes,
                   bool with_materials, const LoadLog& log) {
  const std::string obj_text = decode_text(bytes, obj_path, log);
  // Every library's materials, renamed to their index (obj_check.h), as one text.
  std::string mtl_text;
  std::vector<MaterialSource> materials;
  Mesh mesh;
  for (const MtllibRef& lib : with_materials ? obj_mtllibs(obj_text) : std::vector<MtllibRef>()) {
    const std::string mtl_path = files.join(dir_of(obj_path), lib.name);
    std::string t;
    try {
      t = decode_text(files.read(mtl_path), mtl_path, log);
    } catch (const Error& e) {
      log.warn(obj_path + ":" + std::to_string(lib.line) + ": mtllib: " + e.what() +
               " (its materials are unknown)");
      mesh.unread_libraries.push_back(lib.name);
      continue;
    }
    MtlCheck m = check_mtl_text(t, mtl_path, materials.size(), log);
    materials.insert(materials.end(), m.materials.begin(), m.materials.end());
    mtl_text += m.text;
  }
  const ObjCheck obj =
      check_obj_text(obj_text, obj_path, materials, mesh.unread_libraries, with_materials, log);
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
  std::vector<int> remap(mats.size(), -1);  // tinyobj material -> mesh material
  for (const auto& shape : reader.GetShapes()) {
    const auto& m = shape.mesh;
    const int object = static_cast<int>(mesh.object_names.size());
    mesh.object_names.push_back(shape.name);
    for (std::size_t f = 0; f < m.material_ids.size(); ++f) {
      const int mid = m.material_ids[f];
      // Every face has a material after the renaming: a miss is ours, not the file's.
      if (mid < 0 || static_cast<std::size_t>(mid) >= mats.size())
        error_at(obj_path, 0,
                 "internal error: object '" + shape.name + "': a face without a material");
      if (remap[mid] < 0) {
        const bool is_default = static_cast<std::size_t>(mid) == materials.size();
        const MaterialSource src = is_default ? MaterialSource{"default", "", 0} : materials[mid];
        remap[mid] = static_cast<int>(mesh.materials.size());
        mesh.materials.push_back(convert_material(mats[mid], src, log));
        mesh.material_names.push_back(src.name);
      }
      for (int k = 0; k < 3; ++k) {
        int vi = m.indices[3 * f + k].vertex_index;
        // check_obj_text checked every index; this guards against tinyobjloader
        // reading the text differently.
        if (vi < 0 || 3 * static_cast<std::size_t>(vi) + 2 >= attrib.vertices.size())
          error_at(obj_path, 0,
                   "object '" + shape.name + "': face vertex index " + std::to_string(vi + 1) +
                       " out of range (tinyobjloader read " +
                       std::to_string(attrib.vertices.size() / 3) + " vertices)");
        mesh.vertices.emplace_back(attrib.vertices[3 * vi], attrib.vertices[3 * vi + 1],
                                   attrib.vertices[3 * vi + 2]);
      }
      mesh.tri_material.push_back(remap[mid]);
      mesh.tri_object.push_back(object);
    }
  }
  return mesh;
}

}  // namespace rg
