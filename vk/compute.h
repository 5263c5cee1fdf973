// A compute pipeline built from an embedded SPIR-V shader whose only resources are
// storage buffers at bindings 0..N-1 of set 0 and an optional push-constant block.
#pragma once

#include <vulkan/vulkan.h>

#include <array>
#include <cstdint>
#include <initializer_list>
#include <string>
#include <string_view>

#include "vk/buffer.h"
#include "vk/context.h"

namespace rg::vk {

class ComputePipeline {
 public:
  ComputePipeline() = default;  // empty; only to be assigned to
  // spirv_name: the shader's file name, e.g. "roundtrip.comp" for the build's
  // embedded "spirv/roundtrip.comp.spv".
  ComputePipeline(Context& ctx, std::string_view spirv_name, uint32_t num_storage_buffers,
                  uint32_t push_constant_bytes);
  ~ComputePipeline();
  ComputePipeline(ComputePipeline&& other) noexcept;
  ComputePipeline& operator=(ComputePipeline&& other) noexcept;
  ComputePipeline(const ComputePipeline&) = delete;
  ComputePipeline& operator=(const ComputePipeline&) = delete;

  // Points bindings 0..N-1 at whole buffers, in order. Not while a command buffer that
  // uses this pipeline is pending: there is one descriptor set.
  void bind_buffers(std::initializer_list<const Buffer*> buffers);

  // Records bind, push constants (push_bytes must equal push_constant_bytes) and a
  // dispatch of gx * gy * gz workgroups.
  void dispatch(VkCommandBuffer cmd, uint32_t gx, uint32_t gy, uint32_t gz, const void* push,
                uint32_t push_bytes) const;

  VkPipeline handle() const { return pipeline_; }
  VkPipelineLayout layout() const { return layout_; }

 private:
  void release() noexcept;

  VkDevice device_ = VK_NULL_HANDLE;
  VkShaderModule module_ = VK_NULL_HANDLE;
  VkDescriptorSetLayout set_layout_ = VK_NULL_HANDLE;
  VkPipelineLayout layout_ = VK_NULL_HANDLE;
  VkPipeline pipeline_ = VK_NULL_HANDLE;
  VkDescriptorPool pool_ = VK_NULL_HANDLE;
  VkDescriptorSet set_ = VK_NULL_HANDLE;  // freed with pool_
  uint32_t num_buffers_ = 0;
  uint32_t push_bytes_ = 0;
  std::array<uint32_t, 3> max_groups_{};
  std::string name_;  // for error messages
};

}  // namespace rg::vk
