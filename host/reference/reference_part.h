// A part of a reference render (`rastergi reference --part I/K`) and the merge of all
// K parts into what one run writes (`rastergi merge`). A part is a folder: part.json
// (what it is a part of: the scene's content hash, the settings, the tracer's version,
// its index) and sums.bin (its exact sums, reference_sums.h). Parts merge to the same
// bits as the single run, in any order; parts of different runs, a missing part and a
// part given twice are refused by name.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "host/reference/path_tracer.h"
#include "host/reference/reference_sums.h"
#include "host/scene/scene.h"

namespace rg {

// What the parts of one run share. Any difference makes them parts of different runs.
struct PartKey {
  std::string scene;         // its name, for messages
  std::uint64_t scene_hash;  // the loaded scene's triangles, materials and camera
  unsigned spp, seed, max_depth;
  int width, height;
  unsigned parts;
  std::string tracer;  // the kernels' version: the same sample stream and sums
};

struct ReferencePart {
  PartKey key;
  unsigned index = 0;  // 0-based; part.json and the CLI say index + 1
  std::string source;  // the scene file it was rendered from, for reference.json
  double seconds = 0.0;
  std::string device;  // where it ran: sums from different devices may differ in bits
  ReferenceSums sums;
};

// A hash of what the path tracer sees of the scene (not its file paths, which differ
// between machines).
std::uint64_t scene_content_hash(const Scene& scene);
// The project's version and a hash of every embedded OpenCL source.
std::string tracer_version();

PartKey part_key(const Scene& scene, const ReferenceOptions& options, int width, int height);

void write_part(const std::string& dir, const ReferencePart& part);
// Throws rg::Error naming `dir` if it is not a readable part.
ReferencePart read_part(const std::string& dir);

// Checks that `parts` are the K parts of one run, each once, and merges them; `names`
// (the folders, same order) name the culprit in every refusal.
ReferencePart merge_parts(std::vector<ReferencePart> parts, const std::vector<std::string>& names);

}  // namespace rg
