// Layouts, pipeline and dispatch of rg::vk::ComputePipeline.
#include "vk/compute.h"

#include "host/base/error.h"
#include "vk/shader.h"

namespace rg::vk {

ComputePipeline::ComputePipeline(Context& ctx, std::string_view spirv_name,
                                 std::vector<VkDescriptorType> bindings,
                                 uint32_t push_constant_bytes)
    : push_bytes_(push_constant_bytes), name_(spirv_name) {
  const VkDevice device = ctx.device();
  const VkPhysicalDeviceLimits& limits = ctx.properties().limits;
  max_groups_x_ = limits.maxComputeWorkGroupCount[0];
  if (push_bytes_ % 4 != 0 || push_bytes_ > limits.maxPushConstantsSize)
    throw Error("internal error: " + name_ + ": " + std::to_string(push_bytes_) +
                " bytes of push constants (must be a multiple of 4, at most " +
                std::to_string(limits.maxPushConstantsSize) + ")");
  set_layout_ = SetLayout(device, std::move(bindings), VK_SHADER_STAGE_COMPUTE_BIT);
  layout_ =
      create_pipeline_layout(device, set_layout_.get(), VK_SHADER_STAGE_COMPUTE_BIT, push_bytes_);

  const Unique<VkShaderModule> module = load_shader(ctx, spirv_name);
  VkComputePipelineCreateInfo info{};
  info.sType = VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO;
  info.stage.sType = VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO;
  info.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
  info.stage.module = module.get();
  info.stage.pName = "main";
  info.layout = layout_.get();
  VkPipeline pipeline = VK_NULL_HANDLE;
  VK_CHECK(vkCreateComputePipelines(device, VK_NULL_HANDLE, 1, &info, nullptr, &pipeline));
  pipeline_ = Unique<VkPipeline>(device, pipeline, vkDestroyPipeline);
}

void ComputePipeline::bind(VkCommandBuffer cmd) const {
  vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline_.get());
}

void ComputePipeline::dispatch(VkCommandBuffer cmd, VkDescriptorSet set, const void* push,
                               uint32_t push_bytes, uint32_t groups_x) const {
  if (push_bytes != push_bytes_ || (push_bytes > 0 && push == nullptr))
    throw Error("internal error: " + name_ + " takes " + std::to_string(push_bytes_) +
                " bytes of push constants, given " + std::to_string(push_bytes));
  if (groups_x > max_groups_x_)
    throw Error("internal error: " + name_ + ": dispatch of " + std::to_string(groups_x) +
                " workgroups exceeds the device limit " + std::to_string(max_groups_x_));
  if (set != VK_NULL_HANDLE)
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, layout_.get(), 0, 1, &set, 0,
                            nullptr);
  if (push_bytes_ > 0)
    vkCmdPushConstants(cmd, layout_.get(), VK_SHADER_STAGE_COMPUTE_BIT, 0, push_bytes_, push);
  vkCmdDispatch(cmd, groups_x, 1, 1);
}

}  // namespace rg::vk
