// The OBJ models Debian ships for assimp's tests (package assimp-testmodels,
// /usr/share/assimp/models/OBJ) through the scene loader, each as a user would try it:
// in a scene JSON with a camera, with a small light quad appended to the OBJ. Each
// file's outcome is checked against the table below, which is the documentation of
// what the loader accepts, approximates (with a warning) and refuses: loaded (its
// triangle and material counts and the warnings it must give) or refused (the file,
// line and reason of the error). The triangle counts are also held against an
// independent count of the faces in the file.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "host/base/error.h"
#include "host/scene/scene.h"

namespace rg {
namespace {

namespace fs = std::filesystem;
const fs::path kCorpus = "/usr/share/assimp/models/OBJ";

std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// The corpus on disk, with the scene JSON, the OBJ with its light and the light's MTL
// in memory beside it.
class CorpusFiles : public SceneFiles {
 public:
  std::map<std::string, std::string> overlay;
  std::string read(const std::string& path) const override {
    if (auto it = overlay.find(path); it != overlay.end()) return it->second;
    if (!fs::is_regular_file(path)) throw Error(path + ": no such file");
    return read_file(path);
  }
  std::string join(const std::string& dir, const std::string& name) const override {
    return (fs::path(dir) / name).lexically_normal().string();
  }
};

// `text` in the OBJ's own encoding (UTF-16 with a mark, as box_UTF16BE.obj is).
std::string encoded_like(const std::string& obj, const std::string& text) {
  const bool be = obj.size() >= 2 && obj[0] == '\xfe' && obj[1] == '\xff';
  const bool le = obj.size() >= 2 && obj[0] == '\xff' && obj[1] == '\xfe';
  if (!be && !le) return text;
  std::string out;
  for (char c : text) out += be ? std::string{'\0', c} : std::string{c, '\0'};
  return out;
}

constexpr const char* kLight =
    "\nmtllib rg_light.mtl\nv -0.1 5 -0.1\nv 0.1 5 -0.1\nv 0.1 5 0.1\nv -0.1 5 0.1\n"
    "usemtl rg_light\nf -1 -2 -3 -4\n";

struct Outcome {
  bool loaded = false;
  std::size_t triangles = 0, materials = 0;  // the model's, without the light
  std::string error;                         // refused: the whole message
  std::vector<std::string> warnings;
};

Outcome load_wrapped(const std::string& name) {
  const std::string dir = kCorpus.string();
  CorpusFiles files;
  const std::string obj = read_file(kCorpus / name);
  files.overlay[dir + "/" + name] = obj + encoded_like(obj, kLight);
  files.overlay[dir + "/rg_light.mtl"] = "newmtl rg_light\nKd 0 0 0\nKe 10 10 10\n";
  files.overlay[dir + "/scene.json"] =
      R"({"obj": ")" + name +
      R"(", "camera": {"eye": [0, 0, 10], "look_at": [0, 0, 0], "up": [0, 1, 0], "fov_y": 40}})";
  Outcome o;
  try {
    const Scene s = load_scene_from(files, dir + "/scene.json");
    o.loaded = true;
    o.triangles = s.triangles.size() - 2;
    o.materials = s.materials.size() - 1;
    for (const std::string& w : s.warnings) o.warnings.push_back(w);
  } catch (const Error& e) {
    o.error = e.what();
  }
  return o;
}

// Triangles the file's faces make (n - 2 for an n-gon), from its text alone.
std::size_t fan_triangles(const std::string& text) {
  std::istringstream in(text);
  std::size_t n = 0;
  for (std::string line; std::getline(in, line);) {
    std::istringstream l(line.substr(0, line.find('#')));
    std::string k;
    if (!(l >> k) || k != "f") continue;
    std::size_t v = 0;
    for (std::string t; l >> t;) ++v;
    n += v >= 3 ? v - 2 : 0;
  }
  return n;
}

// N of the loader's "N zero-area triangle(s) skipped" warning, or 0.
std::size_t skipped_degenerate(const Outcome& o) {
  const std::string tail = " zero-area triangle(s) skipped";
  for (const std::string& w : o.warnings) {
    const std::size_t end = w.find(tail);
    if (end == std::string::npos) continue;
    const std::size_t begin = w.find_last_not_of("0123456789", end - 1) + 1;
    return std::stoul(w.substr(begin, end - begin));
  }
  return 0;
}

struct Expect {
  const char* file;
  bool loaded;
  std::size_t triangles, materials;
  // loaded: substrings each warning list must hold; refused: of the error.
  std::vector<std::string> messages;
};

const char* kDefault = "get the default material (Lambert, albedo 0.8)";
const char* kDefault1 = "gets the default material (Lambert, albedo 0.8)";

// clang-format off
const std::vector<Expect> kTable = {
  // Faces without any `usemtl`: the default material.
  {"WusonOBJ.obj", true, 3732, 1, {"WusonOBJ.obj:4205: 3732 faces before any 'usemtl' " + std::string(kDefault)}},
  {"cube_with_vertexcolors.obj", true, 12, 1, {"cube_with_vertexcolors.obj:19: 12 faces before any 'usemtl' " + std::string(kDefault)}},
  {"cube_with_vertexcolors_uni.obj", true, 12, 1, {"cube_with_vertexcolors_uni.obj:19: 12 faces before any 'usemtl' " + std::string(kDefault)}},
  {"multiple_spaces.obj", true, 1, 1, {"multiple_spaces.obj:11: 1 face before any 'usemtl' " + std::string(kDefault1)}},
  // A `usemtl` of a material no library defines: the default material.
  {"box.obj", true, 12, 1, {"box.obj:22: usemtl 'Default': no such material in the mtllib file(s); its 6 faces " + std::string(kDefault)}},
  {"box_longline.obj", true, 478, 1, {"box_longline.obj:22: usemtl 'Defauli", "no such material", "box_longline.obj: 466 zero-area triangle(s) skipped"}},
  {"box_without_lineending.obj", true, 12, 1, {"box_without_lineending.obj:22: usemtl 'Default': no such material"}},
  {"testmixed.obj", true, 12, 1, {"testmixed.obj:15: 'l' statements are ignored", "testmixed.obj:23: 'p' statements are ignored", "testmixed.obj:14: usemtl 'Default': no such material"}},
  {"cube_usemtl.obj", true, 12, 3, {"cube_usemtl.obj:21: usemtl 'mtl3': no such material in the mtllib file(s); its 2 faces " + std::string(kDefault)}},
  // A library that cannot be read.
  {"cube_mtllib_after_g.obj", true, 12, 1, {"cube_mtllib_after_g.obj:2: mtllib: ", "cube_mtllib_after_g.mat: no such file (its materials are unknown)", "cube_mtllib_after_g.obj:3: usemtl 'MyMaterial': no such material in the mtllib file(s) (mtllib 'cube_mtllib_after_g.mat' could not be read); its 12 faces " + std::string(kDefault)}},
  // Material names with spaces, and empty ones.
  {"box_mat_with_spaces.obj", true, 12, 1, {"box_spaces.mtl:3: material 'Material name with many, many spaces': Ks ignored"}},
  {"space_in_material_name.obj", true, 64, 1, {}},
  {"empty_mat.obj", true, 256, 1, {"empty_mat.mtl:3: 'newmtl' without a name", "empty_mat.obj:233: 'usemtl' without a name: it names the material whose 'newmtl' has none"}},
  // UTF-16.
  {"box_UTF16BE.obj", true, 12, 1, {"box_UTF16BE.obj: UTF-16 (big-endian) text read as UTF-8", "box_UTF16BE.obj:22: usemtl 'Default': no such material"}},
  // Numbers tinyobjloader would not read as written.
  {"number_formats.obj", false, 0, 0, {"number_formats.obj:11: malformed vertex coordinate '3.1+e2': not a number (numbers are decimal, with an optional exponent: 12, -0.5, 2., .5, 3.1e+2)"}},
  // Polygons, lines, points, textures: loaded, with a warning for what is ignored.
  {"concave_polygon.obj", true, 64, 1, {}},
  {"point_cloud.obj", true, 0, 0, {}},
  {"regr01.obj", true, 2706, 12, {"regr01.mtl:91: material 'Windows': d/Tr (dissolve) ignored", "regr01.obj: 4 zero-area triangle(s) skipped"}},
  {"regr_3429812.obj", true, 4, 1, {"regr_3429812.mtl:8: 'Km' is ignored"}},
  {"spider.obj", true, 1312, 4, {"spider.mtl:10: 'map_Kd' is ignored", "spider.obj: 56 zero-area triangle(s) skipped"}},
  {"testline.obj", true, 0, 0, {"testline.obj:15: 'l' statements are ignored"}},
  {"testpoints.obj", true, 0, 0, {"testpoints.obj:15: 'p' statements are ignored"}},
};
// clang-format on

TEST(ObjCorpus, EveryAssimpTestModelHasItsDocumentedOutcome) {
  ASSERT_TRUE(fs::is_directory(kCorpus))
      << kCorpus << " is missing: install the Debian package assimp-testmodels (.ci/packages)";
  std::map<std::string, const Expect*> table;
  for (const Expect& e : kTable) table[e.file] = &e;
  std::size_t seen = 0;
  std::printf("%-32s %-8s %9s %9s  %s\n", "file", "outcome", "triangles", "materials",
              "first message");
  for (const auto& entry : fs::directory_iterator(kCorpus)) {
    const std::string name = entry.path().filename().string();
    if (entry.path().extension() != ".obj") continue;
    ++seen;
    const Outcome o = load_wrapped(name);
    std::printf(
        "%-32s %-8s %9zu %9zu  %s\n", name.c_str(), o.loaded ? "loaded" : "refused", o.triangles,
        o.materials,
        o.loaded ? (o.warnings.empty() ? "" : o.warnings.front().c_str()) : o.error.c_str());
    for (std::size_t i = 1; o.loaded && i < o.warnings.size(); ++i)
      std::printf("%-32s %-8s %9s %9s  %s\n", "", "", "", "", o.warnings[i].c_str());
    const auto it = table.find(name);
    if (it == table.end()) {
      ADD_FAILURE() << name << ": not in the table";
      continue;
    }
    const Expect& e = *it->second;
    ASSERT_EQ(o.loaded, e.loaded) << name << ": " << o.error;
    if (e.loaded) {
      EXPECT_EQ(o.triangles, e.triangles) << name;
      EXPECT_EQ(o.materials, e.materials) << name;
      // Every face's triangles are either loaded or reported as skipped.
      if (name != "box_UTF16BE.obj") {
        EXPECT_EQ(o.triangles + skipped_degenerate(o), fan_triangles(read_file(kCorpus / name)))
            << name;
      }
      for (const std::string& m : e.messages) {
        bool found = false;
        for (const std::string& w : o.warnings) found = found || w.find(m) != std::string::npos;
        EXPECT_TRUE(found) << name << ": no warning holds '" << m << "'";
      }
    } else {
      for (const std::string& m : e.messages)
        EXPECT_NE(o.error.find(m), std::string::npos) << name << ": " << o.error;
    }
  }
  EXPECT_EQ(seen, kTable.size()) << "the table lists files the corpus does not have";
}

// --strict refuses every file the loader approximates, naming the first approximation.
TEST(ObjCorpus, StrictRefusesWhatWouldBeApproximated) {
  ASSERT_TRUE(fs::is_directory(kCorpus)) << "install assimp-testmodels";
  // box.obj: a material no library defines.
  CorpusFiles files;
  const std::string dir = kCorpus.string();
  const std::string obj = read_file(kCorpus / "box.obj");
  files.overlay[dir + "/box.obj"] = obj + kLight;
  files.overlay[dir + "/rg_light.mtl"] = "newmtl rg_light\nKe 10 10 10\n";
  files.overlay[dir + "/scene.json"] =
      R"({"obj": "box.obj", "camera": {"eye": [0, 0, 10], "look_at": [0, 0, 0], "up": [0, 1, 0], "fov_y": 40}})";
  EXPECT_NO_THROW(load_scene_from(files, dir + "/scene.json"));
  try {
    load_scene_from(files, dir + "/scene.json", LoadOptions{.strict = true});
    ADD_FAILURE() << "--strict loaded box.obj";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("box.obj:22: usemtl 'Default': no such material"), std::string::npos)
        << what;
    EXPECT_NE(what.find("--strict"), std::string::npos) << what;
  }
}

}  // namespace
}  // namespace rg
