// Shader modules from the SPIR-V the build compiles (vk/shaders/) and embeds.
#pragma once

#include <string_view>

#include "vk/context.h"
#include "vk/unique.h"

namespace rg::vk {

// spirv_name: the shader's file name, e.g. "gbuffer.vert" for "spirv/gbuffer.vert.spv".
// Throws rg::Error naming it if the build did not embed it or it is not SPIR-V.
Unique<VkShaderModule> load_shader(Context& ctx, std::string_view spirv_name);

}  // namespace rg::vk
