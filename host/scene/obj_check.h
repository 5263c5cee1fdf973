// OBJ and MTL text checked line by line before tinyobjloader parses it, and handed to
// it with every material resolved. tinyobjloader is lenient (an unparsable number
// becomes 0, an out-of-range face index is only warned about, with the wrong line) and
// reads material names only up to a space: these checks give the user the file and
// line, and rename every material to an index so that names with spaces, empty names
// and unknown names all reach tinyobjloader as names it reads the same way.
#pragma once

#include <string>
#include <vector>

#include "host/scene/load_log.h"

namespace rg {

// A material as its MTL file names it: the rest of its `newmtl` line, trimmed.
struct MaterialSource {
  std::string name, file;
  long line = 0;
};

// The name tinyobjloader sees for material `index` of all libraries, and for the
// default material (Lambert, albedo 0.8, as other renderers use) that faces without a
// known material get.
std::string material_key(std::size_t index);
inline constexpr const char* kDefaultMaterialKey = "rg_default";
// The default material's MTL text.
std::string default_material_mtl();

struct MtlCheck {
  std::string text;                       // each `newmtl` renamed to material_key()
  std::vector<MaterialSource> materials;  // in order; keys from `first`
};
// Throws rg::Error("file:line: ...") at the first malformed line; warns through `log`.
// `first`: how many materials earlier libraries defined.
MtlCheck check_mtl_text(const std::string& text, const std::string& file, std::size_t first,
                        const LoadLog& log);

struct MtllibRef {
  std::string name;
  long line = 0;
};
// The `mtllib` names of an OBJ text, in order, with their lines.
std::vector<MtllibRef> obj_mtllibs(const std::string& text);

struct ObjCheck {
  // The text as checked (comments removed), `mtllib` lines blanked, every `usemtl`
  // naming a material_key() or kDefaultMaterialKey, every concave polygon replaced by
  // its triangles (triangulate_polygon, one `f` line each); before it one `mtllib` line (the
  // loader gives tinyobjloader every library as one text) and, where faces come before
  // any `usemtl`, a `usemtl` of the default material. tinyobjloader's line numbers are
  // therefore off by those lines; every error it could report is caught here first.
  std::string text;
  bool uses_default = false;  // the default material must be defined
};
// `materials`: what the libraries define (the first of a name counts); `missing`: the
// libraries that could not be read, named in the warnings about unknown materials.
// `materials_matter` false (the shape gives every face its material): faces without a
// known material are not warned about.
ObjCheck check_obj_text(const std::string& text, const std::string& file,
                        const std::vector<MaterialSource>& materials,
                        const std::vector<std::string>& missing, bool materials_matter,
                        const LoadLog& log);

}  // namespace rg
