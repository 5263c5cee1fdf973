// The error path shared by input validation, OpenCL and Vulkan.
#include "host/base/error.h"

#include <string>

namespace rg {

void error_at(const std::string& file, long line, const std::string& what) {
  // Appended piece by piece: GCC 12 reports a false -Wrestrict on "lit" + string&&.
  std::string msg = file;
  if (line > 0) {
    msg += ':';
    msg += std::to_string(line);
  }
  msg += ": ";
  msg += what;
  throw Error(msg);
}

void api_error(const char* api, const char* call, long code, const char* code_name,
               const char* file, int line, const std::string& reason) {
  std::string where = file;
  if (auto slash = where.find_last_of('/'); slash != std::string::npos)
    where = where.substr(slash + 1);
  std::string msg = std::string(api) + " call failed: " + call + " returned " + code_name + " (" +
                    std::to_string(code) + ") at " + where + ":" + std::to_string(line);
  if (!reason.empty()) msg += "\n" + reason;
  throw Error(msg);
}

const char* cl_error_name(int code) {
  switch (code) {
#define RG_CASE(name, value) \
  case value:                \
    return #name;
    RG_CASE(CL_SUCCESS, 0)
    RG_CASE(CL_DEVICE_NOT_FOUND, -1)
    RG_CASE(CL_DEVICE_NOT_AVAILABLE, -2)
    RG_CASE(CL_COMPILER_NOT_AVAILABLE, -3)
    RG_CASE(CL_MEM_OBJECT_ALLOCATION_FAILURE, -4)
    RG_CASE(CL_OUT_OF_RESOURCES, -5)
    RG_CASE(CL_OUT_OF_HOST_MEMORY, -6)
    RG_CASE(CL_PROFILING_INFO_NOT_AVAILABLE, -7)
    RG_CASE(CL_MEM_COPY_OVERLAP, -8)
    RG_CASE(CL_BUILD_PROGRAM_FAILURE, -11)
    RG_CASE(CL_MAP_FAILURE, -12)
    RG_CASE(CL_EXEC_STATUS_ERROR_FOR_EVENTS_IN_WAIT_LIST, -14)
    RG_CASE(CL_COMPILE_PROGRAM_FAILURE, -15)
    RG_CASE(CL_LINKER_NOT_AVAILABLE, -16)
    RG_CASE(CL_LINK_PROGRAM_FAILURE, -17)
    RG_CASE(CL_INVALID_VALUE, -30)
    RG_CASE(CL_INVALID_DEVICE_TYPE, -31)
    RG_CASE(CL_INVALID_PLATFORM, -32)
    RG_CASE(CL_INVALID_DEVICE, -33)
    RG_CASE(CL_INVALID_CONTEXT, -34)
    RG_CASE(CL_INVALID_QUEUE_PROPERTIES, -35)
    RG_CASE(CL_INVALID_COMMAND_QUEUE, -36)
    RG_CASE(CL_INVALID_MEM_OBJECT, -38)
    RG_CASE(CL_INVALID_BINARY, -42)
    RG_CASE(CL_INVALID_BUILD_OPTIONS, -43)
    RG_CASE(CL_INVALID_PROGRAM, -44)
    RG_CASE(CL_INVALID_PROGRAM_EXECUTABLE, -45)
    RG_CASE(CL_INVALID_KERNEL_NAME, -46)
    RG_CASE(CL_INVALID_KERNEL_DEFINITION, -47)
    RG_CASE(CL_INVALID_KERNEL, -48)
    RG_CASE(CL_INVALID_ARG_INDEX, -49)
    RG_CASE(CL_INVALID_ARG_VALUE, -50)
    RG_CASE(CL_INVALID_ARG_SIZE, -51)
    RG_CASE(CL_INVALID_KERNEL_ARGS, -52)
    RG_CASE(CL_INVALID_WORK_DIMENSION, -53)
    RG_CASE(CL_INVALID_WORK_GROUP_SIZE, -54)
    RG_CASE(CL_INVALID_WORK_ITEM_SIZE, -55)
    RG_CASE(CL_INVALID_GLOBAL_OFFSET, -56)
    RG_CASE(CL_INVALID_EVENT_WAIT_LIST, -57)
    RG_CASE(CL_INVALID_EVENT, -58)
    RG_CASE(CL_INVALID_OPERATION, -59)
    RG_CASE(CL_INVALID_BUFFER_SIZE, -61)
    RG_CASE(CL_INVALID_GLOBAL_WORK_SIZE, -63)
    RG_CASE(CL_PLATFORM_NOT_FOUND_KHR, -1001)
#undef RG_CASE
    default:
      return "unknown OpenCL error";
  }
}

const char* vk_result_name(int code) {
  switch (code) {
#define RG_CASE(name, value) \
  case value:                \
    return #name;
    RG_CASE(VK_SUCCESS, 0)
    RG_CASE(VK_NOT_READY, 1)
    RG_CASE(VK_TIMEOUT, 2)
    RG_CASE(VK_INCOMPLETE, 5)
    RG_CASE(VK_ERROR_OUT_OF_HOST_MEMORY, -1)
    RG_CASE(VK_ERROR_OUT_OF_DEVICE_MEMORY, -2)
    RG_CASE(VK_ERROR_INITIALIZATION_FAILED, -3)
    RG_CASE(VK_ERROR_DEVICE_LOST, -4)
    RG_CASE(VK_ERROR_MEMORY_MAP_FAILED, -5)
    RG_CASE(VK_ERROR_LAYER_NOT_PRESENT, -6)
    RG_CASE(VK_ERROR_EXTENSION_NOT_PRESENT, -7)
    RG_CASE(VK_ERROR_FEATURE_NOT_PRESENT, -8)
    RG_CASE(VK_ERROR_INCOMPATIBLE_DRIVER, -9)
    RG_CASE(VK_ERROR_TOO_MANY_OBJECTS, -10)
    RG_CASE(VK_ERROR_FORMAT_NOT_SUPPORTED, -11)
    RG_CASE(VK_ERROR_FRAGMENTED_POOL, -12)
    RG_CASE(VK_ERROR_UNKNOWN, -13)
    RG_CASE(VK_ERROR_OUT_OF_POOL_MEMORY, -1000069000)
#undef RG_CASE
    default:
      return "unknown VkResult";
  }
}

}  // namespace rg
