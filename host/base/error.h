// One error path for the whole program: user-input errors carry a location
// ("scene.json: camera.fov_y: ..."), API failures carry the call, the result code and
// the reason. main() prints what() and exits non-zero.
#pragma once

#include <stdexcept>
#include <string>

namespace rg {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// An error in the user's input, e.g. error_at("cornell.obj", 112, "face index 7 ...").
[[noreturn]] void error_at(const std::string& file, long line, const std::string& what);

// A failed API call: "clBuildProgram failed: CL_BUILD_PROGRAM_FAILURE (-11) at x.cpp:12".
[[noreturn]] void api_error(const char* api, const char* call, long code, const char* code_name,
                            const char* file, int line, const std::string& reason = {});

const char* cl_error_name(int code);
const char* vk_result_name(int code);

}  // namespace rg

// Checks kept in release builds: every OpenCL and Vulkan call goes through these.
#define CL_CHECK(call)                                                                        \
  do {                                                                                        \
    const int rg_cl_err_ = (call);                                                            \
    if (rg_cl_err_ != 0)                                                                      \
      ::rg::api_error("OpenCL", #call, rg_cl_err_, ::rg::cl_error_name(rg_cl_err_), __FILE__, \
                      __LINE__);                                                              \
  } while (0)

#define VK_CHECK(call)                                                                         \
  do {                                                                                         \
    const int rg_vk_res_ = static_cast<int>(call);                                             \
    if (rg_vk_res_ < 0)                                                                        \
      ::rg::api_error("Vulkan", #call, rg_vk_res_, ::rg::vk_result_name(rg_vk_res_), __FILE__, \
                      __LINE__);                                                               \
  } while (0)
