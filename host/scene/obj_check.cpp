// Line-by-line validation of OBJ/MTL statements (see obj_check.h).
#include "host/scene/obj_check.h"

#include <algorithm>
#include <cerrno>
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <set>
#include <sstream>

#include "host/base/error.h"

namespace rg {
namespace {

std::vector<std::string> tokens(const std::string& line) {
  std::istringstream in(line);
  std::vector<std::string> out;
  for (std::string t; in >> t;) out.push_back(t);
  return out;
}

// Visits each statement with its 1-based line number, joining '\' continuations
// the way tinyobjloader does not: a continued line is refused instead.
template <class F>
void for_each_line(const std::string& text, const std::string& file, F&& f) {
  std::istringstream in(text);
  std::string line;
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
    auto t = tokens(line);
    if (!t.empty()) f(n, t);
  }
}

double number(const std::string& tok, const std::string& file, long line, const char* what) {
  const char* s = tok.c_str();
  char* end = nullptr;
  errno = 0;
  double v = std::strtod(s, &end);
  if (end == s || *end != '\0')
    error_at(file, line, std::string("malformed ") + what + " '" + tok + "': not a number");
  if (!std::isfinite(v) || errno == ERANGE)
    error_at(file, line, std::string(what) + " '" + tok + "' is not a finite number");
  // tinyobjloader stores floats: a larger double would become infinite.
  if (std::fabs(v) > static_cast<double>(FLT_MAX))
    error_at(file, line, std::string(what) + " '" + tok + "' is out of range for a float");
  return v;
}

void numbers(const std::vector<std::string>& t, std::size_t min, std::size_t max,
             const std::string& file, long line, const char* what) {
  std::size_t n = t.size() - 1;
  if (n < min || n > max)
    error_at(file, line,
             "'" + t[0] + "' needs " +
                 (min == max ? std::to_string(min)
                             : std::to_string(min) + " to " + std::to_string(max)) +
                 " numbers, got " + std::to_string(n));
  for (std::size_t i = 1; i < t.size(); ++i) number(t[i], file, line, what);
}

// Resolves one face index (1-based, or negative = relative) against `count` elements.
void face_index(const std::string& s, long count, const std::string& file, long line,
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
}

}  // namespace

void check_obj_text(const std::string& text, const std::string& file,
                    const std::vector<std::string>& materials, std::vector<std::string>& warnings) {
  long nv = 0, nvt = 0, nvn = 0;
  std::set<std::string> ignored;
  for_each_line(text, file, [&](long line, const std::vector<std::string>& t) {
    const std::string& k = t[0];
    if (k == "v") {
      numbers(t, 3, 6, file, line, "vertex coordinate");
      if (t.size() == 6) error_at(file, line, "'v' needs 3, 4 or 6 numbers, got 5");
      ++nv;
    } else if (k == "vt") {
      numbers(t, 1, 3, file, line, "texture coordinate");
      ++nvt;
    } else if (k == "vn") {
      numbers(t, 3, 3, file, line, "normal coordinate");
      ++nvn;
    } else if (k == "f") {
      if (t.size() < 4)
        error_at(file, line, "face needs at least 3 vertices, got " + std::to_string(t.size() - 1));
      for (std::size_t i = 1; i < t.size(); ++i) {
        const std::string& ref = t[i];
        std::size_t s1 = ref.find('/');
        face_index(ref.substr(0, s1), nv, file, line, "vertex", "vertices");
        if (s1 == std::string::npos) continue;
        std::size_t s2 = ref.find('/', s1 + 1);
        std::string vt =
            ref.substr(s1 + 1, s2 == std::string::npos ? std::string::npos : s2 - s1 - 1);
        if (!vt.empty())
          face_index(vt, nvt, file, line, "texture coordinate", "texture coordinates");
        if (s2 != std::string::npos) {
          std::string vn = ref.substr(s2 + 1);
          if (vn.find('/') != std::string::npos)
            error_at(file, line, "malformed face vertex '" + ref + "'");
          face_index(vn, nvn, file, line, "normal", "normals");
        }
      }
    } else if (k == "o" || k == "g" || k == "s" || k == "usemtl" || k == "mtllib") {
      if ((k == "usemtl" || k == "mtllib") && t.size() < 2)
        error_at(file, line, "'" + k + "' needs a name");
      if (k == "usemtl" && std::find(materials.begin(), materials.end(), t[1]) == materials.end())
        error_at(file, line, "usemtl '" + t[1] + "': no such material in the mtllib file(s)");
    } else if (ignored.insert(k).second) {
      warnings.push_back(file + ":" + std::to_string(line) + ": '" + k +
                         "' statements are ignored (only triangles and polygons are rendered)");
    }
  });
}

std::vector<std::string> check_mtl_text(const std::string& text, const std::string& file,
                                        std::vector<std::string>& warnings) {
  std::vector<std::string> names;
  std::set<std::string> ignored;
  for_each_line(text, file, [&](long line, const std::vector<std::string>& t) {
    const std::string& k = t[0];
    if (k == "newmtl") {
      if (t.size() != 2) error_at(file, line, "'newmtl' needs exactly one name");
      names.push_back(t[1]);
      return;
    }
    if (names.empty()) error_at(file, line, "'" + k + "' before any 'newmtl'");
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
      warnings.push_back(file + ":" + std::to_string(line) + ": '" + k +
                         "' is ignored (rastergi models Lambertian, mirror, glass and "
                         "emission only; no textures)");
    }
  });
  return names;
}

std::vector<std::string> obj_mtllibs(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    auto t = tokens(line.substr(0, line.find('#')));
    if (t.size() >= 2 && t[0] == "mtllib")
      for (std::size_t i = 1; i < t.size(); ++i) out.push_back(t[i]);
  }
  return out;
}

}  // namespace rg
