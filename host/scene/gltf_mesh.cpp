// glTF 2.0 through tinygltf, with the checks it leaves to its user: every accessor and
// buffer view inside its buffer, every index inside its vertices, the node hierarchy
// free of cycles. Materials map onto what we model:
//   KHR_materials_transmission 1 and roughness 0 -> glass (KHR_materials_ior, 1.5
//     if absent), tinted by the base colour;
//   metallic 1 and roughness 0 -> mirror, the base colour its reflectance;
//   otherwise Lambert with the base colour factor;
//   emissive factor x KHR_materials_emissive_strength -> emission, on any of them.
// Whatever that rounds (partial metalness, roughness, transmission; textures, which
// give way to their factors; alpha; extensions we do not read) is warned about, naming
// the material.
#include "host/scene/gltf_mesh.h"

#include "host/scene/tinygltf_config.h"

#include <cmath>
#include <cstring>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <set>

#include "host/base/error.h"

namespace rg {
namespace {

// tinygltf reads buffers through these, so that the tests' and the fuzz target's files
// in memory work the way the disk does.
struct FsContext {
  const SceneFiles* files;
};

bool file_exists(const std::string& path, void* user) {
  return static_cast<FsContext*>(user)->files->exists(path);
}
std::string expand_path(const std::string& path, void*) {
  return path;
}
bool read_whole_file(std::vector<unsigned char>* out, std::string* err, const std::string& path,
                     void* user) {
  try {
    const std::string bytes = static_cast<FsContext*>(user)->files->read(path);
    out->assign(bytes.begin(), bytes.end());
    return true;
  } catch (const Error& e) {
    if (err) *err += e.what();
    return false;
  }
}
bool write_whole_file(std::string* err, const std::string&, const std::vector<unsigned char>&,
                      void*) {
  if (err) *err += "writing is not supported";
  return false;
}
// Images are neither decoded nor needed: a texture gives way to its factor (warned
// about with its material).
bool skip_image(tinygltf::Image*, const int, std::string*, std::string*, int, int,
                const unsigned char*, int, void*) {
  return true;
}

class Reader {
 public:
  Reader(const tinygltf::Model& model, const std::string& path, const LoadLog& log)
      : m_(model), path_(path), log_(log) {}

  GltfContent read() {
    for (const std::string& ext : m_.extensionsRequired)
      fail("extension " + ext + " is required by the file and not supported");
    std::vector<int> roots;
    if (!m_.scenes.empty()) {
      const int s = m_.defaultScene >= 0 ? m_.defaultScene : 0;
      if (s >= static_cast<int>(m_.scenes.size()))
        fail("scene " + std::to_string(s) + " does not exist");
      roots = m_.scenes[s].nodes;
    } else {
      // No scene: every node that is no other node's child is a root.
      std::vector<bool> child(m_.nodes.size(), false);
      for (const auto& n : m_.nodes)
        for (int c : n.children)
          if (c >= 0 && c < static_cast<int>(child.size())) child[c] = true;
      for (std::size_t i = 0; i < child.size(); ++i)
        if (!child[i]) roots.push_back(static_cast<int>(i));
    }
    materials_.assign(m_.materials.size(), -1);
    for (int r : roots) visit(r, glm::dmat4(1.0), 0);
    if (skipped_cameras_ && !out_.camera)
      log_.warn(path_ + ": " + std::to_string(skipped_cameras_) +
                " orthographic camera(s) ignored (only perspective cameras are read)");
    return std::move(out_);
  }

 private:
  [[noreturn]] void fail(const std::string& what) const { error_at(path_, 0, what); }

  glm::dmat4 local(const tinygltf::Node& n, const std::string& where) const {
    if (n.matrix.size() == 16) {
      glm::dmat4 m;
      for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r) m[c][r] = n.matrix[4 * c + r];  // column-major, as glm
      return m;
    }
    if (!n.matrix.empty()) fail(where + ": matrix must have 16 numbers");
    glm::dmat4 m(1.0);
    if (!n.translation.empty()) {
      if (n.translation.size() != 3) fail(where + ": translation must have 3 numbers");
      m = glm::translate(m, glm::dvec3(n.translation[0], n.translation[1], n.translation[2]));
    }
    if (!n.rotation.empty()) {
      if (n.rotation.size() != 4) fail(where + ": rotation must be a quaternion of 4 numbers");
      const glm::dquat q(n.rotation[3], n.rotation[0], n.rotation[1], n.rotation[2]);
      if (!(glm::length(q) > 0.0)) fail(where + ": rotation is the zero quaternion");
      m = m * glm::mat4_cast(glm::normalize(q));
    }
    if (!n.scale.empty()) {
      if (n.scale.size() != 3) fail(where + ": scale must have 3 numbers");
      m = glm::scale(m, glm::dvec3(n.scale[0], n.scale[1], n.scale[2]));
    }
    return m;
  }

  void visit(int index, const glm::dmat4& parent, int depth) {
    if (index < 0 || index >= static_cast<int>(m_.nodes.size()))
      fail("node " + std::to_string(index) + " does not exist");
    // A node reached twice on one path is a cycle; glTF forbids it, and it would
    // never end.
    if (!on_path_.insert(index).second || depth > 1000)
      fail("node " + std::to_string(index) + ": the node hierarchy has a cycle");
    const tinygltf::Node& n = m_.nodes[index];
    const std::string where =
        "node " + std::to_string(index) + (n.name.empty() ? std::string() : " '" + n.name + "'");
    const glm::dmat4 world = parent * local(n, where);
    if (n.camera >= 0) camera(n.camera, world, where);
    if (n.mesh >= 0) mesh(n.mesh, world, where);
    for (int c : n.children) visit(c, world, depth + 1);
    on_path_.erase(index);
  }

  void camera(int index, const glm::dmat4& world, const std::string& where) {
    if (index >= static_cast<int>(m_.cameras.size()))
      fail(where + ": camera " + std::to_string(index) + " does not exist");
    const tinygltf::Camera& c = m_.cameras[index];
    if (c.type != "perspective") {
      ++skipped_cameras_;
      return;
    }
    if (out_.camera) return;  // the first perspective camera counts
    const double yfov = c.perspective.yfov;
    if (!(yfov > 0.0 && yfov < M_PI))
      fail("camera " + std::to_string(index) + ": yfov must be in (0, pi) radians");
    GltfCamera g;
    // A glTF camera looks down its node's -z with +y up.
    g.camera.eye = glm::vec3(world * glm::dvec4(0, 0, 0, 1));
    g.camera.look_at = glm::vec3(world * glm::dvec4(0, 0, -1, 1));
    g.camera.up = glm::vec3(glm::normalize(glm::dvec3(world * glm::dvec4(0, 1, 0, 0))));
    g.camera.fov_y_deg = static_cast<float>(yfov * 180.0 / M_PI);
    if (c.perspective.aspectRatio > 0.0) g.aspect = static_cast<float>(c.perspective.aspectRatio);
    out_.camera = g;
  }

  // The bytes of element i of an accessor, checked to lie inside its buffer.
  struct View {
    const unsigned char* data = nullptr;
    std::size_t stride = 0, count = 0;
    int component = 0;
  };
  View view(int accessor, int want_type, const std::string& where) const {
    if (accessor < 0 || accessor >= static_cast<int>(m_.accessors.size()))
      fail(where + ": accessor " + std::to_string(accessor) + " does not exist");
    const tinygltf::Accessor& a = m_.accessors[accessor];
    const std::string aw = where + ": accessor " + std::to_string(accessor);
    if (a.type != want_type)
      fail(aw + ": type must be " + (want_type == TINYGLTF_TYPE_VEC3 ? "VEC3" : "SCALAR"));
    if (a.sparse.isSparse) fail(aw + ": sparse accessors are not supported");
    if (a.bufferView < 0 || a.bufferView >= static_cast<int>(m_.bufferViews.size()))
      fail(aw + ": buffer view " + std::to_string(a.bufferView) + " does not exist");
    const tinygltf::BufferView& bv = m_.bufferViews[a.bufferView];
    const std::string bw = "buffer view " + std::to_string(a.bufferView);
    if (bv.buffer < 0 || bv.buffer >= static_cast<int>(m_.buffers.size()))
      fail(bw + ": buffer " + std::to_string(bv.buffer) + " does not exist");
    const std::size_t buffer_size = m_.buffers[bv.buffer].data.size();
    if (bv.byteOffset > buffer_size || bv.byteLength > buffer_size - bv.byteOffset)
      fail(bw + ": bytes " + std::to_string(bv.byteOffset) + " to " +
           std::to_string(bv.byteOffset + bv.byteLength) + " are past the end of buffer " +
           std::to_string(bv.buffer) + " (" + std::to_string(buffer_size) + " bytes)");
    const int csize =
        tinygltf::GetComponentSizeInBytes(static_cast<std::uint32_t>(a.componentType));
    if (csize <= 0) fail(aw + ": unknown component type " + std::to_string(a.componentType));
    const std::size_t elem =
        static_cast<std::size_t>(csize) * static_cast<std::size_t>(tinygltf::GetNumComponentsInType(
                                              static_cast<std::uint32_t>(a.type)));
    const std::size_t stride = bv.byteStride ? bv.byteStride : elem;
    if (stride < elem)
      fail(bw + ": byteStride " + std::to_string(stride) + " is smaller than an element");
    if (a.count > 0 &&
        (a.byteOffset > bv.byteLength || (a.count - 1) > (bv.byteLength - a.byteOffset) / stride ||
         (a.count - 1) * stride + elem > bv.byteLength - a.byteOffset))
      fail(aw + ": " + std::to_string(a.count) + " elements from byte " +
           std::to_string(a.byteOffset) + " run past the end of " + bw + " (" +
           std::to_string(bv.byteLength) + " bytes)");
    View v;
    v.data = m_.buffers[bv.buffer].data.data() + bv.byteOffset + a.byteOffset;
    v.stride = stride;
    v.count = a.count;
    v.component = a.componentType;
    return v;
  }

  int material(int index) {
    if (index < 0) return -1;  // the file gives none: the default, warned about by add_mesh
    if (index >= static_cast<int>(m_.materials.size()))
      fail("material " + std::to_string(index) + " does not exist");
    if (materials_[index] >= 0) return materials_[index];
    const tinygltf::Material& mat = m_.materials[index];
    const std::string where = path_ + ": material " + std::to_string(index) +
                              (mat.name.empty() ? std::string() : " '" + mat.name + "'");
    auto approx = [&](const std::string& what) { log_.warn(where + ": " + what); };
    const auto& pbr = mat.pbrMetallicRoughness;
    glm::dvec3 base(1.0);
    if (pbr.baseColorFactor.size() == 4)
      base = glm::dvec3(pbr.baseColorFactor[0], pbr.baseColorFactor[1], pbr.baseColorFactor[2]);
    else if (!pbr.baseColorFactor.empty())
      fail(where.substr(path_.size() + 2) + ": baseColorFactor must have 4 numbers");
    const double metallic = pbr.metallicFactor, roughness = pbr.roughnessFactor;
    double transmission = 0.0, ior = 1.5, strength = 1.0;
    for (const auto& [name, value] : mat.extensions) {
      if (name == "KHR_materials_transmission") {
        if (value.Has("transmissionFactor"))
          transmission = value.Get("transmissionFactor").GetNumberAsDouble();
        if (value.Has("transmissionTexture"))
          approx("transmission texture ignored (its factor used)");
      } else if (name == "KHR_materials_ior") {
        if (value.Has("ior")) ior = value.Get("ior").GetNumberAsDouble();
      } else if (name == "KHR_materials_emissive_strength") {
        if (value.Has("emissiveStrength"))
          strength = value.Get("emissiveStrength").GetNumberAsDouble();
      } else {
        approx("extension " + name + " ignored");
      }
    }
    RgMaterial r{};
    r.ior = 1.0f;
    if (transmission >= 0.5 && roughness < 0.5) {
      r.type = RG_MAT_GLASS;
      r.ior = static_cast<float>(ior);
      if (transmission != 1.0 || roughness != 0.0 || metallic != 0.0)
        approx("transmission " + std::to_string(transmission) + ", roughness " +
               std::to_string(roughness) + ", metallic " + std::to_string(metallic) +
               " rendered as perfect glass");
    } else if (metallic >= 0.5 && roughness < 0.5) {
      r.type = RG_MAT_MIRROR;
      if (metallic != 1.0 || roughness != 0.0 || transmission != 0.0)
        approx("metallic " + std::to_string(metallic) + ", roughness " + std::to_string(roughness) +
               " rendered as a perfect mirror");
    } else {
      r.type = RG_MAT_DIFFUSE;
      if (metallic != 0.0 || roughness != 1.0 || transmission != 0.0)
        approx("metallic " + std::to_string(metallic) + ", roughness " + std::to_string(roughness) +
               (transmission != 0.0 ? ", transmission " + std::to_string(transmission) : "") +
               " rendered as Lambertian (its base colour the albedo)");
    }
    if (pbr.baseColorTexture.index >= 0) approx("base colour texture replaced by its factor");
    if (pbr.metallicRoughnessTexture.index >= 0)
      approx("metallic-roughness texture replaced by its factors");
    if (mat.emissiveTexture.index >= 0) approx("emissive texture replaced by its factor");
    if (mat.normalTexture.index >= 0) approx("normal texture ignored");
    if (mat.occlusionTexture.index >= 0) approx("occlusion texture ignored");
    if (mat.alphaMode != "OPAQUE" ||
        (pbr.baseColorFactor.size() == 4 && pbr.baseColorFactor[3] < 1.0))
      approx("alpha ignored (rendered opaque)");
    glm::dvec3 e(0.0);
    if (mat.emissiveFactor.size() == 3)
      e = glm::dvec3(mat.emissiveFactor[0], mat.emissiveFactor[1], mat.emissiveFactor[2]) *
          strength;
    if (mat.doubleSided && (e.x > 0 || e.y > 0 || e.z > 0))
      approx("double-sided emitter emits from its front (counter-clockwise) face only");
    for (int c = 0; c < 3; ++c) {
      r.color[c] = static_cast<float>(base[c]);
      r.emission[c] = static_cast<float>(e[c]);
    }
    check_material(r, where);
    out_.mesh.materials.push_back(r);
    out_.mesh.material_names.push_back(mat.name.empty() ? "material " + std::to_string(index)
                                                        : mat.name);
    return materials_[index] = static_cast<int>(out_.mesh.materials.size()) - 1;
  }

  void mesh(int index, const glm::dmat4& world, const std::string& node) {
    if (index >= static_cast<int>(m_.meshes.size()))
      fail(node + ": mesh " + std::to_string(index) + " does not exist");
    const tinygltf::Mesh& me = m_.meshes[index];
    const int object = static_cast<int>(out_.mesh.object_names.size());
    out_.mesh.object_names.push_back(me.name.empty() ? "mesh " + std::to_string(index) : me.name);
    // A mirroring transform turns counter-clockwise faces clockwise; glTF keeps them
    // front faces, so the winding is reversed with it.
    const bool flip = glm::determinant(glm::dmat3(world)) < 0.0;
    for (std::size_t p = 0; p < me.primitives.size(); ++p) {
      const tinygltf::Primitive& prim = me.primitives[p];
      const std::string where = "mesh " + std::to_string(index) +
                                (me.name.empty() ? std::string() : " '" + me.name + "'") +
                                " primitive " + std::to_string(p);
      const int mode = prim.mode < 0 ? TINYGLTF_MODE_TRIANGLES : prim.mode;
      if (mode != TINYGLTF_MODE_TRIANGLES && mode != TINYGLTF_MODE_TRIANGLE_STRIP &&
          mode != TINYGLTF_MODE_TRIANGLE_FAN)
        fail(where + ": mode " + std::to_string(mode) +
             " is not triangles (4), a triangle strip (5) or a fan (6): points and lines have no "
             "area");
      if (!prim.targets.empty()) log_.warn(path_ + ": " + where + ": morph targets ignored");
      const auto pos = prim.attributes.find("POSITION");
      if (pos == prim.attributes.end()) fail(where + ": no POSITION attribute");
      const View pv = view(pos->second, TINYGLTF_TYPE_VEC3, where);
      if (pv.component != TINYGLTF_COMPONENT_TYPE_FLOAT)
        fail(where + ": POSITION must be float (quantized positions are not supported)");
      std::vector<glm::vec3> positions(pv.count);
      for (std::size_t i = 0; i < pv.count; ++i) {
        float xyz[3];
        std::memcpy(xyz, pv.data + i * pv.stride, sizeof xyz);
        const glm::dvec4 w = world * glm::dvec4(xyz[0], xyz[1], xyz[2], 1.0);
        positions[i] = glm::vec3(w);
        if (!std::isfinite(positions[i].x) || !std::isfinite(positions[i].y) ||
            !std::isfinite(positions[i].z))
          fail(where + ": vertex " + std::to_string(i) + " is not finite (in world space)");
      }
      std::vector<std::uint32_t> idx;
      if (prim.indices >= 0) {
        const View iv = view(prim.indices, TINYGLTF_TYPE_SCALAR, where);
        idx.resize(iv.count);
        for (std::size_t i = 0; i < iv.count; ++i) {
          const unsigned char* d = iv.data + i * iv.stride;
          std::uint32_t v = 0;
          if (iv.component == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE) {
            v = d[0];
          } else if (iv.component == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT) {
            std::uint16_t s;
            std::memcpy(&s, d, 2);
            v = s;
          } else if (iv.component == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT) {
            std::memcpy(&v, d, 4);
          } else {
            fail(where + ": indices must be unsigned byte, short or int");
          }
          if (v >= positions.size())
            fail(where + ": index " + std::to_string(v) + " (element " + std::to_string(i) +
                 ") out of range (" + std::to_string(positions.size()) + " vertices)");
          idx[i] = v;
        }
      } else {
        idx.resize(positions.size());
        for (std::size_t i = 0; i < idx.size(); ++i) idx[i] = static_cast<std::uint32_t>(i);
      }
      const int mat = material(prim.material);
      auto tri = [&](std::uint32_t a, std::uint32_t b, std::uint32_t c) {
        if (flip) std::swap(b, c);
        out_.mesh.vertices.push_back(positions[a]);
        out_.mesh.vertices.push_back(positions[b]);
        out_.mesh.vertices.push_back(positions[c]);
        out_.mesh.tri_material.push_back(mat);
        out_.mesh.tri_object.push_back(object);
      };
      if (mode == TINYGLTF_MODE_TRIANGLES) {
        if (idx.size() % 3)
          log_.warn(path_ + ": " + where + ": " + std::to_string(idx.size() % 3) +
                    " index(es) after the last whole triangle ignored");
        for (std::size_t i = 0; i + 2 < idx.size(); i += 3) tri(idx[i], idx[i + 1], idx[i + 2]);
      } else if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
        for (std::size_t i = 0; i + 2 < idx.size(); ++i)
          i % 2 ? tri(idx[i + 1], idx[i], idx[i + 2]) : tri(idx[i], idx[i + 1], idx[i + 2]);
      } else {
        for (std::size_t i = 1; i + 1 < idx.size(); ++i) tri(idx[0], idx[i], idx[i + 1]);
      }
    }
  }

  const tinygltf::Model& m_;
  const std::string& path_;
  const LoadLog& log_;
  GltfContent out_;
  std::vector<int> materials_;  // glTF material -> mesh material, -1 until used
  std::set<int> on_path_;
  int skipped_cameras_ = 0;
};

}  // namespace

GltfContent read_gltf(const SceneFiles& files, const std::string& path, const std::string& bytes,
                      const LoadLog& log) {
  FsContext ctx{&files};
  tinygltf::FsCallbacks fs{&file_exists, &expand_path, &read_whole_file, &write_whole_file, &ctx};
  tinygltf::TinyGLTF loader;
  loader.SetFsCallbacks(fs);
  loader.SetImageLoader(&skip_image, nullptr);
  tinygltf::Model model;
  std::string err, warn;
  const std::string dir = dir_of(path);
  const bool glb = bytes.size() >= 4 && bytes.compare(0, 4, "glTF") == 0;
  const bool ok =
      glb ? loader.LoadBinaryFromMemory(&model, &err, &warn,
                                        reinterpret_cast<const unsigned char*>(bytes.data()),
                                        static_cast<unsigned>(bytes.size()), dir)
          : loader.LoadASCIIFromString(&model, &err, &warn, bytes.data(),
                                       static_cast<unsigned>(bytes.size()), dir);
  auto trim = [](std::string s) {
    while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
    for (char& c : s)
      if (c == '\n') c = ';';
    return s;
  };
  if (!ok || !err.empty())
    error_at(path, 0, "glTF: " + trim(err.empty() ? "not a glTF file" : err));
  if (!warn.empty()) log.warn(path + ": tinygltf: " + trim(warn));
  return Reader(model, path, log).read();
}

}  // namespace rg
