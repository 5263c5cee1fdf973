// Reference parts: their files, their identity, their merge (see reference_part.h).
#include "host/reference/reference_part.h"

#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "host/base/embedded_files.h"
#include "host/base/error.h"
#include "host/base/output.h"

#ifndef RASTERGI_VERSION
#define RASTERGI_VERSION "unknown"
#endif

namespace rg {
namespace {

// FNV-1a, 64 bits: stable across machines and builds, which std::hash is not.
struct Fnv {
  std::uint64_t h = 14695981039346656037ull;
  void bytes(const void* p, std::size_t n) {
    const auto* b = static_cast<const unsigned char*>(p);
    for (std::size_t i = 0; i < n; ++i) h = (h ^ b[i]) * 1099511628211ull;
  }
  template <class T>
  void vec(const std::vector<T>& v) {
    const std::uint64_t n = v.size();
    bytes(&n, sizeof n);
    if (!v.empty()) bytes(v.data(), v.size() * sizeof(T));
  }
};

std::string hex(std::uint64_t v) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(v));
  return buf;
}

std::string read_bytes(const std::string& path, const std::string& what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(what + ": cannot read " + path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

std::uint64_t scene_content_hash(const Scene& scene) {
  Fnv f;
  f.vec(scene.triangles);
  f.vec(scene.tri_material);
  f.vec(scene.materials);
  const CameraDesc& c = scene.camera;
  for (const glm::vec3& v : {c.eye, c.look_at, c.up}) f.bytes(&v[0], 3 * sizeof(float));
  f.bytes(&c.fov_y_deg, sizeof c.fov_y_deg);
  return f.h;
}

std::string tracer_version() {
  Fnv f;
  for (const EmbeddedFile& e : embedded_files()) {
    if (std::strncmp(e.path, "cl/", 3) != 0) continue;
    f.bytes(e.path, std::strlen(e.path));
    f.bytes(e.data, e.size);
  }
  return std::string(RASTERGI_VERSION) + "+cl." + hex(f.h);
}

PartKey part_key(const Scene& scene, const ReferenceOptions& o, int width, int height) {
  return {scene.name, scene_content_hash(scene), o.spp, o.seed, o.max_depth, width, height,
          o.parts,    tracer_version()};
}

void write_part(const std::string& dir, const ReferencePart& p) {
  nlohmann::json j;
  j["what"] = "a part of a rastergi reference render: merge all parts with `rastergi merge`";
  j["scene"] = p.key.scene;
  j["source"] = p.source;
  j["scene_hash"] = hex(p.key.scene_hash);
  j["spp"] = p.key.spp;
  j["seed"] = p.key.seed;
  j["max_depth"] = p.key.max_depth;
  j["resolution"] = {p.key.width, p.key.height};
  j["part"] = p.index + 1;
  j["parts"] = p.key.parts;
  j["tracer"] = p.key.tracer;
  j["device"] = p.device;
  j["seconds"] = p.seconds;
  j["samples"] = p.sums.spp();
  write_text(dir + "/part.json", j.dump(2) + "\n");
  const std::string bytes = p.sums.serialize();
  std::ofstream out(dir + "/sums.bin", std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!out) throw Error(dir + "/sums.bin: cannot be written");
}

ReferencePart read_part(const std::string& dir) {
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec))
    throw Error(dir + ": not a folder (a part is the folder `rastergi reference --part` wrote)");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(read_bytes(dir + "/part.json", dir));
    ReferencePart p;
    p.key.scene = j.at("scene").get<std::string>();
    p.key.scene_hash = std::stoull(j.at("scene_hash").get<std::string>(), nullptr, 16);
    p.key.spp = j.at("spp").get<unsigned>();
    p.key.seed = j.at("seed").get<unsigned>();
    p.key.max_depth = j.at("max_depth").get<unsigned>();
    p.key.width = j.at("resolution").at(0).get<int>();
    p.key.height = j.at("resolution").at(1).get<int>();
    p.key.parts = j.at("parts").get<unsigned>();
    p.key.tracer = j.at("tracer").get<std::string>();
    const unsigned part = j.at("part").get<unsigned>();
    if (part < 1 || part > p.key.parts)
      throw Error(dir + "/part.json: part " + std::to_string(part) + " of " +
                  std::to_string(p.key.parts));
    p.index = part - 1;
    p.device = j.value("device", "");
    p.source = j.value("source", "");
    p.seconds = j.value("seconds", 0.0);
    p.sums = ReferenceSums::deserialize(read_bytes(dir + "/sums.bin", dir), dir + "/sums.bin");
    if (p.sums.width() != p.key.width || p.sums.height() != p.key.height)
      throw Error(dir + ": sums.bin is not the size part.json gives");
    return p;
  } catch (const nlohmann::json::exception& e) {
    throw Error(dir + "/part.json: " + e.what());
  } catch (const std::invalid_argument&) {
    throw Error(dir + "/part.json: scene_hash is not a hexadecimal number");
  } catch (const std::out_of_range&) {
    throw Error(dir + "/part.json: scene_hash is not a hexadecimal number");
  }
}

ReferencePart merge_parts(std::vector<ReferencePart> parts, const std::vector<std::string>& names) {
  if (parts.empty()) throw Error("merge: no parts given");
  const PartKey& k = parts[0].key;
  const std::string& first = names[0];
  std::vector<int> seen(k.parts, -1);
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const PartKey& o = parts[i].key;
    auto differs = [&](const std::string& what, const std::string& theirs,
                       const std::string& ours) {
      throw Error(names[i] + ": a part of another run: its " + what + " is " + theirs + ", not " +
                  ours + " as in " + first);
    };
    if (o.scene_hash != k.scene_hash)
      differs("scene", o.scene + " (content " + hex(o.scene_hash) + ")",
              k.scene + " (content " + hex(k.scene_hash) + ")");
    if (o.spp != k.spp) differs("spp", std::to_string(o.spp), std::to_string(k.spp));
    if (o.seed != k.seed) differs("seed", std::to_string(o.seed), std::to_string(k.seed));
    if (o.max_depth != k.max_depth)
      differs("max depth", std::to_string(o.max_depth), std::to_string(k.max_depth));
    if (o.width != k.width || o.height != k.height)
      differs("resolution", std::to_string(o.width) + "x" + std::to_string(o.height),
              std::to_string(k.width) + "x" + std::to_string(k.height));
    if (o.parts != k.parts) differs("part count", std::to_string(o.parts), std::to_string(k.parts));
    if (o.tracer != k.tracer) differs("tracer version", o.tracer, k.tracer);
    const unsigned idx = parts[i].index;
    if (seen[idx] >= 0)
      throw Error(names[i] + ": part " + std::to_string(idx + 1) + " of " +
                  std::to_string(k.parts) + " given twice (also " + names[seen[idx]] + ")");
    seen[idx] = static_cast<int>(i);
  }
  std::string missing;
  for (unsigned i = 0; i < k.parts; ++i)
    if (seen[i] < 0) missing += (missing.empty() ? "" : ", ") + std::to_string(i + 1);
  if (!missing.empty())
    throw Error("merge: part(s) " + missing + " of " + std::to_string(k.parts) +
                " missing (given: " + std::to_string(parts.size()) + ")");
  ReferencePart out;
  out.key = k;
  out.source = parts[0].source;
  out.sums = ReferenceSums(k.width, k.height);
  std::set<std::string> devices;
  for (const ReferencePart& p : parts) {
    out.sums.merge(p.sums);
    out.seconds += p.seconds;
    if (devices.insert(p.device).second) out.device += (out.device.empty() ? "" : "; ") + p.device;
  }
  if (out.sums.spp() != k.spp)
    throw Error("merge: the parts hold " + std::to_string(out.sums.spp()) + " spp, not " +
                std::to_string(k.spp));
  return out;
}

}  // namespace rg
