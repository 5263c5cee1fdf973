// The PLY reader: header, then the body as ASCII lines or binary records.
#include "host/scene/ply_mesh.h"

#include <algorithm>
#include <array>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <span>

#include "host/base/error.h"
#include "host/scene/polygon.h"

namespace rg {
namespace {

enum class Type { I8, U8, I16, U16, I32, U32, F32, F64 };

struct TypeInfo {
  const char* names[2];
  Type type;
  int size;
};
constexpr TypeInfo kTypes[] = {
    {{"char", "int8"}, Type::I8, 1},      {{"uchar", "uint8"}, Type::U8, 1},
    {{"short", "int16"}, Type::I16, 2},   {{"ushort", "uint16"}, Type::U16, 2},
    {{"int", "int32"}, Type::I32, 4},     {{"uint", "uint32"}, Type::U32, 4},
    {{"float", "float32"}, Type::F32, 4}, {{"double", "float64"}, Type::F64, 8},
};

bool is_integer(Type t) {
  return t != Type::F32 && t != Type::F64;
}

struct Property {
  std::string name;
  bool list = false;
  Type count_type = Type::U8;  // lists only
  Type type = Type::F32;
  int size = 4, count_size = 1;
};

struct Element {
  std::string name;
  std::uint64_t count = 0;
  std::vector<Property> properties;
  long line = 0;  // of its `element` line
};

enum class Format { Ascii, Little, Big };

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    std::size_t j = i;
    while (j < line.size() && line[j] != ' ' && line[j] != '\t') ++j;
    if (j > i) out.push_back(line.substr(i, j - i));
    i = j;
  }
  return out;
}

class Reader {
 public:
  Reader(const std::string& bytes, const std::string& path, const LoadLog& log)
      : bytes_(bytes), path_(path), log_(log) {}

  Mesh read() {
    header();
    const Element* vertex = nullptr;
    const Element* face = nullptr;
    for (const Element& e : elements_) {
      if (e.name == "vertex" && !vertex) vertex = &e;
      if (e.name == "face" && !face) face = &e;
    }
    if (!vertex) error_at(path_, line_, "no 'vertex' element");
    if (!face) error_at(path_, line_, "no 'face' element (a point cloud has no surface)");
    find_properties(*vertex, *face);
    body();
    if (!ignored_.empty())
      log_.warn(path_ + ": " + ignored_ + " ignored (only vertex positions and faces are read)");
    Mesh mesh;
    mesh.object_names.push_back(std::filesystem::path(path_).stem().string());
    std::vector<glm::vec3> poly;
    std::size_t fans = 0;
    for (std::size_t f = 0; f + 1 < face_start_.size(); ++f) {
      poly.clear();
      for (std::uint32_t k = face_start_[f]; k < face_start_[f + 1]; ++k)
        poly.push_back(positions_[indices_[k]]);
      const PolygonTriangles tris = triangulate_polygon(poly);
      fans += tris.fan ? 1 : 0;
      for (const auto& t : tris.triangles) {
        for (int k = 0; k < 3; ++k) mesh.vertices.push_back(poly[t[k]]);
        mesh.tri_material.push_back(-1);
        mesh.tri_object.push_back(0);
      }
    }
    if (fans)
      log_.warn(path_ + ": " + std::to_string(fans) +
                " face(s) not simple polygons (self-intersecting?), split as fans");
    return mesh;
  }

 private:
  // --- lines (the header, and an ASCII body) ------------------------------------
  bool next_line(std::string& line) {
    if (pos_ >= bytes_.size()) return false;
    std::size_t end = bytes_.find('\n', pos_);
    if (end == std::string::npos) end = bytes_.size();
    line = bytes_.substr(pos_, end - pos_);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    pos_ = end + 1;
    ++line_;
    return true;
  }

  Type parse_type(const std::string& name, const char* what) {
    for (const TypeInfo& t : kTypes)
      if (name == t.names[0] || name == t.names[1]) return t.type;
    error_at(path_, line_,
             std::string("unknown ") + what + " type '" + name +
                 "' (expected char, uchar, short, ushort, int, uint, float, double or their "
                 "int8..float64 names)");
  }
  static int size_of(Type t) {
    for (const TypeInfo& i : kTypes)
      if (i.type == t) return i.size;
    return 0;
  }

  void header() {
    std::string line;
    if (!next_line(line) || line != "ply")
      error_at(path_, 1, "not a PLY file (its first line must be 'ply')");
    bool have_format = false;
    for (;;) {
      if (!next_line(line)) error_at(path_, line_, "the header ends without 'end_header'");
      const std::vector<std::string> t = split(line);
      if (t.empty()) continue;
      const std::string& k = t[0];
      if (k == "comment" || k == "obj_info") continue;
      if (k == "end_header") break;
      if (k == "format") {
        if (t.size() != 3) error_at(path_, line_, "format: expected 'format TYPE 1.0'");
        if (t[1] == "ascii")
          format_ = Format::Ascii;
        else if (t[1] == "binary_little_endian")
          format_ = Format::Little;
        else if (t[1] == "binary_big_endian")
          format_ = Format::Big;
        else
          error_at(path_, line_,
                   "unknown format '" + t[1] +
                       "' (expected ascii, binary_little_endian or binary_big_endian)");
        if (t[2] != "1.0")
          error_at(path_, line_, "format version " + t[2] + " (only 1.0 is defined)");
        have_format = true;
      } else if (k == "element") {
        if (t.size() != 3) error_at(path_, line_, "element: expected 'element NAME COUNT'");
        Element e;
        e.name = t[1];
        e.line = line_;
        auto [p, ec] = std::from_chars(t[2].data(), t[2].data() + t[2].size(), e.count);
        if (ec != std::errc() || p != t[2].data() + t[2].size())
          error_at(path_, line_,
                   "element '" + e.name + "': count '" + t[2] + "' is not a whole number");
        elements_.push_back(e);
      } else if (k == "property") {
        if (elements_.empty()) error_at(path_, line_, "property before any element");
        Property p;
        if (t.size() >= 2 && t[1] == "list") {
          if (t.size() != 5)
            error_at(path_, line_, "property list: expected 'property list COUNT_TYPE TYPE NAME'");
          p.list = true;
          p.count_type = parse_type(t[2], "list count");
          if (!is_integer(p.count_type))
            error_at(path_, line_, "a list's count type must be an integer type");
          p.type = parse_type(t[3], "property");
          p.name = t[4];
        } else {
          if (t.size() != 3) error_at(path_, line_, "property: expected 'property TYPE NAME'");
          p.type = parse_type(t[1], "property");
          p.name = t[2];
        }
        p.size = size_of(p.type);
        p.count_size = size_of(p.count_type);
        elements_.back().properties.push_back(p);
      } else {
        error_at(path_, line_, "unknown header keyword '" + k + "'");
      }
    }
    if (!have_format) error_at(path_, line_, "no 'format' line in the header");
  }

  void find_properties(const Element& vertex, const Element& face) {
    for (std::size_t i = 0; i < vertex.properties.size(); ++i) {
      const Property& p = vertex.properties[i];
      const int axis = p.name == "x" ? 0 : p.name == "y" ? 1 : p.name == "z" ? 2 : -1;
      if (axis >= 0) {
        if (p.list) error_at(path_, vertex.line, "vertex property '" + p.name + "' is a list");
        xyz_[axis] = static_cast<int>(i);
      } else {
        ignore("vertex property '" + p.name + "'");
      }
    }
    for (int a = 0; a < 3; ++a)
      if (xyz_[a] < 0)
        error_at(path_, vertex.line,
                 std::string("element 'vertex' has no property '") + "xyz"[a] + "'");
    for (std::size_t i = 0; i < face.properties.size(); ++i) {
      const Property& p = face.properties[i];
      if ((p.name == "vertex_indices" || p.name == "vertex_index") && face_list_ < 0) {
        if (!p.list || !is_integer(p.type))
          error_at(path_, face.line, "face property '" + p.name + "' must be a list of integers");
        face_list_ = static_cast<int>(i);
      } else {
        ignore("face property '" + p.name + "'");
      }
    }
    if (face_list_ < 0)
      error_at(path_, face.line, "element 'face' has no list property 'vertex_indices'");
    for (const Element& e : elements_)
      if (&e != &vertex && &e != &face) ignore("element '" + e.name + "'");
  }
  void ignore(const std::string& what) { ignored_ += (ignored_.empty() ? "" : ", ") + what; }

  // --- body --------------------------------------------------------------------
  [[noreturn]] void fail_at(const Element& e, std::uint64_t i, const std::string& what) {
    if (format_ == Format::Ascii) error_at(path_, line_, what);
    error_at(path_, 0,
             e.name + "[" + std::to_string(i) + "] (byte " + std::to_string(pos_) + "): " + what);
  }

  void body() {
    for (const Element& e : elements_) {
      // Every record takes at least one byte (binary) or one line (ASCII): a count
      // beyond that is a truncated file, found before anything is reserved for it.
      std::uint64_t min_record = 0;
      for (const Property& p : e.properties) min_record += p.list ? p.count_size : p.size;
      const std::uint64_t left = bytes_.size() - std::min(pos_, bytes_.size());
      if (e.count > 0 && min_record > 0 &&
          e.count > left / (format_ == Format::Ascii ? 2 : min_record) + 1)
        error_at(path_, e.line,
                 "element '" + e.name + "' declares " + std::to_string(e.count) +
                     " records but the file is too short for them (truncated?)");
      const bool is_vertex = e.name == "vertex" && !seen_vertex_;
      const bool is_face = e.name == "face" && !seen_face_ && seen_vertex_;
      if (e.name == "face" && !seen_vertex_)
        error_at(path_, e.line, "element 'face' comes before element 'vertex'");
      if (e.properties.empty()) continue;  // records of no bytes: nothing to read
      if (is_vertex) positions_.reserve(e.count);
      if (is_face) face_start_.reserve(e.count + 1), face_start_.push_back(0);
      for (std::uint64_t i = 0; i < e.count; ++i) {
        if (format_ == Format::Ascii) begin_line(e, i);
        glm::vec3 v(0.0f);
        for (std::size_t pi = 0; pi < e.properties.size(); ++pi) {
          const Property& p = e.properties[pi];
          if (!p.list) {
            const double d = value(e, i, p.type, p.name);
            if (is_vertex)
              for (int a = 0; a < 3; ++a)
                if (xyz_[a] == static_cast<int>(pi)) v[a] = static_cast<float>(d);
            continue;
          }
          const double n = value(e, i, p.count_type, p.name + " count");
          if (n < 0) fail_at(e, i, p.name + ": negative list length");
          const bool wanted = is_face && face_list_ == static_cast<int>(pi);
          if (wanted && n < 3)
            fail_at(e, i,
                    "a face of " + std::to_string(static_cast<long>(n)) +
                        " vertices (a face needs at least 3)");
          for (double k = 0; k < n; ++k) {
            const double idx = value(e, i, p.type, p.name);
            if (!wanted) continue;
            if (idx < 0 || idx >= static_cast<double>(positions_.size()))
              fail_at(e, i,
                      "vertex index " + std::to_string(static_cast<long long>(idx)) +
                          " out of range (the file has " + std::to_string(positions_.size()) +
                          " vertices)");
            indices_.push_back(static_cast<std::uint32_t>(idx));
          }
          if (wanted) face_start_.push_back(static_cast<std::uint32_t>(indices_.size()));
        }
        if (format_ == Format::Ascii) end_line(e, i);
        if (is_vertex) {
          if (!std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z))
            fail_at(e, i, "vertex position is not finite (or overflows a float)");
          positions_.push_back(v);
        }
      }
      seen_vertex_ = seen_vertex_ || is_vertex;
      seen_face_ = seen_face_ || is_face;
    }
    if (format_ == Format::Ascii) {
      std::string rest;
      while (next_line(rest))
        if (!split(rest).empty()) {
          log_.warn(path_ + ":" + std::to_string(line_) +
                    ": data after the last element ignored (the header declares fewer records)");
          break;
        }
    } else if (pos_ < bytes_.size()) {
      log_.warn(path_ + ": " + std::to_string(bytes_.size() - pos_) +
                " byte(s) after the last element ignored (the header declares fewer records)");
    }
  }

  void begin_line(const Element& e, std::uint64_t i) {
    std::string line;
    do {
      if (!next_line(line))
        error_at(path_, line_,
                 "the file ends at " + e.name + " " + std::to_string(i) + " of " +
                     std::to_string(e.count) + " (truncated)");
      tokens_ = split(line);
    } while (tokens_.empty());
    token_ = 0;
  }
  void end_line(const Element& e, std::uint64_t i) {
    if (token_ != tokens_.size())
      fail_at(e, i,
              std::to_string(tokens_.size() - token_) + " value(s) more than " + e.name + " " +
                  std::to_string(i) + "'s properties (one record per line)");
  }

  double value(const Element& e, std::uint64_t i, Type type, const std::string& name) {
    if (format_ == Format::Ascii) {
      if (token_ >= tokens_.size())
        fail_at(e, i, "'" + name + "' missing (fewer values than the header's properties)");
      const std::string& s = tokens_[token_++];
      double d = 0;
      auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), d);
      if (ec != std::errc() || p != s.data() + s.size())
        fail_at(e, i, "'" + name + "': '" + s + "' is not a number");
      if (is_integer(type) && d != std::floor(d))
        fail_at(e, i, "'" + name + "': '" + s + "' is not an integer");
      return d;
    }
    const int size = size_of(type);
    if (pos_ + static_cast<std::size_t>(size) > bytes_.size())
      fail_at(e, i, "the file ends inside '" + name + "' (truncated)");
    std::array<unsigned char, 8> b{};
    std::memcpy(b.data(), bytes_.data() + pos_, static_cast<std::size_t>(size));
    pos_ += static_cast<std::size_t>(size);
    const bool swap = (format_ == Format::Big) != (std::endian::native == std::endian::big);
    if (swap) std::reverse(b.begin(), b.begin() + size);
    switch (type) {
      case Type::I8:
        return static_cast<std::int8_t>(b[0]);
      case Type::U8:
        return b[0];
      case Type::I16:
        return load<std::int16_t>(b);
      case Type::U16:
        return load<std::uint16_t>(b);
      case Type::I32:
        return load<std::int32_t>(b);
      case Type::U32:
        return load<std::uint32_t>(b);
      case Type::F32:
        return load<float>(b);
      case Type::F64:
        return load<double>(b);
    }
    return 0;
  }
  template <class T>
  static double load(const std::array<unsigned char, 8>& b) {
    T v;
    std::memcpy(&v, b.data(), sizeof v);
    return static_cast<double>(v);
  }

  const std::string& bytes_;
  const std::string& path_;
  const LoadLog& log_;
  std::size_t pos_ = 0;
  long line_ = 0;  // of the last line read (header and ASCII body)
  Format format_ = Format::Ascii;
  std::vector<Element> elements_;
  int xyz_[3] = {-1, -1, -1};
  int face_list_ = -1;
  std::string ignored_;
  bool seen_vertex_ = false, seen_face_ = false;
  std::vector<std::string> tokens_;
  std::size_t token_ = 0;
  std::vector<glm::vec3> positions_;
  std::vector<std::uint32_t> indices_, face_start_;
};

}  // namespace

Mesh read_ply_mesh(const std::string& bytes, const std::string& path, const LoadLog& log) {
  return Reader(bytes, path, log).read();
}

}  // namespace rg
