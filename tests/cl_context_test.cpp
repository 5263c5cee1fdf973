// The OpenCL device layer (host/opencl/cl_context.h): the shared structs' sizes as the
// device compiler sees them (cl/layout_probe.cl) against the host's, every embedded
// kernel file builds, a build failure names its file and shows the log, and an unknown
// device lists what was found.
#include <gtest/gtest.h>

#include <cmath>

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
