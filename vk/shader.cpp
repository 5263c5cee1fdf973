// SPIR-V words of an embedded shader and its module.
#include "vk/shader.h"

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "host/base/embedded_files.h"
#include "host/base/error.h"

namespace rg::vk {
namespace {
constexpr uint32_t kSpirvMagic = 0x07230203;
}  // namespace

Unique<VkShaderModule> load_shader(Context& ctx, std::string_view spirv_name) {
  const std::string path = "spirv/" + std::string(spirv_name) + ".spv";
  const EmbeddedFile& file = embedded_file(path);
  if (file.size == 0 || file.size % 4 != 0)
    throw Error("internal error: " + path + " is " + std::to_string(file.size) +
                " bytes, not a whole number of SPIR-V words");
  // Embedded bytes carry no alignment guarantee; vkCreateShaderModule reads words.
  std::vector<uint32_t> words(file.size / 4);
  std::memcpy(words.data(), file.data, file.size);
  if (words[0] != kSpirvMagic) throw Error("internal error: " + path + " is not SPIR-V");
  VkShaderModuleCreateInfo info{};
  info.sType = VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO;
  info.codeSize = words.size() * sizeof(uint32_t);
  info.pCode = words.data();
  VkShaderModule module = VK_NULL_HANDLE;
  VK_CHECK(vkCreateShaderModule(ctx.device(), &info, nullptr, &module));
  return Unique<VkShaderModule>(ctx.device(), module, vkDestroyShaderModule);
}

}  // namespace rg::vk
