// Mitsuba 3 XML scenes (mitsuba_scene.h), read with pugixml. What is read:
//  - <scene version>, <default name value> and $name in any attribute value;
//  - the first <sensor type="perspective"> (fov, fov_axis or focal_length, to_world),
//    its <film type="hdrfilm"> (width, height) and its <sampler> (sample_count);
//  - <integrator>: only max_depth is read (one less, our count); a type other than
//    'path' is warned about;
//  - <bsdf> diffuse, twosided, smooth conductor (a mirror) and smooth dielectric (glass),
//    at the top level with an id, nested in a shape, or referred to by <ref id>;
//  - <shape> obj, ply, rectangle, cube and sphere with to_world, flip_normals, a BSDF
//    and an <emitter type="area">.
// Anything else that would change the image is an error naming the element and its
// line; what does not (or only a little) is a warning.
#include "host/scene/mitsuba_scene.h"

#include <algorithm>
#include <cctype>
#include <cfloat>
#include <charconv>
#include <climits>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <glm/gtc/matrix_transform.hpp>
#include <initializer_list>
#include <map>
#include <optional>
#include <pugixml.hpp>
#include <string_view>
#include <system_error>
#include <vector>

#include "host/base/error.h"
#include "host/scene/mesh.h"
#include "host/scene/obj_mesh.h"
#include "host/scene/ply_mesh.h"
#include "host/scene/text_encoding.h"

namespace rg {
namespace {

using pugi::xml_node;

constexpr double kPi = 3.14159265358979323846;
constexpr long kMaxResolution = 16384;
constexpr int kMaxBsdfNesting = 16;  // twosided in twosided...: bounds the recursion

// "<shape type="ply" id="walls">", as errors and warnings name an element.
std::string describe(xml_node n) {
  std::string s = "<";
  s += n.name();
  for (const char* a : {"type", "id", "name"}) {
    if (const pugi::xml_attribute at = n.attribute(a)) {
      s += ' ';
      s += a;
      s += "=\"";
      s += at.value();
      s += '"';
    }
  }
  return s + ">";
}

std::string lower(std::string s) {
  for (char& ch : s) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  return s;
}

bool is(xml_node n, const char* tag) {
  return std::strcmp(n.name(), tag) == 0;
}

// Mitsuba 0.x wrote property names in camelCase (intIOR, toWorld); Mitsuba 3 renames
// them so when it loads such a file, and so do we.
std::string snake_case(const std::string& s) {
  std::string out;
  bool after_lower = false;
  for (char ch : s) {
    const auto u = static_cast<unsigned char>(ch);
    if (std::isupper(u)) {
      if (after_lower) out += '_';
      out += static_cast<char>(std::tolower(u));
      after_lower = false;
    } else {
      out += ch;
      after_lower = std::islower(u) || std::isdigit(u);
    }
  }
  return out;
}

// The file, its lines, and how errors and warnings name an element.
class Ctx {
 public:
  Ctx(const std::string& file, const std::string& text, const LoadLog& load_log)
      : path(file), log(load_log) {
    starts_.push_back(0);
    for (std::size_t i = 0; i < text.size(); ++i)
      if (text[i] == '\n') starts_.push_back(i + 1);
  }
  long line_at(std::ptrdiff_t offset) const {
    if (offset < 0) return 0;  // pugixml knows no offset: the message has no line
    return static_cast<long>(
        std::upper_bound(starts_.begin(), starts_.end(), static_cast<std::size_t>(offset)) -
        starts_.begin());
  }
  long line(xml_node n) const { return line_at(n.offset_debug()); }
  // "s.xml:12: <bsdf type="diffuse">"
  std::string at(xml_node n) const {
    const long l = line(n);
    return path + (l > 0 ? ":" + std::to_string(l) : std::string()) + ": " + describe(n);
  }
  [[noreturn]] void fail(xml_node n, const std::string& what) const {
    error_at(path, line(n), describe(n) + ": " + what);
  }
  void warn(xml_node n, const std::string& what) const { log.warn(at(n) + ": " + what); }
  std::string prop_name(xml_node n) const {
    const std::string s = n.attribute("name").value();
    return legacy ? snake_case(s) : s;
  }

  const std::string& path;
  const LoadLog& log;
  bool legacy = false;  // version 0.x: camelCase names

 private:
  std::vector<std::size_t> starts_;  // the offset at which each line starts
};

// --- attribute values ----------------------------------------------------------------

void need(const Ctx& c, xml_node n, const char* attr) {
  if (!n.attribute(attr)) c.fail(n, std::string("missing ") + attr + "=\"...\"");
}

void only_attributes(const Ctx& c, xml_node n, std::initializer_list<const char*> allowed) {
  for (const pugi::xml_attribute a : n.attributes()) {
    bool ok = false;
    std::string list;
    for (const char* name : allowed) {
      ok = ok || std::strcmp(a.name(), name) == 0;
      list += (list.empty() ? "" : ", ") + std::string(name);
    }
    if (!ok) c.fail(n, std::string("unknown attribute ") + a.name() + " (expected " + list + ")");
  }
}

std::string quoted(xml_node n, const char* attr) {
  return std::string(attr) + "=\"" + n.attribute(attr).value() + "\"";
}

// Mitsuba separates numbers by commas, spaces or both.
std::vector<double> parse_numbers(const Ctx& c, xml_node n, const char* attr) {
  need(c, n, attr);
  const std::string text = n.attribute(attr).value();
  auto sep = [](char ch) {
    return ch == ' ' || ch == '\t' || ch == '\n' || ch == '\r' || ch == ',';
  };
  std::vector<double> out;
  std::size_t i = 0;
  while (i < text.size()) {
    if (sep(text[i])) {
      ++i;
      continue;
    }
    std::size_t j = i;
    while (j < text.size() && !sep(text[j])) ++j;
    const std::string token = text.substr(i, j - i);
    std::string_view digits = token;
    if (digits.front() == '+') digits.remove_prefix(1);  // from_chars refuses a '+'
    double d = 0.0;
    const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), d);
    if (ec == std::errc::result_out_of_range)
      c.fail(n, quoted(n, attr) + ": '" + token + "' is out of range for a float");
    if (digits.empty() || ec != std::errc() || end != digits.data() + digits.size())
      c.fail(n, quoted(n, attr) + ": '" + token + "' is not a number");
    if (!std::isfinite(d)) c.fail(n, quoted(n, attr) + ": '" + token + "' is not finite");
    if (std::fabs(d) > static_cast<double>(FLT_MAX))
      c.fail(n, quoted(n, attr) + ": '" + token + "' is out of range for a float");
    out.push_back(d);
    i = j;
  }
  return out;
}

std::vector<double> numbers(const Ctx& c, xml_node n, const char* attr,
                            std::initializer_list<std::size_t> counts) {
  std::vector<double> v = parse_numbers(c, n, attr);
  std::string list;
  for (std::size_t k : counts) {
    if (v.size() == k) return v;
    list += (list.empty() ? "" : " or ") + std::to_string(k);
  }
  c.fail(n, quoted(n, attr) + ": expected " + list + " number(s), got " + std::to_string(v.size()));
}

double number(const Ctx& c, xml_node n, const char* attr) {
  return numbers(c, n, attr, {1})[0];
}

glm::dvec3 vec3_attr(const Ctx& c, xml_node n, const char* attr) {
  const std::vector<double> v = numbers(c, n, attr, {3});
  return {v[0], v[1], v[2]};
}

// `value="x y z"` (or one number where `single`), or attributes x, y, z.
glm::dvec3 value_or_xyz(const Ctx& c, xml_node n, double fallback, bool single) {
  if (n.attribute("value")) {
    if (n.attribute("x") || n.attribute("y") || n.attribute("z"))
      c.fail(n, "give value=\"...\" or x, y, z, not both");
    const std::vector<double> v =
        single ? numbers(c, n, "value", {1, 3}) : numbers(c, n, "value", {3});
    return v.size() == 1 ? glm::dvec3(v[0]) : glm::dvec3(v[0], v[1], v[2]);
  }
  glm::dvec3 out(fallback);
  for (int i = 0; i < 3; ++i) {
    const char* axis = i == 0 ? "x" : i == 1 ? "y" : "z";
    if (n.attribute(axis)) out[i] = number(c, n, axis);
  }
  return out;
}

long integer(const Ctx& c, xml_node n, const char* attr, long lo, long hi) {
  need(c, n, attr);
  std::string_view t = n.attribute(attr).value();
  while (!t.empty() && std::isspace(static_cast<unsigned char>(t.front()))) t.remove_prefix(1);
  while (!t.empty() && std::isspace(static_cast<unsigned char>(t.back()))) t.remove_suffix(1);
  if (!t.empty() && t.front() == '+') t.remove_prefix(1);
  long v = 0;
  const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
  const bool whole = !t.empty() && end == t.data() + t.size();
  if (whole && (ec == std::errc::result_out_of_range || (ec == std::errc() && (v < lo || v > hi))))
    c.fail(n, quoted(n, attr) + ": must be in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                  "]");
  if (!whole || ec != std::errc()) c.fail(n, quoted(n, attr) + ": not an integer");
  return v;
}

bool is_identifier_char(char ch) {
  return std::isalnum(static_cast<unsigned char>(ch)) || ch == '_';
}

using Params = std::map<std::string, std::string>;

// `value` with each $name replaced by its <default>.
std::string substitute(const Ctx& c, xml_node n, const char* attr, const std::string& value,
                       const Params& params) {
  std::string out;
  for (std::size_t i = 0; i < value.size();) {
    if (value[i] != '$') {
      out += value[i++];
      continue;
    }
    std::size_t j = i + 1;
    while (j < value.size() && is_identifier_char(value[j])) ++j;
    const std::string name = value.substr(i + 1, j - i - 1);
    const std::string q = std::string(attr) + "=\"" + value + "\"";
    if (name.empty()) c.fail(n, q + ": '$' without a parameter name");
    const auto it = params.find(name);
    if (it == params.end())
      c.fail(n, q + ": unresolved parameter $" + name + " (no <default name=\"" + name +
                    "\" value=\"...\"/> before it in the <scene>)");
    out += it->second;
    i = j;
  }
  return out;
}

// Every attribute of every element but the <default>s (read already) gets its $names
// replaced, once, before anything is read: so every value, read or not, is checked.
class Substitute : public pugi::xml_tree_walker {
 public:
  Substitute(const Ctx& c, const Params& params, xml_node root)
      : c_(c), params_(params), root_(root) {}
  bool for_each(xml_node& n) override {
    if (n.type() != pugi::node_element) return true;
    if (n.parent() == root_ && is(n, "default")) return true;
    for (pugi::xml_attribute a : n.attributes())
      if (std::strchr(a.value(), '$'))
        a.set_value(substitute(c_, n, a.name(), a.value(), params_).c_str());
    return true;
  }

 private:
  const Ctx& c_;
  const Params& params_;
  xml_node root_;
};

// --- transforms ------------------------------------------------------------------------

// A unit vector perpendicular to `n` (Duff et al. 2017, as Mitsuba's coordinate_system).
glm::dvec3 perpendicular(const glm::dvec3& n) {
  const double sign = std::copysign(1.0, n.z);
  const double a = -1.0 / (sign + n.z);
  const double b = n.x * n.y * a;
  return {1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x};
}

// Mitsuba's lookat: the columns are left, up, dir and origin, with left = up x dir.
glm::dmat4 lookat(const Ctx& c, xml_node op) {
  need(c, op, "origin");
  need(c, op, "target");
  const glm::dvec3 origin = vec3_attr(c, op, "origin");
  const glm::dvec3 to = vec3_attr(c, op, "target") - origin;
  if (!(glm::length(to) > 0.0)) c.fail(op, "target equals origin");
  const glm::dvec3 dir = glm::normalize(to);
  glm::dvec3 up = op.attribute("up") ? vec3_attr(c, op, "up") : glm::dvec3(0.0);
  if (glm::length(up) == 0.0) up = perpendicular(dir);
  const glm::dvec3 l = glm::cross(glm::normalize(up), dir);
  if (!(glm::length(l) > 1e-9)) c.fail(op, "up is parallel to the view direction");
  const glm::dvec3 left = glm::normalize(l);
  const glm::dvec3 new_up = glm::cross(dir, left);
  return glm::dmat4(glm::dvec4(left, 0.0), glm::dvec4(new_up, 0.0), glm::dvec4(dir, 0.0),
                    glm::dvec4(origin, 1.0));
}

// The operations in the order listed, each applied after (left of) those before it.
glm::dmat4 parse_transform(const Ctx& c, xml_node t) {
  glm::dmat4 m(1.0);
  for (const xml_node op : t.children()) {
    if (op.type() != pugi::node_element) continue;
    std::string k = op.name();
    if (c.legacy && k == "lookAt") k = "lookat";
    glm::dmat4 step(1.0);
    if (k == "translate") {
      only_attributes(c, op, {"value", "x", "y", "z"});
      step = glm::translate(glm::dmat4(1.0), value_or_xyz(c, op, 0.0, false));
    } else if (k == "rotate") {
      only_attributes(c, op, {"value", "x", "y", "z", "angle"});
      const glm::dvec3 axis = value_or_xyz(c, op, 0.0, false);
      need(c, op, "angle");
      const double degrees = number(c, op, "angle");
      if (!(glm::length(axis) > 0.0)) c.fail(op, "the rotation axis is zero");
      step = glm::rotate(glm::dmat4(1.0), glm::radians(degrees), glm::normalize(axis));
    } else if (k == "scale") {
      only_attributes(c, op, {"value", "x", "y", "z"});
      step = glm::scale(glm::dmat4(1.0), value_or_xyz(c, op, 1.0, true));
    } else if (k == "matrix") {
      only_attributes(c, op, {"value"});
      const std::vector<double> v = numbers(c, op, "value", {16, 9});
      const int size = v.size() == 16 ? 4 : 3;
      for (int r = 0; r < size; ++r)
        for (int col = 0; col < size; ++col)
          step[col][r] = v[static_cast<std::size_t>(size * r + col)];
      if (step[0][3] != 0.0 || step[1][3] != 0.0 || step[2][3] != 0.0 || step[3][3] != 1.0)
        c.fail(op, "its last row must be 0 0 0 1 (a projective transform is not supported)");
    } else if (k == "lookat") {
      only_attributes(c, op, {"origin", "target", "up"});
      step = lookat(c, op);
    } else {
      c.fail(op,
             "unknown transform operation (expected translate, rotate, scale, matrix or "
             "lookat)");
    }
    m = step * m;
  }
  return m;
}

// --- plugins' properties ---------------------------------------------------------------

// The children of one plugin, each read at most once: what no one reads is warned about
// as ignored by finish().
class Props {
 public:
  Props(const Ctx& c, xml_node plugin) : c_(c), plugin_(plugin) {
    std::map<std::string, xml_node> named;
    for (const xml_node k : plugin.children()) {
      if (k.type() != pugi::node_element) continue;
      kids_.push_back({k, c.prop_name(k), false});
      if (kids_.back().name.empty()) continue;
      const auto [it, fresh] = named.emplace(kids_.back().name, k);
      if (!fresh)
        c.fail(k, "given twice in " + describe(plugin) + " (first on line " +
                      std::to_string(c.line(it->second)) + ")");
    }
  }

  xml_node peek(const std::string& name) const {
    for (const Kid& k : kids_)
      if (!k.used && k.name == name) return k.node;
    return {};
  }
  xml_node take(const std::string& name) {
    for (Kid& k : kids_) {
      if (!k.used && k.name == name) {
        k.used = true;
        return k.node;
      }
    }
    return {};
  }
  // Nested plugins of these tags, in document order. A <ref> with a name other than
  // "bsdf" is a property (a texture, a medium): not one of these.
  std::vector<xml_node> take_objects(std::initializer_list<const char*> tags) {
    std::vector<xml_node> out;
    for (Kid& k : kids_) {
      if (k.used) continue;
      bool match = false;
      for (const char* t : tags) match = match || is(k.node, t);
      if (!match || (is(k.node, "ref") && !k.name.empty() && k.name != "bsdf")) continue;
      k.used = true;
      out.push_back(k.node);
    }
    return out;
  }
  void finish() const {
    for (const Kid& k : kids_)
      if (!k.used) c_.warn(k.node, "ignored (" + describe(plugin_) + " does not read it here)");
  }

  std::optional<double> number(const std::string& name) {
    const xml_node k = typed(name, {"float", "integer"});
    if (!k) return std::nullopt;
    return rg::number(c_, k, "value");
  }
  std::optional<long> integer(const std::string& name, long lo, long hi) {
    const xml_node k = typed(name, {"integer"});
    if (!k) return std::nullopt;
    return rg::integer(c_, k, "value", lo, hi);
  }
  std::optional<bool> boolean(const std::string& name) {
    const xml_node k = typed(name, {"boolean"});
    if (!k) return std::nullopt;
    need(c_, k, "value");
    const std::string v = lower(k.attribute("value").value());
    if (v != "true" && v != "false") c_.fail(k, quoted(k, "value") + ": expected true or false");
    return v == "true";
  }
  std::optional<std::string> string(const std::string& name) {
    const xml_node k = typed(name, {"string"});
    if (!k) return std::nullopt;
    need(c_, k, "value");
    return std::string(k.attribute("value").value());
  }
  // <rgb> (one or three numbers), <spectrum> or <float> (one number).
  std::optional<glm::dvec3> color(const std::string& name) {
    const xml_node k = take(name);
    if (!k) return std::nullopt;
    std::vector<double> v;
    if (is(k, "rgb")) {
      v = numbers(c_, k, "value", {1, 3});
    } else if (is(k, "spectrum")) {
      if (k.attribute("filename")) c_.fail(k, "spectra from files are not supported (use <rgb>)");
      need(c_, k, "value");
      if (std::strchr(k.attribute("value").value(), ':'))
        c_.fail(k, "wavelength:value spectra are not supported (use <rgb>)");
      v = numbers(c_, k, "value", {1});
    } else if (is(k, "float") || is(k, "integer")) {
      v = numbers(c_, k, "value", {1});
    } else if (is(k, "texture") || is(k, "ref")) {
      c_.fail(k, "textures are not supported (give an <rgb>)");
    } else {
      c_.fail(k, "expected <rgb>, <spectrum> or <float>");
    }
    return v.size() == 1 ? glm::dvec3(v[0]) : glm::dvec3(v[0], v[1], v[2]);
  }
  std::optional<glm::dvec3> point(const std::string& name) {
    const xml_node k = typed(name, {"point", "vector"});
    if (!k) return std::nullopt;
    only_attributes(c_, k, {"name", "value", "x", "y", "z"});
    return value_or_xyz(c_, k, 0.0, false);
  }
  std::optional<glm::dmat4> transform(const std::string& name) {
    const xml_node k = typed(name, {"transform"});
    if (!k) return std::nullopt;
    return parse_transform(c_, k);
  }

 private:
  struct Kid {
    xml_node node;
    std::string name;
    bool used;
  };
  xml_node typed(const std::string& name, std::initializer_list<const char*> tags) {
    const xml_node k = take(name);
    if (!k) return {};
    std::string list;
    for (const char* t : tags) {
      if (is(k, t)) return k;
      list += (list.empty() ? "<" : " or <") + std::string(t) + ">";
    }
    c_.fail(k, "expected " + list);
  }

  const Ctx& c_;
  xml_node plugin_;
  std::vector<Kid> kids_;
};

// The plugin's type, one of `supported` (else an error listing them).
std::string plugin_type(const Ctx& c, xml_node n, std::initializer_list<const char*> supported,
                        const std::string& note = "") {
  const std::string type = n.attribute("type").value();
  std::string list;
  for (const char* s : supported) {
    if (type == s) return type;
    list += (list.empty() ? "" : ", ") + std::string(s);
  }
  c.fail(n, (type.empty() ? std::string("missing type=\"...\"") : "plugin not supported") +
                " (supported: " + list + note + ")");
}

// --- the loader's state ----------------------------------------------------------------

struct State {
  const Ctx& c;
  const SceneFiles& files;
  Scene& scene;
  std::map<std::string, NamedMaterial> bsdfs;
  std::map<std::string, long> ids;  // every id seen, with its line: Mitsuba's are unique
  bool integrator_seen = false;

  void define_id(xml_node n) {
    const std::string id = n.attribute("id").value();
    if (id.empty()) return;
    const auto [it, fresh] = ids.emplace(id, c.line(n));
    if (!fresh)
      c.fail(n, "id \"" + id + "\" is used already (line " + std::to_string(it->second) + ")");
  }
};

// --- BSDFs -----------------------------------------------------------------------------

// Mitsuba's ior_data.h: the names int_ior and ext_ior may take.
std::optional<double> named_ior(const std::string& name) {
  static const std::map<std::string, double> table = {
      {"vacuum", 1.0},      {"helium", 1.00004},         {"hydrogen", 1.00013},
      {"air", 1.000277},    {"carbon dioxide", 1.00045}, {"water", 1.3330},
      {"acetone", 1.36},    {"ethanol", 1.361},          {"carbon tetrachloride", 1.461},
      {"glycerol", 1.4729}, {"benzene", 1.501},          {"silicone oil", 1.52045},
      {"bromine", 1.661},   {"water ice", 1.31},         {"fused quartz", 1.458},
      {"pyrex", 1.470},     {"acrylic glass", 1.49},     {"polypropylene", 1.49},
      {"bk7", 1.5046},      {"sodium chloride", 1.544},  {"amber", 1.55},
      {"pet", 1.5750},      {"diamond", 2.419},
  };
  const auto it = table.find(lower(name));
  if (it == table.end()) return std::nullopt;
  return it->second;
}

double ior_prop(const Ctx& c, Props& p, const char* name, double fallback) {
  const xml_node k = p.take(name);
  if (!k) return fallback;
  if (is(k, "float") || is(k, "integer")) {
    const double v = number(c, k, "value");
    if (!(v > 0.0)) c.fail(k, "an index of refraction must be above 0");
    return v;
  }
  if (!is(k, "string")) c.fail(k, "expected <float> or <string>");
  need(c, k, "value");
  const std::optional<double> v = named_ior(k.attribute("value").value());
  if (!v)
    c.fail(k, quoted(k, "value") +
                  ": unknown material (known: vacuum, helium, hydrogen, air, carbon dioxide, "
                  "water, acetone, ethanol, carbon tetrachloride, glycerol, benzene, silicone "
                  "oil, bromine, water ice, fused quartz, pyrex, acrylic glass, polypropylene, "
                  "bk7, sodium chloride, amber, pet, diamond; or a number as <float>)");
  return *v;
}

void set_color(RgMaterial& m, const glm::dvec3& v) {
  for (int i = 0; i < 3; ++i) m.color[i] = static_cast<float>(v[i]);
}

NamedMaterial mitsuba_default_bsdf() {
  NamedMaterial d;
  d.material.type = RG_MAT_DIFFUSE;
  set_color(d.material, glm::dvec3(0.5));
  d.material.ior = 1.0f;
  d.name = "default (Mitsuba's diffuse 0.5)";
  return d;
}

NamedMaterial load_bsdf(State& s, xml_node n, int depth);

NamedMaterial resolve_ref(const State& s, xml_node r) {
  need(s.c, r, "id");
  const std::string id = r.attribute("id").value();
  const auto it = s.bsdfs.find(id);
  if (it == s.bsdfs.end())
    s.c.fail(r, "unresolved reference: no <bsdf id=\"" + id + "\"> before this line");
  return it->second;
}

NamedMaterial bsdf_or_ref(State& s, xml_node n, int depth) {
  return is(n, "ref") ? resolve_ref(s, n) : load_bsdf(s, n, depth);
}

NamedMaterial load_bsdf(State& s, xml_node n, int depth) {
  const Ctx& c = s.c;
  if (depth > kMaxBsdfNesting) c.fail(n, "BSDFs nested too deeply");
  const std::string type = plugin_type(c, n, {"diffuse", "twosided", "conductor", "dielectric"});
  Props p(c, n);
  NamedMaterial out;
  RgMaterial& m = out.material;
  m.ior = 1.0f;
  if (type == "twosided") {
    // Our surfaces have no back-face BSDF of their own: the one BSDF serves both sides.
    const std::vector<xml_node> inner = p.take_objects({"bsdf", "ref"});
    if (inner.empty()) c.fail(n, "needs the BSDF it makes two-sided, as a <bsdf> or <ref>");
    if (inner.size() > 2) c.fail(inner[2], "a twosided BSDF takes one or two BSDFs");
    out = bsdf_or_ref(s, inner[0], depth + 1);
    if (inner.size() == 2) {
      bsdf_or_ref(s, inner[1], depth + 1);
      c.warn(inner[1], "ignored: the back face gets the front face's BSDF");
    }
  } else if (type == "diffuse") {
    m.type = RG_MAT_DIFFUSE;
    glm::dvec3 albedo(0.5);
    const xml_node r = p.peek("reflectance");
    if (r && (is(r, "texture") || is(r, "ref"))) {
      p.take("reflectance");
      c.warn(r, "textures are not supported: reflectance 0.5 is used");
    } else if (const std::optional<glm::dvec3> v = p.color("reflectance")) {
      albedo = *v;
    }
    set_color(m, albedo);
  } else if (type == "conductor") {
    m.type = RG_MAT_MIRROR;
    const glm::dvec3 ks = p.color("specular_reflectance").value_or(glm::dvec3(1.0));
    set_color(m, ks);
    const std::string material = p.string("material").value_or("none");
    const bool eta = static_cast<bool>(p.take("eta")), k = static_cast<bool>(p.take("k"));
    if (lower(material) != "none" || eta || k)
      c.warn(n, std::string("the metal's Fresnel colour (") +
                    (lower(material) != "none" ? "material \"" + material + "\"" : "eta, k") +
                    ") is approximated by a perfect mirror of reflectance "
                    "specular_reflectance");
  } else {  // dielectric
    m.type = RG_MAT_GLASS;
    const double int_ior = ior_prop(c, p, "int_ior", 1.5046);    // bk7
    const double ext_ior = ior_prop(c, p, "ext_ior", 1.000277);  // air
    m.ior = static_cast<float>(int_ior / ext_ior);
    set_color(m, p.color("specular_transmittance").value_or(glm::dvec3(1.0)));
    const xml_node kr = p.peek("specular_reflectance");
    if (const std::optional<glm::dvec3> v = p.color("specular_reflectance"))
      if (*v != glm::dvec3(1.0))
        c.warn(kr, "ignored: glass reflects what Fresnel's equations give, untinted");
  }
  p.finish();
  const std::string id = n.attribute("id").value();
  if (!id.empty()) {
    out.name = id;
  } else if (out.name.empty()) {
    out.name = type + " (" + c.path + ":" + std::to_string(c.line(n)) + ")";
  }
  check_material(out.material, c.at(n));
  if (!id.empty()) {
    s.define_id(n);
    s.bsdfs[id] = out;
  }
  return out;
}

void add_area_emitter(const Ctx& c, xml_node e, NamedMaterial& m) {
  plugin_type(c, e, {"area"});
  Props p(c, e);
  const glm::dvec3 radiance = p.color("radiance").value_or(glm::dvec3(1.0));
  p.finish();
  for (int i = 0; i < 3; ++i) m.material.emission[i] = static_cast<float>(radiance[i]);
  m.name += " + area emitter";
  check_material(m.material, c.at(e));
}

// --- shapes ----------------------------------------------------------------------------

Mesh built_in_mesh(std::vector<glm::vec3> vertices, const std::string& object) {
  Mesh m;
  const std::size_t n = vertices.size() / 3;
  m.vertices = std::move(vertices);
  m.tri_material.assign(n, -1);
  m.tri_object.assign(n, 0);
  m.object_names = {object};
  return m;
}

// [-1, 1]^2 in z = 0, front face +z.
std::vector<glm::vec3> rectangle_triangles() {
  return {{-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, -1, 0}, {1, 1, 0}, {-1, 1, 0}};
}

// [-1, 1]^3, every face's front outward.
std::vector<glm::vec3> cube_triangles() {
  std::vector<glm::vec3> v;
  for (int a = 0; a < 3; ++a) {
    for (const float sign : {-1.0f, 1.0f}) {
      glm::vec3 n(0.0f), u(0.0f), w(0.0f);
      n[a] = sign;
      u[(a + 1) % 3] = 1.0f;
      w[(a + 2) % 3] = 1.0f;
      if (sign < 0.0f) std::swap(u, w);  // cross(u, w) = n
      const glm::vec3 q[4] = {n - u - w, n + u - w, n + u + w, n - u + w};
      for (const int i : {0, 1, 2, 0, 2, 3}) v.push_back(q[i]);
    }
  }
  return v;
}

// The unit sphere as `segments` around and segments / 2 rings from pole to pole, faces
// outward, watertight (a shared vertex comes out the same for each face). The polyhedron is
// inscribed, so its area (and an emissive sphere's power) is a little below 4 pi r^2: by about 0.8
// (pi / segments)^2 relative, 0.36% at 48 segments, 0.003% at 512.
std::vector<glm::vec3> sphere_triangles(int segments) {
  const int rings = segments / 2;
  auto p = [&](int i, int j) -> glm::vec3 {
    if (i == 0) return {0.0f, 0.0f, 1.0f};
    if (i == rings) return {0.0f, 0.0f, -1.0f};
    const double theta = kPi * i / rings, phi = 2.0 * kPi * (j % segments) / segments;
    return glm::vec3(glm::dvec3(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi),
                                std::cos(theta)));
  };
  std::vector<glm::vec3> v;
  v.reserve(static_cast<std::size_t>(3 * segments * (segments - 2)));
  for (int i = 0; i < rings; ++i) {
    for (int j = 0; j < segments; ++j) {
      const glm::vec3 a = p(i, j), b = p(i + 1, j), c = p(i + 1, j + 1), d = p(i, j + 1);
      if (i + 1 < rings) v.insert(v.end(), {a, b, c});  // b == c at the south pole
      if (i > 0) v.insert(v.end(), {a, c, d});          // a == d at the north pole
    }
  }
  return v;
}

// Enough segments that, seen from the camera at the scene's resolution, a facet spans
// at most about 1.5 pixels (flat facets show in shading and reflections long before
// they show on the outline). A --width/--height above the scene's gives bigger facets.
int sphere_segments(const Scene& scene, const glm::dmat4& to_world) {
  constexpr int kMin = 48, kMax = 512;
  constexpr double kFacetPixels = 1.5;
  const glm::dvec3 centre(to_world[3]);
  const double r =
      std::max({glm::length(glm::dvec3(to_world[0])), glm::length(glm::dvec3(to_world[1])),
                glm::length(glm::dvec3(to_world[2]))});
  const double d = glm::length(centre - glm::dvec3(scene.camera.eye));
  if (!(d > 1.001 * r)) return kMax;  // the camera is inside or on it
  const double half_fov = std::tan(glm::radians(static_cast<double>(scene.camera.fov_y_deg)) / 2);
  const double radius_px = std::tan(std::asin(r / d)) / half_fov * 0.5 * scene.settings.height;
  const double n = std::ceil(2.0 * kPi * radius_px / kFacetPixels);
  if (!(n < kMax)) return kMax;
  const int even = (static_cast<int>(n) + 1) / 2 * 2;
  return std::clamp(even, kMin, kMax);
}

// Mitsuba reads neither `mtllib` nor `usemtl`: the shape's BSDF colours every face.
Mesh read_mesh_file(const State& s, const std::string& type, const std::string& file) {
  const std::string bytes = s.files.read(file);
  if (type == "ply") return read_ply_mesh(bytes, file, s.c.log);
  return read_obj_mesh(s.files, file, bytes, false, s.c.log);
}

void load_shape(State& s, xml_node n) {
  const Ctx& c = s.c;
  const std::string type = plugin_type(c, n, {"obj", "ply", "rectangle", "cube", "sphere"});
  s.define_id(n);
  const std::string where = c.at(n);
  const std::string id = n.attribute("id").value();
  Props p(c, n);
  glm::dmat4 m = p.transform("to_world").value_or(glm::dmat4(1.0));
  std::string file;
  Mesh mesh;
  // Mitsuba's rectangle and sphere are analytic: their normals go through the normal
  // transform, which keeps them facing the same side under a mirroring to_world, where
  // a winding (ours, and Mitsuba's meshes: obj, ply, cube) turns around.
  bool analytic = false;
  if (type == "obj" || type == "ply") {
    const xml_node f = p.peek("filename");
    const std::optional<std::string> name = p.string("filename");
    if (!name) c.fail(n, "missing <string name=\"filename\" value=\"...\"/>");
    if (name->empty()) c.fail(f, "the file name is empty");
    file = s.files.join(dir_of(c.path), *name);
  } else if (type == "rectangle") {
    mesh = built_in_mesh(rectangle_triangles(), id.empty() ? type : id);
    analytic = true;
  } else if (type == "cube") {
    mesh = built_in_mesh(cube_triangles(), id.empty() ? type : id);
  } else {  // sphere
    const glm::dvec3 centre = p.point("center").value_or(glm::dvec3(0.0));
    const xml_node rn = p.peek("radius");
    const double radius = p.number("radius").value_or(1.0);
    if (!(radius > 0.0)) c.fail(rn, "the radius must be above 0");
    m = m * glm::translate(glm::dmat4(1.0), centre) *
        glm::scale(glm::dmat4(1.0), glm::dvec3(radius));
    mesh = built_in_mesh(sphere_triangles(sphere_segments(s.scene, m)), id.empty() ? type : id);
    analytic = true;
  }
  const bool flip = p.boolean("flip_normals").value_or(false);
  p.boolean("face_normals");  // shading uses face normals always
  std::optional<NamedMaterial> material;
  for (const xml_node b : p.take_objects({"bsdf", "ref"})) {
    if (material) c.fail(b, "a shape takes one BSDF");
    material = bsdf_or_ref(s, b, 0);
  }
  if (!material) material = mitsuba_default_bsdf();
  const std::vector<xml_node> emitters = p.take_objects({"emitter"});
  if (emitters.size() > 1) c.fail(emitters[1], "a shape takes one emitter");
  if (!emitters.empty()) add_area_emitter(c, emitters[0], *material);
  p.finish();

  if (!file.empty()) {
    try {
      mesh = read_mesh_file(s, type, file);
    } catch (const Error& e) {
      throw Error(where + ": " + e.what());
    }
  }
  if (flip != (analytic && glm::determinant(glm::dmat3(m)) < 0.0))
    for (std::size_t t = 0; 3 * t + 2 < mesh.vertices.size(); ++t)
      std::swap(mesh.vertices[3 * t + 1], mesh.vertices[3 * t + 2]);
  add_mesh(s.scene, mesh, glm::mat4(m), material, where, c.log);
}

// --- sensor ----------------------------------------------------------------------------

void load_film(const Ctx& c, xml_node f, int& width, int& height) {
  plugin_type(c, f, {"hdrfilm"});
  Props p(c, f);
  width = static_cast<int>(p.integer("width", 1, kMaxResolution).value_or(768));
  height = static_cast<int>(p.integer("height", 1, kMaxResolution).value_or(576));
  for (const xml_node r : p.take_objects({"rfilter"}))
    c.warn(r, "ignored (the renderer filters pixels its own way)");
  for (const char* crop : {"crop_offset_x", "crop_offset_y", "crop_width", "crop_height"})
    if (const xml_node k = p.take(crop)) c.warn(k, "ignored (the whole film is rendered)");
  // These choose the output file's format, not the image: nothing to warn about.
  for (const char* format : {"file_format", "pixel_format", "component_format"}) p.take(format);
  p.finish();
}

void load_sampler(const Ctx& c, xml_node smp, Scene& scene) {
  const std::string type = smp.attribute("type").value();
  Props p(c, smp);
  const std::optional<long> spp = p.integer("sample_count", 1, 1L << 24);
  if (spp) scene.settings.spp = static_cast<unsigned>(*spp);
  if (type != "independent")
    c.warn(smp, std::string("its sample pattern is ignored (samples are independent)") +
                    (spp ? "; its sample_count is used" : ""));
  p.finish();
}

void load_sensor(const Ctx& c, xml_node n, Scene& scene) {
  plugin_type(c, n, {"perspective"});
  Props p(c, n);
  int width = 768, height = 576;  // Mitsuba's hdrfilm
  const std::vector<xml_node> films = p.take_objects({"film"});
  if (films.size() > 1) c.fail(films[1], "a sensor takes one film");
  if (!films.empty()) load_film(c, films[0], width, height);
  const std::vector<xml_node> samplers = p.take_objects({"sampler"});
  if (samplers.size() > 1) c.fail(samplers[1], "a sensor takes one sampler");
  if (!samplers.empty()) load_sampler(c, samplers[0], scene);

  const xml_node fov_node = p.peek("fov"), axis_node = p.peek("fov_axis"),
                 focal_node = p.peek("focal_length");
  const std::optional<double> fov = p.number("fov");
  const std::optional<std::string> axis_given = p.string("fov_axis");
  const std::optional<std::string> focal = p.string("focal_length");
  if (fov && focal) c.fail(focal_node, "give fov or focal_length, not both");
  const double aspect = static_cast<double>(width) / height;
  double degrees = 0.0;
  std::string axis;
  if (fov) {
    degrees = *fov;
    if (!(degrees > 0.0 && degrees < 180.0)) c.fail(fov_node, "must be in (0, 180) degrees");
    axis = lower(axis_given.value_or("x"));
    if (axis == "smaller") axis = aspect > 1.0 ? "y" : "x";
    if (axis == "larger") axis = aspect > 1.0 ? "x" : "y";
    if (axis != "x" && axis != "y" && axis != "diagonal")
      c.fail(axis_node, "expected x, y, diagonal, smaller or larger");
  } else {
    // A 35 mm film frame (36 x 24 mm) behind a lens of that focal length, as Mitsuba.
    std::string mm = focal.value_or("50mm");
    if (mm.size() > 2 && mm.compare(mm.size() - 2, 2, "mm") == 0) mm.resize(mm.size() - 2);
    double f = 0.0;
    const auto [end, ec] = std::from_chars(mm.data(), mm.data() + mm.size(), f);
    if (ec != std::errc() || end != mm.data() + mm.size() || !(f > 0.0) || !std::isfinite(f))
      c.fail(focal_node, "expected a length in millimetres above 0, e.g. \"50mm\"");
    degrees = 2.0 * glm::degrees(std::atan(std::sqrt(36.0 * 36.0 + 24.0 * 24.0) / (2.0 * f)));
    axis = "diagonal";
    if (axis_given) c.warn(axis_node, "ignored (focal_length gives the diagonal field of view)");
  }
  const double t = std::tan(glm::radians(degrees) / 2.0);
  const double ty = axis == "x"   ? t / aspect
                    : axis == "y" ? t
                                  : t / std::sqrt(1.0 + aspect * aspect);
  for (const char* clip : {"near_clip", "far_clip"})
    if (const xml_node k = p.take(clip)) c.warn(k, "ignored (nothing is clipped)");
  for (const char* offset : {"principal_point_offset_x", "principal_point_offset_y"})
    if (const xml_node k = p.take(offset))
      c.warn(k, "ignored (the image is centred on the view direction)");
  const glm::dmat4 m = p.transform("to_world").value_or(glm::dmat4(1.0));
  p.finish();

  const glm::dvec3 eye(m * glm::dvec4(0, 0, 0, 1));
  const glm::dvec3 dir(m * glm::dvec4(0, 0, 1, 0));
  const glm::dvec3 up(m * glm::dvec4(0, 1, 0, 0));
  const glm::dvec3 left(m * glm::dvec4(1, 0, 0, 0));
  if (!(glm::length(dir) > 0.0) || !(glm::length(up) > 0.0) ||
      !(glm::length(glm::cross(glm::normalize(dir), glm::normalize(up))) > 1e-6))
    c.fail(n, "to_world gives no view direction and up vector (a zero scale?)");
  // Mitsuba renders camera +x to image left; ours is always cross(up, dir).
  if (glm::dot(left, glm::cross(up, dir)) < 0.0)
    c.warn(n, "to_world mirrors the image (a negative scale): it is rendered unmirrored");
  scene.camera.eye = glm::vec3(eye);
  scene.camera.look_at = glm::vec3(eye + glm::normalize(dir));
  scene.camera.up = glm::vec3(glm::normalize(up));
  scene.camera.fov_y_deg = static_cast<float>(2.0 * glm::degrees(std::atan(ty)));
  scene.settings.width = width;
  scene.settings.height = height;
}

void load_integrator(State& s, xml_node n) {
  const Ctx& c = s.c;
  // Mitsuba's path tracer solves the equation our estimator and our reference path
  // tracer do; any other integrator asks for a different picture.
  const std::string type = n.attribute("type").value();
  if (!s.integrator_seen && type != "path")
    c.warn(n,
           "ignored (the renderer solves full global illumination, as Mitsuba's 'path' "
           "does; only max_depth is read)");
  s.integrator_seen = true;
  for (const xml_node k : n.children()) {
    if (k.type() != pugi::node_element || c.prop_name(k) != "max_depth") continue;
    if (!is(k, "integer")) c.fail(k, "expected <integer>");
    const long depth = integer(c, k, "value", LONG_MIN, LONG_MAX);
    if (depth <= 0) continue;  // -1: unbounded
    // Mitsuba counts one more than render.max_depth does: its 2 is direct light only,
    // our 1 (one surface, then its connection to a light).
    if (depth == 1) {
      c.warn(k, "max_depth 1 (emitters only) is not modelled; direct light is rendered too");
      s.scene.settings.max_depth = 1;
    } else {
      s.scene.settings.max_depth = static_cast<unsigned>(std::min(depth - 1, 100000L));
    }
  }
}

}  // namespace

Scene load_mitsuba_scene(const SceneFiles& files, const std::string& path, const LoadLog& log,
                         Scene scene) {
  const std::string text = decode_text(files.read(path), path, log);
  Ctx c(path, text, log);
  pugi::xml_document doc;
  const pugi::xml_parse_result parsed =
      doc.load_buffer(text.data(), text.size(), pugi::parse_default, pugi::encoding_utf8);
  if (!parsed)
    error_at(path, c.line_at(parsed.offset), std::string("malformed XML: ") + parsed.description());
  const xml_node root = doc.document_element();
  for (xml_node k = root.next_sibling(); k; k = k.next_sibling())
    if (k.type() == pugi::node_element) c.fail(k, "a second top element (after <scene>)");
  if (!is(root, "scene")) c.fail(root, "the top element must be <scene version=\"3.0.0\">");

  Params params;
  for (const xml_node d : root.children("default")) {
    only_attributes(c, d, {"name", "value"});
    need(c, d, "name");
    need(c, d, "value");
    const std::string name = d.attribute("name").value();
    if (name.empty() || !std::all_of(name.begin(), name.end(), is_identifier_char))
      c.fail(d, "a parameter name is letters, digits and '_'");
    const std::string value = substitute(c, d, "value", d.attribute("value").value(), params);
    if (!params.emplace(name, value).second)
      c.warn(d, "defined again: the first value, \"" + params[name] + "\", is used");
  }
  Substitute substitute_all(c, params, root);
  doc.traverse(substitute_all);

  need(c, root, "version");
  const std::string version = root.attribute("version").value();
  int major = 0;
  const auto [end, ec] = std::from_chars(version.data(), version.data() + version.size(), major);
  if (ec != std::errc() || (end != version.data() + version.size() && *end != '.'))
    c.fail(root, quoted(root, "version") + ": expected major.minor.patch, e.g. 3.0.0");
  c.legacy = major < 2;

  State s{c, files, scene, {}, {}, false};
  // The sensor first, wherever it is: a sphere's tessellation depends on the view.
  xml_node sensor;
  for (const xml_node k : root.children("sensor")) {
    if (!sensor) {
      sensor = k;
      load_sensor(c, k, scene);
    } else {
      c.warn(k, "ignored: only the first sensor (line " + std::to_string(c.line(sensor)) +
                    ") is rendered");
    }
  }
  if (!sensor) c.fail(root, "no <sensor type=\"perspective\">: the scene needs a camera");

  for (const xml_node k : root.children()) {
    if (k.type() != pugi::node_element) continue;
    if (is(k, "default") || is(k, "sensor")) continue;  // read above
    if (is(k, "integrator")) {
      load_integrator(s, k);
    } else if (is(k, "bsdf")) {
      if (!k.attribute("id")) c.warn(k, "has no id: no shape can refer to it");
      load_bsdf(s, k, 0);
    } else if (is(k, "shape")) {
      load_shape(s, k);
    } else if (is(k, "emitter")) {
      if (std::string(k.attribute("type").value()) == "area")
        c.fail(k, "an area emitter belongs inside the <shape> that emits");
      plugin_type(c, k, {}, "area, inside a <shape>");
    } else if (is(k, "include")) {
      c.fail(k, "not supported: copy the included file's elements into this one");
    } else {
      c.fail(k,
             "element not supported here (supported in <scene>: default, sensor, "
             "integrator, bsdf, shape)");
    }
  }
  const std::string stem = std::filesystem::path(path).stem().string();
  scene.name = stem.empty() ? "scene" : stem;
  return scene;
}

}  // namespace rg
