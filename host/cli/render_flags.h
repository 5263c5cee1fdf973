// The render's flags, declared once: each entry declares its option on a command (for
// a RenderOptions, or for the photon stage's settings alone) and spells a value back
// as the arguments that reproduce it (render.json's command, the bench's child runs).
// `render` and `bench` declare the whole table, `photons` the photon stage's part.
#pragma once

#include <CLI/CLI.hpp>

#include <functional>
#include <string>
#include <vector>

#include "host/render/render.h"
#include "host/stages/photons/photon_settings.h"

namespace rg::cli {

template <typename Options>
struct Flag {
  std::function<void(CLI::App&, Options&)> declare;
  // Appends the flag and its value, or nothing where the value means "unset".
  std::function<void(const Options&, std::vector<std::string>&)> spell;
};

// The photon stage's flags (counts, neighbours, the lattice), on its settings.
const std::vector<Flag<PhotonStageSettings>>& photon_flags();
// Every render flag: the photon stage's, on RenderOptions::photons, and the others.
const std::vector<Flag<RenderOptions>>& render_flags();

void add_photon_flags(CLI::App& cmd, PhotonStageSettings& s);
void add_render_flags(CLI::App& cmd, RenderOptions& o);
// The arguments that give `o` (the table's order).
std::vector<std::string> render_args(const RenderOptions& o);

// A value as the shortest text that reads back as the same value (as the flags spell
// theirs).
std::string shortest_text(double v);

}  // namespace rg::cli
