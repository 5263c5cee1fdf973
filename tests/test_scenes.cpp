// In-memory test scenes.
#include "test_scenes.h"

#include <array>
#include <sstream>

namespace rg::test {
namespace {

using V = std::array<double, 3>;
V sub(V a, V b) {
  return {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
}
V cross(V a, V b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
double dot(V a, V b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

}  // namespace

MemoryFiles furnace_scene(const std::string& inner, int res, int spp) {
  std::ostringstream obj;
  obj << "mtllib f.mtl\nusemtl wall\n";
  int nv = 0;
  for (int axis = 0; axis < 3; ++axis)
    for (int sign : {-1, 1}) {
      int a = (axis + 1) % 3, b = (axis + 2) % 3;
      std::array<V, 4> q;
      const int uv[4][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
      for (int i = 0; i < 4; ++i) {
        q[i] = {0, 0, 0};
        q[i][axis] = sign;
        q[i][a] = uv[i][0];
        q[i][b] = uv[i][1];
      }
      V n = cross(sub(q[1], q[0]), sub(q[2], q[0]));
      if (n[axis] * sign > 0) std::swap(q[1], q[3]);  // face inward
      for (const V& p : q) obj << "v " << p[0] << " " << p[1] << " " << p[2] << "\n";
      obj << "f " << nv + 1 << " " << nv + 2 << " " << nv + 3 << " " << nv + 4 << "\n";
      nv += 4;
    }
  if (!inner.empty()) {
    obj << "usemtl " << inner << "\n";
    const V oc[6] = {{0.3, 0, 0},  {-0.3, 0, 0}, {0, 0.3, 0},
                     {0, -0.3, 0}, {0, 0, 0.3},  {0, 0, -0.3}};
    const int faces[8][3] = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4},
                             {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
    for (const V& p : oc) obj << "v " << p[0] << " " << p[1] << " " << p[2] << "\n";
    for (const auto& f : faces) {
      V c = {oc[f[0]][0] + oc[f[1]][0] + oc[f[2]][0], oc[f[0]][1] + oc[f[1]][1] + oc[f[2]][1],
             oc[f[0]][2] + oc[f[1]][2] + oc[f[2]][2]};
      bool out = dot(cross(sub(oc[f[1]], oc[f[0]]), sub(oc[f[2]], oc[f[0]])), c) > 0;
      obj << "f " << nv + 1 + f[0] << " " << nv + 1 + (out ? f[1] : f[2]) << " "
          << nv + 1 + (out ? f[2] : f[1]) << "\n";
    }
  }
  MemoryFiles m;
  m.files["f/f.obj"] = obj.str();
  m.files["f/f.mtl"] =
      "newmtl wall\nKd 0.5 0.5 0.5\nKe 0.5 0.5 0.5\nnewmtl mirror\nillum 5\nKs 1 1 1\n"
      "newmtl glass\nillum 7\nNi 1.5\n";
  m.files["f/scene.json"] =
      R"({"obj": "f.obj", "camera": {"eye": [0.1, 0.2, -0.9], "look_at": [0, 0, 0],
          "up": [0, 1, 0], "fov_y": 70}, "resolution": [)" +
      std::to_string(res) + ", " + std::to_string(res) + R"(], "render": {"spp": )" +
      std::to_string(spp) + "}}";
  return m;
}

std::string source_path(const std::string& rel) {
  return std::string(RASTERGI_SOURCE_DIR) + "/" + rel;
}

}  // namespace rg::test
