// OpenCL program binaries kept on disk between runs. PoCL caches its compiled programs
// too, but finds them only after running Clang's preprocessor over the source to hash
// it: about 25 ms a program, some 0.2 s a render of eight programs. Loading our own
// copy of the binary takes about 2 ms. A binary is named by a hash of everything that
// decides it (source, options, which name the headers' folder and so their contents,
// device, platform and driver versions), so a stale one is never found; one the driver
// refuses is built again from source and replaced.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace rg {

// The folder: $RASTERGI_CACHE_DIR (set but empty: no cache), else
// $XDG_CACHE_HOME/rastergi, else $HOME/.cache/rastergi; with "/cl" appended. Empty where
// none of them is set.
std::string cl_cache_folder();

// The file for a program in `folder`, named by the FNV-1a hash of `parts`.
std::string cl_cache_file(const std::string& folder, const std::vector<std::string>& parts);

// The file's bytes, or nothing where it is missing or unreadable.
std::optional<std::vector<unsigned char>> read_cl_binary(const std::string& file);

// Writes through write_file_replacing. A cache that cannot be written is not an error:
// the next run builds again.
void write_cl_binary(const std::string& file, const std::vector<unsigned char>& bytes);

// FNV-1a over `size` bytes, going on from `h` (names the cache's files and the headers'
// folder).
constexpr std::uint64_t kFnv1aBasis = 1469598103934665603ull;
std::uint64_t fnv1a(const void* data, std::size_t size, std::uint64_t h = kFnv1aBasis);

// Writes `file` through a temporary name of this write's own and a rename, so that a
// concurrent reader (another run, another thread) sees a whole file or none. Returns ""
// or why it failed.
std::string write_file_replacing(const std::string& file, const void* data, std::size_t size);

}  // namespace rg
