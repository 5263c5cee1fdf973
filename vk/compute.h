// A compute pipeline from an embedded SPIR-V shader with one descriptor set (binding i
// of the given type i) and an optional push-constant block, and the commands that run
// it: bind, then per dispatch its set, its push constants and the workgroups.
#pragma once

#include <vulkan/vulkan.h>

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "vk/context.h"
#include "vk/descriptors.h"
#include "vk/unique.h"

namespace rg::vk {

class ComputePipeline {
 public:
  ComputePipeline() = default;  // empty; only to be assigned to
  // spirv_name: the shader's file name, e.g. "roundtrip.comp" for the build's embedded
  // "spirv/roundtrip.comp.spv".
  ComputePipeline(Context& ctx, std::string_view spirv_name, std::vector<VkDescriptorType> bindings,
                  uint32_t push_constant_bytes);

  const SetLayout& set_layout() const { return set_layout_; }
  VkPipelineLayout layout() const { return layout_.get(); }
  VkPipeline handle() const { return pipeline_.get(); }

  void bind(VkCommandBuffer cmd) const;
  // After bind(): binds `set`, pushes `push_bytes` (which must equal the pipeline's) and
  // dispatches `groups_x` workgroups; throws past the device's workgroup count limit.
  void dispatch(VkCommandBuffer cmd, VkDescriptorSet set, const void* push, uint32_t push_bytes,
                uint32_t groups_x) const;

 private:
  SetLayout set_layout_;
  Unique<VkPipelineLayout> layout_;
  Unique<VkPipeline> pipeline_;
  uint32_t push_bytes_ = 0;
  uint32_t max_groups_x_ = 0;
  std::string name_;  // for error messages
};

}  // namespace rg::vk
