// UTF-8 byte-order marks and UTF-16 text (text_encoding.h).
#include "host/scene/text_encoding.h"

#include <algorithm>
#include <cstdint>

#include "host/base/error.h"

namespace rg {
namespace {

enum class Utf16 { none, le, be };

// A mark, or else ASCII-looking text whose every other byte is NUL: the first 64 code
// units all have one zero byte on the same side and one non-zero byte.
Utf16 utf16_of(const std::string& b, bool& mark) {
  mark = false;
  if (b.size() >= 2) {
    const auto c0 = static_cast<unsigned char>(b[0]), c1 = static_cast<unsigned char>(b[1]);
    mark = (c0 == 0xff && c1 == 0xfe) || (c0 == 0xfe && c1 == 0xff);
    if (mark) return c0 == 0xff ? Utf16::le : Utf16::be;
  }
  if (b.size() < 2 || b.size() % 2 != 0) return Utf16::none;
  const std::size_t n = std::min<std::size_t>(b.size() / 2, 64);
  bool le = true, be = true;
  for (std::size_t i = 0; i < n; ++i) {
    const char lo = b[2 * i], hi = b[2 * i + 1];
    le = le && lo != 0 && hi == 0;
    be = be && lo == 0 && hi != 0;
  }
  return le ? Utf16::le : be ? Utf16::be : Utf16::none;
}

void append_utf8(std::string& out, std::uint32_t c) {
  if (c < 0x80) {
    out += static_cast<char>(c);
  } else if (c < 0x800) {
    out += static_cast<char>(0xc0 | (c >> 6));
    out += static_cast<char>(0x80 | (c & 0x3f));
  } else if (c < 0x10000) {
    out += static_cast<char>(0xe0 | (c >> 12));
    out += static_cast<char>(0x80 | ((c >> 6) & 0x3f));
    out += static_cast<char>(0x80 | (c & 0x3f));
  } else {
    out += static_cast<char>(0xf0 | (c >> 18));
    out += static_cast<char>(0x80 | ((c >> 12) & 0x3f));
    out += static_cast<char>(0x80 | ((c >> 6) & 0x3f));
    out += static_cast<char>(0x80 | (c & 0x3f));
  }
}

}  // namespace

std::string decode_text(const std::string& bytes, const std::string& file, const LoadLog& log) {
  if (bytes.size() >= 3 && bytes.compare(0, 3, "\xef\xbb\xbf") == 0) return bytes.substr(3);
  bool mark = false;
  const Utf16 enc = utf16_of(bytes, mark);
  if (enc == Utf16::none) return bytes;
  const char* name = enc == Utf16::le ? "little-endian" : "big-endian";
  if (bytes.size() % 2 != 0)
    throw Error(file + ": UTF-16 (" + name + ") text of an odd number of bytes: save it as UTF-8");
  log.warn(file + ": UTF-16 (" + name + ") text read as UTF-8 (save it as UTF-8 to silence this)");
  auto unit = [&](std::size_t i) {
    const auto a = static_cast<unsigned char>(bytes[2 * i]);
    const auto b = static_cast<unsigned char>(bytes[2 * i + 1]);
    return static_cast<std::uint32_t>(enc == Utf16::le ? a | (b << 8) : (a << 8) | b);
  };
  std::string out;
  out.reserve(bytes.size() / 2);
  const std::size_t n = bytes.size() / 2;
  for (std::size_t i = mark ? 1 : 0; i < n; ++i) {
    std::uint32_t c = unit(i);
    if (c >= 0xd800 && c < 0xdc00) {  // a high surrogate: its low one must follow
      const std::uint32_t lo = i + 1 < n ? unit(i + 1) : 0;
      if (lo < 0xdc00 || lo >= 0xe000)
        throw Error(file + ": malformed UTF-16 (" + name + "): a lone surrogate at byte " +
                    std::to_string(2 * i));
      c = 0x10000 + ((c - 0xd800) << 10) + (lo - 0xdc00);
      ++i;
    } else if (c >= 0xdc00 && c < 0xe000) {
      throw Error(file + ": malformed UTF-16 (" + name + "): a lone surrogate at byte " +
                  std::to_string(2 * i));
    }
    append_utf8(out, c);
  }
  return out;
}

}  // namespace rg
