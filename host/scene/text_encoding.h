// The text encodings the loaders read: UTF-8 (a byte-order mark is skipped) and UTF-16
// in either byte order, with or without a mark, which is turned into UTF-8 with a
// warning (other tools write it: 3ds Max's exporters, Windows editors).
#pragma once

#include <string>

#include "host/scene/load_log.h"

namespace rg {

// `bytes` as UTF-8 text; throws rg::Error naming `file` for malformed UTF-16.
std::string decode_text(const std::string& bytes, const std::string& file, const LoadLog& log);

}  // namespace rg
