// The Cycles peer of cycles_peer.h: the export, the Blender process and its results.
#include "bench/harness/cycles_peer.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "bench/harness/subprocess.h"
#include "host/base/embedded_files.h"
#include "host/base/error.h"
#include "host/base/output.h"

namespace rg {
namespace {

namespace fs = std::filesystem;

const char* material_type(int type) {
  switch (type) {
    case RG_MAT_MIRROR:
      return "mirror";
    case RG_MAT_GLASS:
      return "glass";
    default:
      return "diffuse";
  }
}

template <typename T>
void write_raw(const std::string& path, const std::vector<T>& v) {
  std::ofstream f(path, std::ios::binary);
  f.write(reinterpret_cast<const char*>(v.data()),
          static_cast<std::streamsize>(v.size() * sizeof(T)));
  if (!f) throw Error(path + ": cannot write");
}

bool executable(const fs::path& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec) && access(p.c_str(), X_OK) == 0;
}

}  // namespace

std::string find_blender(const std::string& path) {
  // A bare name is looked up on PATH, as a shell would.
  const std::string name = path.empty() ? "blender" : path;
  if (name.find('/') != std::string::npos) {
    if (!executable(name)) throw Error("--blender " + name + ": not an executable file");
    return name;
  }
  const char* env = std::getenv("PATH");
  std::stringstream dirs(env ? env : "/usr/bin:/bin");
  for (std::string d; std::getline(dirs, d, ':');)
    if (!d.empty() && executable(fs::path(d) / name)) return (fs::path(d) / name).string();
  if (!path.empty()) throw Error("--blender " + path + ": not found on PATH");
  return {};
}

void write_cycles_job(const Scene& scene, int width, int height,
                      const std::vector<CyclesJobRender>& renders, unsigned threads,
                      const std::string& dir) {
  std::vector<float> verts;
  verts.reserve(scene.triangles.size() * 9);
  for (const RgTriangle& t : scene.triangles)
    for (const float* v : {t.v0, t.v1, t.v2}) verts.insert(verts.end(), v, v + 3);
  std::vector<int32_t> mats(scene.tri_material.begin(), scene.tri_material.end());
  write_raw(dir + "/vertices.f32", verts);
  write_raw(dir + "/materials.i32", mats);

  nlohmann::json j;
  j["what"] = "a rastergi scene for bench/harness/cycles_render.py (blender -b)";
  j["scene"] = scene.name;
  j["triangles"] = scene.triangles.size();
  j["vertices_file"] = "vertices.f32";
  j["materials_file"] = "materials.i32";
  for (std::size_t i = 0; i < scene.materials.size(); ++i) {
    const RgMaterial& m = scene.materials[i];
    j["materials"].push_back({{"name", scene.material_names.at(i)},
                              {"type", material_type(m.type)},
                              {"color", {m.color[0], m.color[1], m.color[2]}},
                              {"emission", {m.emission[0], m.emission[1], m.emission[2]}},
                              {"ior", m.ior}});
  }
  const RgCamera cam = make_camera(scene.camera, width, height);
  auto unit = [](const float* v) {
    const glm::vec3 u = glm::normalize(glm::vec3(v[0], v[1], v[2]));
    return nlohmann::json::array({u.x, u.y, u.z});
  };
  // Near and far planes far enough out that they clip nothing the path tracer sees.
  const glm::vec3 lo = scene.bounds_min(), hi = scene.bounds_max(), eye = scene.camera.eye;
  const float extent = glm::length(hi - lo) + glm::length(eye - 0.5f * (lo + hi));
  j["camera"] = {{"eye", {eye.x, eye.y, eye.z}},
                 {"forward", unit(cam.forward)},
                 {"right", unit(cam.right)},
                 {"up", unit(cam.up)},
                 {"fov_y_rad", glm::radians(scene.camera.fov_y_deg)},
                 {"clip_start", std::max(1e-6f, 1e-6f * extent)},
                 {"clip_end", 10.0f * extent}};
  j["width"] = width;
  j["height"] = height;
  // Cycles counts the bounces after the first hit (0: direct light only), our max_depth
  // the hits (1: direct light only); 1024 is Cycles' limit.
  j["max_bounces"] = std::clamp(scene.settings.max_depth, 1u, 1025u) - 1u;
  j["threads"] = threads ? threads : std::max(1u, std::thread::hardware_concurrency());
  for (std::size_t i = 0; i < renders.size(); ++i)
    j["renders"].push_back({{"spp", renders[i].spp},
                            {"seed", renders[i].seed},
                            {"image", "cycles-" + std::to_string(i) + ".exr"}});
  write_text(dir + "/cycles-job.json", j.dump(2) + "\n");
}

std::vector<CyclesRender> render_cycles(const Scene& scene, int width, int height,
                                        const std::vector<CyclesJobRender>& renders,
                                        const CyclesSettings& settings, const std::string& dir) {
  if (settings.blender.empty()) throw Error("no blender to render the Cycles peer with");
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw Error(dir + ": cannot create the Cycles peer's folder: " + ec.message());
  // A folder used before must not lend its results to a Blender that wrote none.
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string n = e.path().filename().string();
    if (n == "cycles-result.json" || (n.rfind("cycles-", 0) == 0 && e.path().extension() == ".exr"))
      fs::remove(e.path(), ec);
  }
  write_cycles_job(scene, width, height, renders, settings.threads, dir);
  const std::string script = dir + "/cycles_render.py";
  write_text(script, std::string(embedded_file("bench/harness/cycles_render.py").text()));
  const int rc = run_process({settings.blender, "-b", "--factory-startup", "-noaudio", "--python",
                              script, "--python-exit-code", "3", "--", dir},
                             {}, settings.quiet);
  const std::string result_file = dir + "/cycles-result.json";
  std::ifstream f(result_file);
  if (rc != 0 || !f)
    throw Error(settings.blender + " (Cycles peer, " + scene.name + ") failed with exit status " +
                std::to_string(rc) + "; its job is in " + dir);
  std::vector<CyclesRender> out;
  try {
    const nlohmann::json j = nlohmann::json::parse(f);
    for (const nlohmann::json& r : j.at("renders")) {
      CyclesRender c;
      c.spp = r.at("spp").get<unsigned>();
      c.seed = r.at("seed").get<unsigned>();
      c.seconds = r.at("seconds").get<double>();
      c.image = read_image(dir + "/" + r.at("image").get<std::string>());
      if (c.image.width != width || c.image.height != height)
        throw Error(dir + "/" + r.at("image").get<std::string>() + ": Cycles wrote a " +
                    std::to_string(c.image.width) + "x" + std::to_string(c.image.height) +
                    " image, not " + std::to_string(width) + "x" + std::to_string(height));
      out.push_back(std::move(c));
    }
  } catch (const nlohmann::json::exception& e) {
    throw Error(result_file + ": " + e.what());
  }
  if (out.size() != renders.size())
    throw Error(result_file + ": " + std::to_string(out.size()) + " renders, not " +
                std::to_string(renders.size()));
  return out;
}

}  // namespace rg
