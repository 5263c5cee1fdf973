// Runs the rastergi binary on bad input: each case must exit non-zero with a message
// that names the file and line, field or object, and leave no output behind. And one
// good run of each subcommand.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "tests/test_scenes.h"

namespace {

namespace fs = std::filesystem;

struct Result {
  int code;
  std::string out;
};

// `env` goes before the binary, e.g. "OCL_ICD_VENDORS=/nonexistent".
Result run(const std::string& args, const std::string& env = "") {
  std::string cmd = env + " " + std::string(RASTERGI_BIN) + " -q " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  std::array<char, 4096> buf;
  while (std::size_t n = std::fread(buf.data(), 1, buf.size(), p)) out.append(buf.data(), n);
  int status = pclose(p);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status), out};
}

const char* kGoodObj =
    "mtllib s.mtl\n"
    "usemtl floor\n"
    "v -1 0 -1\nv 1 0 -1\nv 1 0 1\nv -1 0 1\n"
    "f 1 4 3 2\n"
    "usemtl lamp\n"
    "v -0.2 1 -0.2\nv 0.2 1 -0.2\nv 0.2 1 0.2\nv -0.2 1 0.2\n"
    "f 5 6 7 8\n";
const char* kGoodMtl = "newmtl floor\nKd 0.5 0.5 0.5\nnewmtl lamp\nKd 0 0 0\nKe 5 5 5\n";
const char* kGoodJson =
    R"({"obj": "s.obj", "camera": {"eye": [0, 0.5, -3], "look_at": [0, 0.3, 0], "up": [0, 1, 0],
  "fov_y": 40}, "resolution": [16, 16], "render": {"spp": 2}})";

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("rastergi_cli_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    write("s.obj", kGoodObj);
    write("s.mtl", kGoodMtl);
    write("scene.json", kGoodJson);
  }
  void TearDown() override { fs::remove_all(dir_); }
  void write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name) << text;
  }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  // Runs `reference` on the scene and expects failure with every `needle` in the message.
  void expect_error(std::initializer_list<std::string> needles, const std::string& extra = "") {
    Result r = run("reference " + path("scene.json") + " -o " + path("out") + " " + extra);
    EXPECT_NE(r.code, 0) << r.out;
    EXPECT_LT(r.code, 128) << "crashed: " << r.out;
    for (const std::string& n : needles)
      EXPECT_NE(r.out.find(n), std::string::npos) << "missing '" << n << "' in: " << r.out;
    EXPECT_FALSE(fs::exists(dir_ / "out" / "total.exr")) << "output left behind";
  }
  fs::path dir_;
};

TEST_F(Cli, GoodSceneRendersAndCompares) {
  Result r = run("reference " + path("scene.json") + " -o " + path("out"));
  ASSERT_EQ(r.code, 0) << r.out;
  for (const char* f : {"total.exr", "total.png", "emitted.exr", "direct.exr", "caustic.exr",
                        "indirect.exr", "variance.exr", "reference.json"})
    EXPECT_TRUE(fs::exists(dir_ / "out" / f)) << f;
  EXPECT_NE(r.out.find("samples/s"), std::string::npos) << r.out;
  Result c = run("compare " + path("out/total.exr") + " " + path("out/total.exr"));
  EXPECT_EQ(c.code, 0) << c.out;
  EXPECT_NE(c.out.find("relMSE 0 "), std::string::npos) << c.out;
}

// The default render: every term's image and the stage table.
TEST_F(Cli, DefaultRenderWritesTermsAndStageTimes) {
  Result r =
      run("render -o " + path("out") +
          " --spp 1 --width 32 --height 32 --photons 10000 --light-samples 4 --directions 16");
  ASSERT_EQ(r.code, 0) << r.out;
  for (const char* f : {"total.png", "total.exr", "emitted.exr", "direct.exr", "caustic.exr",
                        "indirect.exr", "albedo.exr", "normal.exr", "depth.exr", "render.json"})
    EXPECT_TRUE(fs::exists(dir_ / "out" / f)) << f;
  for (const char* stage :
       {"photon maps", "irradiance on the model", "G-buffer", "selective AA", "gather points",
        "emitted", "direct light", "final gather (lists)", "caustics", "composite"})
    EXPECT_NE(r.out.find(stage), std::string::npos) << stage << "\n" << r.out;
}

// A render to a target error: the pilot and the rounds in render.json, the target's
// verdict on stderr.
TEST_F(Cli, TargetErrorRendersAndRecordsItsRounds) {
  const Result r = run("render " + path("scene.json") + " -o " + path("out") +
                       " --target-error 0.02 --width 24 --height 24");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("target met"), std::string::npos) << r.out;
  std::ifstream in(dir_ / "out" / "render.json");
  std::string json((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (const char* f : {"\"target\"", "\"rounds\"", "\"estimated_relmse\"", "--target-error 0.02"})
    EXPECT_NE(json.find(f), std::string::npos) << f;
}

// An output folder that cannot be written fails before any work: before the scene is
// even read (the scene named here does not exist, and that is not what is reported).
TEST_F(Cli, UnwritableOutputFolderFailsFirst) {
  write("a_file", "x");
  for (const char* cmd : {"render", "reference", "photons", "bench"}) {
    const Result r = run(std::string(cmd) + " " + path("nope.json") + " -o " + path("a_file/out"));
    EXPECT_EQ(r.code, 1) << cmd << ": " << r.out;
    EXPECT_NE(r.out.find(path("a_file/out") + ": cannot create output folder"), std::string::npos)
        << cmd << ": " << r.out;
    EXPECT_EQ(r.out.find("nope.json"), std::string::npos) << cmd << ": " << r.out;
  }
  if (geteuid() != 0) {  // root writes anywhere
    fs::create_directories(dir_ / "locked");
    fs::permissions(dir_ / "locked", fs::perms::owner_read | fs::perms::owner_exec);
    const Result r = run("render " + path("nope.json") + " -o " + path("locked"));
    EXPECT_EQ(r.code, 1) << r.out;
    EXPECT_NE(r.out.find(path("locked") + ": cannot write into the output folder"),
              std::string::npos)
        << r.out;
    fs::permissions(dir_ / "locked", fs::perms::owner_all);
  }
}

// A folder where the mesh file belongs is named as a folder (it used to read as an
// empty OBJ without a material library).
TEST_F(Cli, FolderGivenAsTheMeshFile) {
  fs::create_directories(dir_ / "mesh.obj");
  std::string j = kGoodJson;
  write("scene.json", j.replace(j.find("s.obj"), 5, "mesh.obj"));
  expect_error({"mesh.obj: is a folder, not a file"});
}

// Each format's bad input reaches the user the same way: the file, the line or object,
// the reason, and exit status 1 before any work.
TEST_F(Cli, BadGltfAndMitsubaFilesExitWithTheirErrors) {
  fs::copy_file(rg::test::source_path("scenes/cornell-box-gltf/cornell-box.gltf"),
                dir_ / "box.gltf");  // without its .bin
  Result r = run("render " + path("box.gltf") + " -o " + path("out"));
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("box.gltf: glTF: File not found : cornell-box.bin"), std::string::npos)
      << r.out;
  write("m.xml",
        "<scene version=\"3.0.0\">\n  <sensor type=\"perspective\"/>\n  <emitter type=\"point\"/>\n"
        "</scene>\n");
  r = run("render " + path("m.xml") + " -o " + path("out"));
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("m.xml:3: <emitter type=\"point\">"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(dir_ / "out" / "total.exr"));
}

TEST_F(Cli, MissingSceneFile) {
  Result r = run("reference " + path("nope.json") + " -o " + path("out"));
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("nope.json: no such file"), std::string::npos) << r.out;
}

TEST_F(Cli, MissingObjNamesTheJsonField) {
  std::string j = kGoodJson;
  write("scene.json", j.replace(j.find("s.obj"), 5, "x.obj"));
  expect_error({"scene.json", "obj:", "x.obj: no such file"});
}

// A missing library is a warning and its materials' faces get the default material;
// with no emitter left that is still an error, and --strict refuses it at the mtllib.
TEST_F(Cli, MissingMtl) {
  write("s.obj", std::string("mtllib gone.mtl\n") + (kGoodObj + 13));
  expect_error({"s.obj:1:", "gone.mtl: no such file", "--strict"}, "--strict");
  expect_error({"scene has no emitter", "mtllib gone.mtl could not be read"});
}

TEST_F(Cli, MalformedObjLine) {
  write("s.obj",
        std::string(kGoodObj).replace(std::string(kGoodObj).find("v 1 0 -1"), 8, "v 1 x -1"));
  expect_error({"s.obj:4:", "'x'", "not a number"});
}

TEST_F(Cli, NanVertex) {
  write("s.obj",
        std::string(kGoodObj).replace(std::string(kGoodObj).find("v 1 0 1"), 7, "v 1 nan 1"));
  expect_error({"s.obj:5:", "not a finite number"});
}

TEST_F(Cli, InfVertex) {
  write("s.obj",
        std::string(kGoodObj).replace(std::string(kGoodObj).find("v 1 0 1"), 7, "v 1 0 -inf"));
  expect_error({"s.obj:5:", "not a finite number"});
}

TEST_F(Cli, FaceIndexOutOfRange) {
  write("s.obj", std::string(kGoodObj) + "f 1 2 99\n");
  expect_error({"s.obj:14:", "index 99 out of range (8 vertices so far)"});
}

TEST_F(Cli, NanInMtl) {
  write("s.mtl", "newmtl floor\nKd 0.5 nan 0.5\nnewmtl lamp\nKe 5 5 5\n");
  expect_error({"s.mtl:2:", "not a finite number"});
}

TEST_F(Cli, SceneWithoutEmitter) {
  write("s.mtl", "newmtl floor\nKd 0.5 0.5 0.5\nnewmtl lamp\nKd 0.5 0.5 0.5\n");
  expect_error({"scene.json", "no emitter"});
}

TEST_F(Cli, UnknownMaterialModel) {
  write("s.mtl", std::string(kGoodMtl) + "illum 4\n");
  expect_error({"s.mtl", "material 'lamp'", "illum 4 is not supported"});
}

// An unknown material is a warning naming its line and face count, and the render
// goes on with the default material; --strict makes it an error.
TEST_F(Cli, FaceWithoutMaterial) {
  write("s.obj", std::string(kGoodObj) + "o stray\nusemtl nothere\nf 1 2 3\n");
  expect_error({"s.obj:15:", "usemtl 'nothere'", "no such material", "--strict"}, "--strict");
  Result r = run("reference " + path("scene.json") + " -o " + path("out") + " --spp 1");
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("warning: " + path("s.obj") +
                       ":15: usemtl 'nothere': no such material in the mtllib file(s); its 1 "
                       "face gets the default material (Lambert, albedo 0.8)"),
            std::string::npos)
      << r.out;
}

TEST_F(Cli, BadJsonField) {
  write("scene.json", std::string(kGoodJson).replace(std::string(kGoodJson).find("40"), 2, "-5"));
  expect_error({"scene.json", "camera.fov_y", "(0, 180)"});
}

TEST_F(Cli, UnknownJsonField) {
  write("scene.json",
        std::string(kGoodJson).replace(std::string(kGoodJson).find("\"render\""), 8, "\"rendr\""));
  expect_error({"scene.json", "rendr", "unknown field"});
}

TEST_F(Cli, MalformedJson) {
  write("scene.json", std::string(kGoodJson).substr(0, 60));
  expect_error({"scene.json", "invalid JSON", "line"});
}

TEST_F(Cli, AbsurdSettingsAreRefused) {
  expect_error({"--spp"}, "--spp 0");
  expect_error({"--width"}, "--width 100000");
  write("scene.json",
        std::string(kGoodJson).replace(std::string(kGoodJson).find("[16, 16]"), 8, "[0, 16]"));
  expect_error({"scene.json", "resolution[0]"});
}

// The render's settings: each absurd value is named in the message, and nothing is
// written.
TEST_F(Cli, AbsurdRenderSettingsAreRefused) {
  auto expect = [&](const std::string& flags, const std::string& needle) {
    Result r = run("render " + path("scene.json") + " -o " + path("out") + " " + flags);
    EXPECT_NE(r.code, 0) << flags << ": " << r.out;
    EXPECT_LT(r.code, 128) << "crashed: " << r.out;
    EXPECT_NE(r.out.find(needle), std::string::npos) << flags << ": " << r.out;
    EXPECT_FALSE(fs::exists(dir_ / "out" / "total.exr")) << flags << ": output left behind";
  };
  expect("--photons 0", "--photons");
  expect("--photons 1000000000000", "--photons");
  expect("--caustic-photons -5", "--caustic-photons");
  expect("--width 0", "--width");
  expect("--height 100000", "--height");
  expect("--light-samples 0", "--light-samples");
  expect("--directions 0", "--directions");
  expect("--gather-res 100000", "--gather-res");
  expect("--spp nan", "--spp");
  expect("--irradiance-spacing -1", "--irradiance-spacing");
  expect("--target-error 0", "--target-error");
  expect("--time-limit -3", "--time-limit");
  expect("--target-error 1e-3 --time-limit 5", "give one of them");
  expect("--target-error 1e-3 --directions 64", "--directions with --target-error");
  expect("--time-limit 5 --photons 1000", "--photons with --time-limit");
  write("scene.json",
        std::string(kGoodJson).replace(std::string(kGoodJson).find("40}"), 3, "-40}"));
  expect("", "camera.fov_y");
}

// Files cut short, as by a failed copy: each still gets a message naming the file (and
// the line where there is one), never a picture of half a scene.
TEST_F(Cli, TruncatedObjAndMtl) {
  const std::string obj(kGoodObj), mtl(kGoodMtl);
  write("s.obj", obj.substr(0, obj.rfind("7 8")));  // the lamp's face cut to "f 5 6 "
  expect_error({"s.obj:13", "face needs at least 3 vertices"});
  write("s.obj", obj.substr(0, obj.rfind("usemtl lamp")));  // the lamp cut off whole
  expect_error({"no emitter", "s.obj"});
  write("s.obj", obj.substr(0, obj.rfind("0.2\nf 5")) + "\nf 5 6 7 8\n");  // "v -0.2 1 -"
  expect_error({"s.obj:12"});
  write("s.obj", obj);
  write("s.mtl", mtl.substr(0, mtl.size() - 3));  // "Ke 5 5"
  expect_error({"s.mtl:5", "'Ke'"});
}

// A scene whose irradiance lattice cannot fit the device (here 20000 quads at the finest
// level: 5.3G samples, beyond the 32-bit sample indices and any device's storage buffer)
// is refused once the spacing is known, before anything is allocated or estimated for
// it, naming the setting to change. (On lavapipe, whose storage buffer holds 11M samples,
// a scene a hundred times smaller is refused the same way, naming the device's limit.)
TEST_F(Cli, LatticeTooLargeForTheDeviceIsRefused) {
  std::string obj(kGoodObj);
  for (int q = 0; q < 20000; ++q) {
    const std::string y = std::to_string(0.001 * (q + 1));
    obj += "usemtl floor\nv -1 " + y + " -1\nv 1 " + y + " -1\nv 1 " + y + " 1\nv -1 " + y +
           " 1\nf -1 -2 -3 -4\n";
  }
  write("s.obj", obj);
  Result r = run("render " + path("scene.json") + " -o " + path("out") +
                 " --photons 10000 --caustic-photons 0 --irradiance-spacing 0.0001");
  EXPECT_NE(r.code, 0) << r.out;
  EXPECT_LT(r.code, 128) << "crashed: " << r.out;
  for (const char* needle : {"irradiance lattice would hold", "--irradiance-spacing"})
    EXPECT_NE(r.out.find(needle), std::string::npos) << needle << " in: " << r.out;
  EXPECT_FALSE(fs::exists(dir_ / "out" / "total.exr")) << "output left behind";
}

TEST_F(Cli, CompareRefusesMismatchedImages) {
  ASSERT_EQ(run("reference " + path("scene.json") + " -o " + path("a")).code, 0);
  ASSERT_EQ(
      run("reference " + path("scene.json") + " -o " + path("b") + " --width 8 --height 8").code,
      0);
  Result r = run("compare " + path("a/total.exr") + " " + path("b/total.exr"));
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("16x16"), std::string::npos) << r.out;
  Result m = run("compare " + path("a/total.exr") + " " + path("missing.exr"));
  EXPECT_EQ(m.code, 1) << m.out;
  EXPECT_NE(m.out.find("missing.exr"), std::string::npos) << m.out;
}

TEST_F(Cli, MissingOpenClDriverSaysWhatToInstall) {
  fs::create_directories(dir_ / "no-icds");
  Result r = run("reference " + path("scene.json") + " -o " + path("out"),
                 "OCL_ICD_VENDORS=" + path("no-icds"));
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("no OpenCL platform found: install pocl-opencl-icd"), std::string::npos)
      << r.out;
}

TEST_F(Cli, MissingVulkanDriverSaysWhatToInstall) {
  Result r = run("devices", "VK_ICD_FILENAMES=" + path("none.json"));
  EXPECT_NE(r.out.find("no Vulkan device found: install mesa-vulkan-drivers"), std::string::npos)
      << r.out;
}

// Ctrl-C: the render stops after the launch in flight, writes what it has, marks it
// cancelled and exits 130.
TEST_F(Cli, InterruptWritesPartialResult) {
  // --foreground: signal the renderer only, as a terminal's Ctrl-C does (without it,
  // timeout signals the process and its group, so the renderer sees two SIGINTs).
  const std::string cmd = "timeout --foreground --preserve-status -s INT 4 " +
                          std::string(RASTERGI_BIN) + " -q reference " + path("scene.json") +
                          " -o " + path("out") + " --spp 10000000 --width 64 --height 64 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  std::array<char, 4096> buf;
  while (std::size_t n = std::fread(buf.data(), 1, buf.size(), p)) out.append(buf.data(), n);
  int status = pclose(p);
  ASSERT_TRUE(WIFEXITED(status)) << out;
  EXPECT_EQ(WEXITSTATUS(status), 130) << out;
  EXPECT_NE(out.find("cancelled"), std::string::npos) << out;
  std::ifstream meta(dir_ / "out" / "reference.json");
  std::string text((std::istreambuf_iterator<char>(meta)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("\"cancelled\": true"), std::string::npos) << text;
  EXPECT_TRUE(fs::exists(dir_ / "out" / "total.exr"));
}

}  // namespace
