// The OpenCL device layer (host/opencl/cl_context.h): the shared structs' sizes as the
// device compiler sees them (cl/layout_probe.cl) against the host's, every embedded
// kernel file builds, a build failure names its file and shows the log, program
// binaries are cached, and an unknown device lists what was found.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "cl/photon_types.h"
#include "host/base/embedded_files.h"
#include "host/base/image.h"
#include "host/base/metrics.h"
#include "host/opencl/cl_context.h"
#include "host/reference/path_tracer.h"
#include "tests/test_scenes.h"

namespace rg {
namespace {

TEST(ClDevice, SharedStructLayoutsMatchTheDevice) {
  ClContext cl;
  ClProgram p = cl.build("layout_probe.cl");
  ClKernel k = make_kernel(p, "layout_probe");
  ClMem out = cl.buffer(17 * sizeof(int), CL_MEM_WRITE_ONLY);
  set_args(k, out);
  cl.run(k, 1);
  int s[17];
  cl.read(out, s, sizeof s);
  EXPECT_EQ(s[0], int(sizeof(RgTriangle)));
  EXPECT_EQ(s[1], int(sizeof(RgMaterial)));
  EXPECT_EQ(s[2], int(sizeof(RgBvhNode)));
  EXPECT_EQ(s[3], int(sizeof(RgLight)));
  EXPECT_EQ(s[4], int(sizeof(RgCamera)));
  EXPECT_EQ(s[5], int(sizeof(RgTraceParams)));
  EXPECT_EQ(s[6], int(sizeof(RgRay)));
  EXPECT_EQ(s[7], int(sizeof(RgHit)));
  EXPECT_EQ(s[8], int(sizeof(RgGatherPoint)));
  EXPECT_EQ(s[9], int(sizeof(RgLightSample)));
  EXPECT_EQ(s[10], int(sizeof(RgPrimaryHit)));
  EXPECT_EQ(s[11], int(sizeof(RgGatherParams)));
  EXPECT_EQ(s[12], int(sizeof(RgPhoton)));
  EXPECT_EQ(s[13], int(sizeof(RgQuery)));
  EXPECT_EQ(s[14], int(sizeof(RgDensityParams)));
  EXPECT_EQ(s[15], int(sizeof(RgSurfaceHit)));
  EXPECT_EQ(s[16], int(sizeof(RgEmitterSample)));
}

// Every embedded kernel file compiles (headers are compiled through their users).
TEST(ClDevice, EveryKernelFileBuilds) {
  ClContext cl;
  int built = 0;
  for (const EmbeddedFile& f : embedded_files()) {
    const std::string path = f.path;
    if (path.rfind("cl/", 0) != 0 || path.size() < 4 || path.substr(path.size() - 3) != ".cl")
      continue;
    EXPECT_NO_THROW(cl.build(path.substr(3))) << path;
    ++built;
  }
  EXPECT_GE(built, 8);
}

TEST(ClDevice, KernelBuildFailureNamesFileAndShowsLog) {
  ClContext cl;
  try {
    cl.build_source("broken.cl", "__kernel void f(__global int* x) { x[0] = undeclared_y; }");
    FAIL() << "a broken kernel built";
  } catch (const Error& e) {
    std::string m = e.what();
    EXPECT_NE(m.find("cl/broken.cl"), std::string::npos) << m;
    EXPECT_NE(m.find("build log"), std::string::npos) << m;
    EXPECT_NE(m.find("undeclared_y"), std::string::npos) << m;  // the compiler's own words
  }
}

// Program binaries go to the cache folder and come back from it: a second context loads
// the file without writing it again, a corrupt file is built again from source and
// replaced, and an empty RASTERGI_CACHE_DIR keeps no file. Every program runs right.
TEST(ClDevice, ProgramBinariesAreCachedAndAFaultyOneIsRebuilt) {
  namespace fs = std::filesystem;
  const fs::path dir = test::fresh_dir("rastergi_cl_cache");
  const char* before = std::getenv("RASTERGI_CACHE_DIR");
  const std::string saved = before ? before : "";
  ::setenv("RASTERGI_CACHE_DIR", dir.c_str(), 1);
  const std::string src = "__kernel void add(__global int* x) { x[get_global_id(0)] += 7; }";
  auto build_and_run = [&] {
    ClContext cl;
    ClProgram p = cl.build_source("cache_probe.cl", src);
    ClKernel k = make_kernel(p, "add");
    std::vector<int> v{1, 2, 3};
    ClMem m = cl.upload(v, CL_MEM_READ_WRITE);
    set_args(k, m);
    cl.run(k, v.size());
    cl.read(m, v.data(), v.size() * sizeof(int));
    EXPECT_EQ(v, (std::vector<int>{8, 9, 10}));
  };
  auto files = [&] {
    std::vector<fs::path> out;
    if (fs::exists(dir / "cl"))
      for (const auto& e : fs::directory_iterator(dir / "cl")) out.push_back(e.path());
    return out;
  };
  build_and_run();
  ASSERT_EQ(files().size(), 1u);
  const fs::path bin = files()[0];
  const auto written = fs::last_write_time(bin);
  build_and_run();
  EXPECT_EQ(files().size(), 1u);
  EXPECT_EQ(fs::last_write_time(bin), written) << "a cached binary was built again";
  {
    std::ofstream junk(bin, std::ios::binary | std::ios::trunc);
    junk << "not a program binary";
  }
  build_and_run();
  // PoCL's binary holds whatever work-group functions it has compiled by then, so its
  // size varies; what matters is that the junk is gone and the new file loads as is.
  std::ifstream back(bin, std::ios::binary);
  const std::string now((std::istreambuf_iterator<char>(back)), std::istreambuf_iterator<char>());
  EXPECT_NE(now, "not a program binary") << "the corrupt binary was not replaced";
  const auto rewritten = fs::last_write_time(bin);
  build_and_run();
  EXPECT_EQ(fs::last_write_time(bin), rewritten) << "the replaced binary did not load";
  fs::remove_all(dir);
  ::setenv("RASTERGI_CACHE_DIR", "", 1);
  build_and_run();
  EXPECT_FALSE(fs::exists(dir));
  if (before)
    ::setenv("RASTERGI_CACHE_DIR", saved.c_str(), 1);
  else
    ::unsetenv("RASTERGI_CACHE_DIR");
}

TEST(ClDevice, UnknownDeviceListsWhatWasFound) {
  try {
    ClContext cl({"no-such-device-xyz"});
    FAIL();
  } catch (const Error& e) {
    std::string m = e.what();
    EXPECT_NE(m.find("no-such-device-xyz"), std::string::npos) << m;
    EXPECT_NE(m.find("0:0"), std::string::npos) << m;
  }
}

}  // namespace
}  // namespace rg
