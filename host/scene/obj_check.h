// Strict checks of OBJ and MTL text before tinyobjloader parses it. tinyobjloader is
// lenient: an unparsable number becomes 0 and an out-of-range face index is only
// warned about, with the wrong line. These checks give the user the file and line.
#pragma once

#include <string>
#include <vector>

namespace rg {

// Throws rg::Error("file:line: ...") at the first malformed line; appends notes about
// ignored statements to `warnings`. `materials` are the names the MTL files define
// (check_mtl_text returns them), so a 'usemtl' of an unknown name is caught here.
void check_obj_text(const std::string& text, const std::string& file,
                    const std::vector<std::string>& materials, std::vector<std::string>& warnings);
std::vector<std::string> check_mtl_text(const std::string& text, const std::string& file,
                                        std::vector<std::string>& warnings);

// The `mtllib` names of an OBJ text, in order.
std::vector<std::string> obj_mtllibs(const std::string& text);

}  // namespace rg
