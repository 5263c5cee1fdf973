// Line-by-line validation of OBJ/MTL statements and the material renaming (see
// obj_check.h).
#include "host/scene/obj_check.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <glm/glm.hpp>
#include <map>
#include <set>
#include <sstream>

#include "host/base/error.h"
#include "host/scene/polygon.h"

namespace rg {
namespace {

constexpr const char* kDefaultDescription = "the default material (Lambert, albedo 0.8)";

std::vector<std::string> tokens(const std::string& line) {
  std::istringstream in(line);
  std::vector<std::string> out;
  for (std::string t; in >> t;) out.push_back(t);
  return out;
}

// The rest of the line after its keyword, without the blanks around it: a material
// name, which may hold spaces.
std::string rest_of(const std::string& line, const std::string& keyword) {
  std::size_t b = line.find(keyword) + keyword.size();
  b = line.find_first_not_of(" \t", b);
  if (b == std::string::npos) return {};
  const std::size_t e = line.find_last_not_of(" \t");
  return line.substr(b, e + 1 - b);
}

// Visits each statement with its 1-based line number, its tokens and the line as
// checked (comment removed); the visitor returns the line to hand on. A '\'
// continuation is refused: tinyobjloader does not join such lines either.
template <class F>
std::string for_each_line(const std::string& text, const std::string& file, F&& f) {
  std::istringstream in(text);
  std::string line, out;
  long n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    // tinyobjloader also ends a line at a lone '\r' or a NUL and splits only at spaces
    // and tabs, so a file with other control characters would not parse the way it
    // was checked (a "v\v1 2 3" it skips, a "# \rv 1 2 3" it reads).
    for (char ch : line)
      if (static_cast<unsigned char>(ch) < 0x20 && ch != '\t') {
        char hex[8];
        std::snprintf(hex, sizeof hex, "0x%02x", static_cast<unsigned char>(ch));
        error_at(file, n, std::string("control character ") + hex + " (use spaces or tabs)");
      }
    if (auto hash = line.find('#'); hash != std::string::npos) line.resize(hash);
    if (!line.empty() && line.back() == '\\')
      error_at(file, n, "line continuations ('\\') are not supported");
    const std::vector<std::string> t = tokens(line);
    out += t.empty() ? std::string() : f(n, t, line);
    out += '\n';
  }
  return out;
}

// A number as tinyobjloader reads one: [+-] digits [. [digits]] or [+-] . digits,
// then optionally e or E, [+-], digits. Anything else (hexadecimal, "3.1+e2", "1e")
// it would read as another number or as 0, so it is refused here.
bool tinyobj_number(const std::string& s) {
  std::size_t i = 0;
  const std::size_t n = s.size();
  if (i < n && (s[i] == '+' || s[i] == '-')) ++i;
  std::size_t digits = 0;
  while (i < n && std::isdigit(static_cast<unsigned char>(s[i]))) ++i, ++digits;
  if (i < n && s[i] == '.') {
    ++i;
    while (i < n && std::isdigit(static_cast<unsigned char>(s[i]))) ++i, ++digits;
  }
  if (digits == 0) return false;
  if (i < n && (s[i] == 'e' || s[i] == 'E')) {
    ++i;
    if (i < n && (s[i] == '+' || s[i] == '-')) ++i;
    std::size_t exp = 0;
    while (i < n && std::isdigit(static_cast<unsigned char>(s[i]))) ++i, ++exp;
    if (exp == 0) return false;
  }
  return i == n;
}

double number(const std::string& tok, const std::string& file, long line, const char* what) {
  const std::string lower = [&] {
    std::string l = tok;
    for (char& c : l) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return l;
  }();
  if (lower.find("nan") != std::string::npos || lower.find("inf") != std::string::npos)
    error_at(file, line, std::string(what) + " '" + tok + "' is not a finite number");
  if (!tinyobj_number(tok))
    error_at(file, line,
             std::string("malformed ") + what + " '" + tok +
                 "': not a number (numbers are decimal, with an optional exponent: 12, -0.5, "
                 "2., .5, 3.1e+2)");
  errno = 0;
  const double v = std::strtod(tok.c_str(), nullptr);
  if (!std::isfinite(v) || errno == ERANGE)
    error_at(file, line, std::string(what) + " '" + tok + "' is not a finite number");
  // tinyobjloader stores floats: a larger double would become infinite.
  if (std::fabs(v) > static_cast<double>(FLT_MAX))
    error_at(file, line, std::string(what) + " '" + tok + "' is out of range for a float");
  return v;
}

std::vector<double> numbers(const std::vector<std::string>& t, std::size_t min, std::size_t max,
                            const std::string& file, long line, const char* what) {
  std::size_t n = t.size() - 1;
  if (n < min || n > max)
    error_at(file, line,
             "'" + t[0] + "' needs " +
                 (min == max ? std::to_string(min)
                             : std::to_string(min) + " to " + std::to_string(max)) +
                 " numbers, got " + std::to_string(n));
  std::vector<double> out;
  for (std::size_t i = 1; i < t.size(); ++i) out.push_back(number(t[i], file, line, what));
  return out;
}

// Resolves one face index (1-based, or negative = relative) against `count` elements.
long face_index(const std::string& s, long count, const std::string& file, long line,
                const char* what, const char* plural) {
  if (s.empty()) error_at(file, line, std::string("empty ") + what + " index in face");
  char* end = nullptr;
  errno = 0;
  long v = std::strtol(s.c_str(), &end, 10);
  if (*end != '\0' || errno == ERANGE)
    error_at(file, line, std::string("malformed ") + what + " index '" + s + "' in face");
  long resolved = v < 0 ? count + v + 1 : v;
  if (v == 0 || resolved < 1 || resolved > count)
    error_at(file, line,
             std::string("face ") + what + " index " + s + " out of range (" +
                 std::to_string(count) + " " + (count == 1 ? what : plural) + " so far)");
  return resolved;
}

// Checks a face's vertex references and returns the vertex each one names (1-based).
std::vector<long> check_face(const std::vector<std::string>& t, long nv, long nvt, long nvn,
                             const std::string& file, long line) {
  if (t.size() < 4)
    error_at(file, line, "face needs at least 3 vertices, got " + std::to_string(t.size() - 1));
  std::vector<long> vertices;
  for (std::size_t i = 1; i < t.size(); ++i) {
    const std::string& ref = t[i];
    std::size_t s1 = ref.find('/');
    vertices.push_back(face_index(ref.substr(0, s1), nv, file, line, "vertex", "vertices"));
    if (s1 == std::string::npos) continue;
    std::size_t s2 = ref.find('/', s1 + 1);
    std::string vt = ref.substr(s1 + 1, s2 == std::string::npos ? std::string::npos : s2 - s1 - 1);
    if (!vt.empty()) face_index(vt, nvt, file, line, "texture coordinate", "texture coordinates");
    if (s2 != std::string::npos) {
      std::string vn = ref.substr(s2 + 1);
      if (vn.find('/') != std::string::npos)
        error_at(file, line, "malformed face vertex '" + ref + "'");
      face_index(vn, nvn, file, line, "normal", "normals");
    }
  }
  return vertices;
}

// "1 face<middle> gets" or "N faces<middle> get".
std::string faces_get(long n, const std::string& middle = "") {
  return std::to_string(n) + (n == 1 ? " face" + middle + " gets" : " faces" + middle + " get");
}

}  // namespace

std::string material_key(std::size_t index) {
  return "rg" + std::to_string(index);
}

std::string default_material_mtl() {
  return std::string("newmtl ") + kDefaultMaterialKey + "\nKd 0.8 0.8 0.8\nillum 1\n";
}

ObjCheck check_obj_text(const std::string& text, const std::string& file,
                        const std::vector<MaterialSource>& materials,
                        const std::vector<std::string>& missing, bool materials_matter,
                        const LoadLog& log) {
  std::map<std::string, std::size_t> by_name;  // the first material of each name
  for (std::size_t i = 0; i < materials.size(); ++i) {
    const auto [it, fresh] = by_name.emplace(materials[i].name, i);
    if (!fresh)
      log.warn(materials[i].file + ":" + std::to_string(materials[i].line) + ": material '" +
               materials[i].name + "' is defined again; the first, " + materials[it->second].file +
               ":" + std::to_string(materials[it->second].line) + ", is the one used");
  }
  // Faces that get the default material, by cause: before any `usemtl`, and under each
  // `usemtl` of an unknown name (the line of its first `usemtl`).
  struct Cause {
    long line = 0, faces = 0;
  };
  Cause unassigned, assigned;  // `assigned`: faces with a material of their own
  std::map<std::string, Cause> unknown;
  Cause* current = &unassigned;
  bool empty_named = false;
  long nv = 0, nvt = 0, nvn = 0;
  std::vector<glm::vec3> positions;  // as tinyobjloader stores them: floats
  std::vector<glm::vec3> polygon;
  std::set<std::string> ignored;
  const std::string body = for_each_line(
      text, file, [&](long line, const std::vector<std::string>& t, const std::string& raw) {
        const std::string& k = t[0];
        if (k == "v") {
          const std::vector<double> x = numbers(t, 3, 6, file, line, "vertex coordinate");
          if (t.size() == 6) error_at(file, line, "'v' needs 3, 4 or 6 numbers, got 5");
          positions.emplace_back(x[0], x[1], x[2]);
          ++nv;
        } else if (k == "vt") {
          numbers(t, 1, 3, file, line, "texture coordinate");
          ++nvt;
        } else if (k == "vn") {
          numbers(t, 3, 3, file, line, "normal coordinate");
          ++nvn;
        } else if (k == "f") {
          const std::vector<long> vertices = check_face(t, nv, nvt, nvn, file, line);
          if (current->faces++ == 0 && current->line == 0) current->line = line;
          if (vertices.size() == 3) return raw;
          // A concave polygon goes on as its triangles, one `f` line each; a convex one
          // tinyobjloader triangulates (polygon.h says why).
          polygon.clear();
          for (long v : vertices) polygon.push_back(positions[static_cast<std::size_t>(v - 1)]);
          if (is_convex(polygon)) return raw;
          const PolygonTriangles tris = triangulate_polygon(polygon);
          if (tris.fan)
            log.warn(file + ":" + std::to_string(line) + ": a polygon of " +
                     std::to_string(vertices.size()) +
                     " vertices that ear clipping could not split (self-intersecting, or too "
                     "many vertices) is triangulated as a fan");
          std::string out;
          for (const std::array<int, 3>& tri : tris.triangles)
            out += (out.empty() ? "f " : "\nf ") + t[tri[0] + 1] + " " + t[tri[1] + 1] + " " +
                   t[tri[2] + 1];
          return out;
        } else if (k == "mtllib") {
          if (t.size() < 2) error_at(file, line, "'mtllib' needs a file name");
          return std::string();  // the loader names every library once, first
        } else if (k == "usemtl") {
          const std::string name = rest_of(raw, "usemtl");
          if (auto it = by_name.find(name); it != by_name.end()) {
            if (name.empty() && !empty_named) {
              empty_named = true;
              log.warn(file + ":" + std::to_string(line) +
                       ": 'usemtl' without a name: it names the material whose 'newmtl' has "
                       "none (" +
                       materials[it->second].file + ":" +
                       std::to_string(materials[it->second].line) + ")");
            }
            current = &assigned;
            return "usemtl " + material_key(it->second);
          }
          current = &unknown.try_emplace(name, Cause{line, 0}).first->second;
          return std::string("usemtl ") + kDefaultMaterialKey;
        } else if (k == "o" || k == "g" || k == "s") {
        } else if (ignored.insert(k).second) {
          log.warn(file + ":" + std::to_string(line) + ": '" + k +
                   "' statements are ignored (only triangles and polygons are rendered)");
        }
        return raw;
      });
  ObjCheck out;
  out.text = "mtllib materials.mtl\n";
  if (unassigned.faces > 0) {
    out.text += std::string("usemtl ") + kDefaultMaterialKey + "\n";
    if (materials_matter)
      log.warn(file + ":" + std::to_string(unassigned.line) + ": " +
               faces_get(unassigned.faces, " before any 'usemtl'") + " " + kDefaultDescription);
  }
  std::string why_unknown = materials.empty() && missing.empty() ? " (there is no 'mtllib')" : "";
  for (const std::string& m : missing) why_unknown += " (mtllib '" + m + "' could not be read)";
  for (const auto& [name, c] : unknown) {
    if (c.faces == 0 || !materials_matter) continue;  // nothing is drawn with it
    log.warn(file + ":" + std::to_string(c.line) + ": " +
             (name.empty() ? std::string("'usemtl' without a name")
                           : "usemtl '" + name + "': no such material in the mtllib file(s)") +
             why_unknown + "; its " + faces_get(c.faces) + " " + kDefaultDescription);
  }
  out.uses_default = unassigned.faces > 0 || !unknown.empty();
  out.text += body;
  return out;
}

MtlCheck check_mtl_text(const std::string& text, const std::string& file, std::size_t first,
                        const LoadLog& log) {
  MtlCheck out;
  std::set<std::string> ignored;
  out.text = for_each_line(
      text, file, [&](long line, const std::vector<std::string>& t, const std::string& raw) {
        const std::string& k = t[0];
        if (k == "newmtl") {
          const std::string name = rest_of(raw, "newmtl");
          if (name.empty())
            log.warn(file + ":" + std::to_string(line) +
                     ": 'newmtl' without a name (an empty 'usemtl' names it)");
          out.materials.push_back({name, file, line});
          return "newmtl " + material_key(first + out.materials.size() - 1);
        }
        if (out.materials.empty()) error_at(file, line, "'" + k + "' before any 'newmtl'");
        if (k == "Kd" || k == "Ks" || k == "Ke" || k == "Ka" || k == "Tf") {
          if (t.size() > 1 && (t[1] == "spectral" || t[1] == "xyz"))
            error_at(file, line, "'" + k + " " + t[1] + "' colours are not supported (use RGB)");
          numbers(t, 1, 3, file, line, "colour component");
          if (t.size() == 3) error_at(file, line, "'" + k + "' needs 1 or 3 numbers, got 2");
          for (std::size_t i = 1; i < t.size(); ++i)
            if (number(t[i], file, line, "colour component") < 0.0)
              error_at(file, line, "'" + k + "' component " + t[i] + " is negative");
        } else if (k == "Ni" || k == "Ns" || k == "d" || k == "Tr") {
          numbers(t, 1, 1, file, line, "value");
        } else if (k == "illum") {
          numbers(t, 1, 1, file, line, "illumination model");
        } else if (ignored.insert(k).second) {
          log.warn(file + ":" + std::to_string(line) + ": '" + k +
                   "' is ignored (rastergi models Lambertian, mirror, glass and emission only; "
                   "no textures)");
        }
        return raw;
      });
  return out;
}

std::vector<MtllibRef> obj_mtllibs(const std::string& text) {
  std::vector<MtllibRef> out;
  std::istringstream in(text);
  long n = 0;
  for (std::string line; std::getline(in, line);) {
    ++n;
    auto t = tokens(line.substr(0, line.find('#')));
    if (t.size() >= 2 && t[0] == "mtllib")
      for (std::size_t i = 1; i < t.size(); ++i) out.push_back({t[i], n});
  }
  return out;
}

}  // namespace rg
