// What the subcommands share: the global options, the scene loading that prints its
// warnings, the first line naming the scene and devices, and the shape every
// subcommand file exports (its CLI11 subcommand and the function that runs it).
#pragma once

#include <CLI/CLI.hpp>

#include <functional>
#include <string>

#include "host/opencl/cl_context.h"
#include "host/scene/scene.h"
#include "vk/context.h"

namespace rg::cli {

// Global options, before or after the subcommand.
struct Common {
  std::string cl_device, vk_device;
  bool quiet = false;
  bool strict = false;  // the scene loaders' warnings are errors
};

struct Command {
  CLI::App* app = nullptr;  // parsed: this subcommand was given
  std::function<int()> run;
};

// Each adds its subcommand to `app`; run() is called after parsing.
Command add_render_command(CLI::App& app, const Common& common);
Command add_bench_command(CLI::App& app, const Common& common);
Command add_reference_command(CLI::App& app, const Common& common);
Command add_merge_command(CLI::App& app, const Common& common);
Command add_photons_command(CLI::App& app, const Common& common);
Command add_compare_command(CLI::App& app);
Command add_devices_command(CLI::App& app, const Common& common);

// The scene JSON (or folder) at `path`, or the embedded Cornell box for ""; its
// warnings go to stderr (with --strict, the first is an error).
Scene load(const std::string& path, const Common& common);
// The scene positional argument and the output folder every scene command takes.
void add_scene_and_output(CLI::App& cmd, std::string& scene, std::string& out,
                          const std::string& default_out);

// The scene and the devices a command runs on, first on stderr.
void announce(const Scene& scene, const ClContext& cl);
void announce(const Scene& scene, const ClContext& cl, const vk::Context& vk);

}  // namespace rg::cli
