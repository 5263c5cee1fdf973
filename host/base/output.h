// What every command writes into its output folder: the folder itself, text files,
// and the estimator's four terms (DESIGN.md) as images, named for the term, beside
// their total.
#pragma once

#include <array>
#include <string>

#include "cl/shared_types.h"
#include "host/base/image.h"

namespace rg {

// The terms' names in RG_TERM_* order: also their file names, <name>.exr.
inline constexpr std::array<const char*, RG_NUM_TERMS> kTermNames = {"emitted", "direct", "caustic",
                                                                     "indirect"};
using TermImages = std::array<Image, RG_NUM_TERMS>;

// Creates `dir` and its parents; throws rg::Error naming it when that fails.
void make_output_dir(const std::string& dir);

// Creates `dir` and makes sure a file can be written in it, so that a command fails at
// once rather than after its work; throws rg::Error naming it and the reason.
void check_output_dir(const std::string& dir);

// Writes `text` to `path` (creating its folder); throws rg::Error naming it on failure.
void write_text(const std::string& path, const std::string& text);

// Writes <dir>/<term>.exr for every term and <dir>/total.{exr,png}, each EXR with
// `meta` plus its "term"; creates `dir`.
void write_terms(const std::string& dir, const TermImages& terms, const Image& total,
                 const Metadata& meta, float exposure);

}  // namespace rg
