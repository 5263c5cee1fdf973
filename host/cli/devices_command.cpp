// `rastergi devices`: the OpenCL devices and the Vulkan device a render would use.
#include <cstdio>

#include "host/base/error.h"
#include "host/cli/command.h"

namespace rg::cli {
namespace {

int run_devices(const Common& c) {
  std::printf("OpenCL devices (--cl-device P:D or a name):\n");
  try {
    for (const ClDeviceInfo& d : list_cl_devices())
      std::printf("  %d:%d  %s (%s)\n", d.platform, d.device, d.device_name.c_str(),
                  d.platform_name.c_str());
  } catch (const Error& e) {
    std::printf("  none: %s\n", e.what());
  }
  std::printf("Vulkan device in use (--vk-device INDEX or a name):\n");
  try {
    const vk::Context vk({c.vk_device, false});
    std::printf("  %s\n", vk.device_name().c_str());
  } catch (const Error& e) {
    std::printf("  none: %s\n", e.what());
  }
  return 0;
}

}  // namespace

Command add_devices_command(CLI::App& app, const Common& common) {
  CLI::App* cmd = app.add_subcommand("devices", "List the OpenCL and Vulkan devices");
  return {cmd, [&common] { return run_devices(common); }};
}

}  // namespace rg::cli
