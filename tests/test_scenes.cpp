// In-memory test scenes.
#include "tests/test_scenes.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include <array>
#include <sstream>

#include <nlohmann/json.hpp>

#include "host/base/error.h"
#include "host/base/metrics.h"
#include "host/base/output.h"
#include "host/opencl/cl_context.h"
#include "host/render/render.h"
#include "vk/context.h"

namespace rg::test {
MemoryFiles furnace_scene(const std::string& inner, int res, int spp) {
  std::ostringstream obj;
  obj << "mtllib f.mtl\nusemtl wall\n";
  int nv = 0;
  for (int axis = 0; axis < 3; ++axis)
    for (int sign : {-1, 1}) {
      int a = (axis + 1) % 3, b = (axis + 2) % 3;
      std::array<D3, 4> q;
      const int uv[4][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
      for (int i = 0; i < 4; ++i) {
        q[i] = {0, 0, 0};
        q[i][axis] = sign;
        q[i][a] = uv[i][0];
        q[i][b] = uv[i][1];
      }
      D3 n = cross(sub(q[1], q[0]), sub(q[2], q[0]));
      if (n[axis] * sign > 0) std::swap(q[1], q[3]);  // face inward
      for (const D3& p : q) obj << "v " << p[0] << " " << p[1] << " " << p[2] << "\n";
      obj << "f " << nv + 1 << " " << nv + 2 << " " << nv + 3 << " " << nv + 4 << "\n";
      nv += 4;
    }
  if (!inner.empty()) {
    obj << "usemtl " << inner << "\n";
    const D3 oc[6] = {{0.3, 0, 0},  {-0.3, 0, 0}, {0, 0.3, 0},
                      {0, -0.3, 0}, {0, 0, 0.3},  {0, 0, -0.3}};
    const int faces[8][3] = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4},
                             {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
    for (const D3& p : oc) obj << "v " << p[0] << " " << p[1] << " " << p[2] << "\n";
    for (const auto& f : faces) {
      D3 c = {oc[f[0]][0] + oc[f[1]][0] + oc[f[2]][0], oc[f[0]][1] + oc[f[1]][1] + oc[f[2]][1],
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

std::optional<CpuHit> ray_triangle(const RgTriangle& tri, D3 o, D3 d) {
  const D3 v0 = d3(tri.v0), e1 = sub(d3(tri.v1), v0), e2 = sub(d3(tri.v2), v0);
  const D3 p = cross(d, e2);
  const double det = dot(e1, p);
  if (det == 0.0) return std::nullopt;
  const D3 s = sub(o, v0);
  const double b1 = dot(s, p) / det;
  if (b1 < 0.0 || b1 > 1.0) return std::nullopt;
  const D3 q = cross(s, e1);
  const double b2 = dot(d, q) / det;
  if (b2 < 0.0 || b1 + b2 > 1.0) return std::nullopt;
  return CpuHit{-1, dot(e2, q) / det, b1, b2};
}

CpuHit cpu_cast(const std::vector<RgTriangle>& tris, D3 o, D3 d) {
  CpuHit best;
  for (std::size_t i = 0; i < tris.size(); ++i) {
    const std::optional<CpuHit> h = ray_triangle(tris[i], o, d);
    if (h && h->t > 0.0 && (best.t < 0.0 || h->t < best.t))
      best = {static_cast<int>(i), h->t, h->b1, h->b2};
  }
  return best;
}

std::string joined(const std::vector<std::string>& lines) {
  std::string s;
  for (const std::string& l : lines) s += l + "\n";
  return s;
}

std::string source_path(const std::string& rel) {
  return std::string(RASTERGI_SOURCE_DIR) + "/" + rel;
}

std::string fresh_dir(const std::string& name) {
  const std::filesystem::path d = std::filesystem::temp_directory_path() / name;
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d.string();
}

std::array<double, 3> unhidden_emitter_flux(const Scene& s, int height) {
  const CameraDesc& c = s.camera;
  const D3 eye{c.eye.x, c.eye.y, c.eye.z};
  D3 f = sub({c.look_at.x, c.look_at.y, c.look_at.z}, eye);
  const double fl = std::sqrt(dot(f, f));
  for (double& x : f) x /= fl;
  const double th = std::tan(c.fov_y_deg * M_PI / 360.0);
  const double per_sr = double(height) * height / (4.0 * th * th);
  std::array<double, 3> flux{};
  for (std::size_t i = 0; i < s.triangles.size(); ++i) {
    const RgMaterial& m = s.materials[s.tri_material[i]];
    const RgTriangle& t = s.triangles[i];
    const D3 v0 = d3(t.v0), e1 = sub(d3(t.v1), v0), e2 = sub(d3(t.v2), d3(t.v1));
    D3 n = cross(e1, sub(d3(t.v2), v0));
    const double twice_area = std::sqrt(dot(n, n));
    if (twice_area == 0.0) continue;
    for (double& x : n) x /= twice_area;
    if (dot(n, sub(eye, v0)) <= 0.0) continue;  // one-sided
    // p(a, b) = v0 + a e1 + a b e2 over the unit square: dA = twice_area * a da db.
    const int k = 64;
    double sum = 0.0;
    for (int ia = 0; ia < k; ++ia)
      for (int ib = 0; ib < k; ++ib) {
        const double a = (ia + 0.5) / k, b = (ib + 0.5) / k;
        D3 p;
        for (int j = 0; j < 3; ++j) p[j] = v0[j] + a * e1[j] + a * b * e2[j];
        const D3 d = sub(p, eye);
        const double r = std::sqrt(dot(d, d));
        const double cos_e = -dot(n, d) / r, cos_c = dot(f, d) / r;
        sum += cos_e / (r * r * cos_c * cos_c * cos_c) * twice_area * a / (k * k);
      }
    for (int j = 0; j < 3; ++j) flux[j] += m.emission[j] * sum * per_sr;
  }
  return flux;
}

Scene furnace_box(const std::string& mtl) {
  MemoryFiles f = furnace_scene("", 16, 1);
  f.files["f/f.mtl"] = mtl;
  return load_scene_from(f, "f/scene.json");
}

TrueError true_error(const Image& img, const std::string& scene_dir, const std::string& name) {
  std::ifstream in(scene_dir + "/reference/reference.json");
  if (!in) throw Error(scene_dir + ": no reference.json");
  const nlohmann::json noise = nlohmann::json::parse(in).at("noise");
  Image ref = read_image(scene_dir + "/reference/" + name + ".exr");
  // A render smaller by an integer factor f: the reference box-filtered to its size,
  // whose pixels then average f^2 of the reference's, with about 1/f^2 of their noise.
  const int f = ref.width / std::max(img.width, 1);
  if (f > 1) ref = downsample(ref, f);
  TrueError e;
  e.measured = relmse(img, ref);
  e.reference_noise = (name == "total" ? noise.at("mean_relmse_total").get<double>()
                                       : noise.at("mean_relmse").at(name).get<double>()) /
                      (f * f);
  e.truth = std::max(e.measured - e.reference_noise, 0.0);
  return e;
}

void expect_error_estimate_matches(const RenderResult& r, const std::string& scene_dir,
                                   const std::string& label, bool terms, double factor) {
  for (std::size_t t = 0; t <= kTermNames.size(); ++t) {
    const bool total = t == kTermNames.size();
    const std::string name = total ? "total" : kTermNames[t];
    const auto [truth, measured, ref_noise] =
        true_error(total ? r.total : r.terms[t], scene_dir, name);
    const double est = total ? r.error_estimate.total : r.error_estimate.terms[t];
    const bool judged = ref_noise <= 0.5 * measured;
    std::printf("%s: %s error estimate %.3g, true %.3g (measured %.3g, reference noise %.3g)%s\n",
                label.c_str(), name.c_str(), est, truth, measured, ref_noise,
                judged ? "" : ", not judged");
    if (!judged || std::max(truth, est) < 1e-5 || (!total && !terms)) continue;
    EXPECT_LE(est, factor * truth) << label << " " << name;
    EXPECT_GE(est, truth / factor) << label << " " << name;
  }
}

RenderResult render_checked(const Scene& s, const RenderOptions& o) {
  vk::Context vk({"", true});
  ClContext cl;
  RenderResult r = render(vk, cl, s, o);
  EXPECT_EQ(vk.validation_message_count(), 0u);
  for (const std::string& m : vk.validation_messages()) ADD_FAILURE() << m;
  std::size_t bad = 0;
  for (const Image& t : r.terms)
    for (float v : t.rgb) bad += !std::isfinite(v) || v < 0.0f;
  EXPECT_EQ(bad, 0u) << "NaN, Inf or negative values";
  return r;
}

}  // namespace rg::test
