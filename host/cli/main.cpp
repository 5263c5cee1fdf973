// rastergi command line: the global options and one subcommand (render, bench,
// reference, photons, compare, devices), each in its own file (host/cli/*_command.cpp).
#include <CLI/CLI.hpp>

#include <cstdio>
#include <exception>
#include <vector>

#include "host/base/error.h"
#include "host/base/huge_pages.h"
#include "host/cli/command.h"
#include "host/reference/reference_part.h"

int main(int argc, char** argv) {
  rg::use_huge_pages(argv);
  CLI::App app{"rastergi: rasterization-based global illumination (photon mapping + Vulkan)"};
  app.require_subcommand(0, 1);
  app.fallthrough();  // global options may follow the subcommand
  rg::cli::Common common;
  app.add_option("--cl-device", common.cl_device,
                 "OpenCL device: P:D index or a name substring (default: PoCL's CPU device)");
  app.add_option("--vk-device", common.vk_device,
                 "Vulkan device: index or a name substring "
                 "(default: a GPU if there is one, else lavapipe)");
  app.add_flag("-q,--quiet", common.quiet, "No progress bars");
  // The version a reference part records: parts of other versions do not merge.
  app.set_version_flag("--version", "rastergi " + rg::tracer_version());
  app.add_flag("--strict", common.strict,
               "Refuse a scene the loaders would approximate: every loader warning (a default "
               "material, an ignored statement, UTF-16 text, ...) is an error");
  // The first is what runs when no subcommand is given.
  const std::vector<rg::cli::Command> commands = {
      rg::cli::add_render_command(app, common),    rg::cli::add_bench_command(app, common),
      rg::cli::add_reference_command(app, common), rg::cli::add_merge_command(app, common),
      rg::cli::add_photons_command(app, common),   rg::cli::add_compare_command(app),
      rg::cli::add_devices_command(app, common)};
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    for (const rg::cli::Command& c : commands)
      if (*c.app) return c.run();
    return commands.front().run();
  } catch (const rg::Error& e) {
    std::fprintf(stderr, "rastergi: error: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rastergi: internal error: %s\n", e.what());
    return 2;
  }
}
