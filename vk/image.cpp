// Image creation, shader module loading and timestamp reads of vk_image.h.
#include "vk/image.h"

#include <cstring>
#include <string>

#include "host/base/embedded_files.h"
#include "host/base/error.h"

namespace rg::vk {

Image::Image(Context& ctx, VkFormat format, uint32_t width, uint32_t height, uint32_t layers,
             VkImageUsageFlags usage, VkImageAspectFlags aspect)
    : width_(width), height_(height), layers_(layers) {
  const VkDevice device = ctx.device();
  const VkPhysicalDeviceLimits& limits = ctx.properties().limits;
  if (width == 0 || height == 0 || layers == 0 || width > limits.maxImageDimension2D ||
      height > limits.maxImageDimension2D || layers > limits.maxImageArrayLayers)
    throw Error("internal error: a " + std::to_string(width) + "x" + std::to_string(height) + "x" +
                std::to_string(layers) + " image exceeds the device limits (" +
                std::to_string(limits.maxImageDimension2D) + "^2, " +
                std::to_string(limits.maxImageArrayLayers) + " layers)");

  VkImageCreateInfo info{};
  info.sType = VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO;
  info.imageType = VK_IMAGE_TYPE_2D;
  info.format = format;
  info.extent = {width, height, 1};
  info.mipLevels = 1;
  info.arrayLayers = layers;
  info.samples = VK_SAMPLE_COUNT_1_BIT;
  info.tiling = VK_IMAGE_TILING_OPTIMAL;
  info.usage = usage;
  info.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
  info.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
  VkImage image = VK_NULL_HANDLE;
  VK_CHECK(vkCreateImage(device, &info, nullptr, &image));
  image_ = Unique<VkImage>(device, image, vkDestroyImage);

  VkMemoryRequirements req{};
  vkGetImageMemoryRequirements(device, image, &req);
  VkMemoryAllocateInfo alloc{};
  alloc.sType = VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO;
  alloc.allocationSize = req.size;
  alloc.memoryTypeIndex =
      ctx.find_memory_type(req.memoryTypeBits, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
  VkDeviceMemory memory = VK_NULL_HANDLE;
  VK_CHECK(vkAllocateMemory(device, &alloc, nullptr, &memory));
  memory_ = Unique<VkDeviceMemory>(device, memory, vkFreeMemory);
  VK_CHECK(vkBindImageMemory(device, image, memory, 0));

  auto make_view = [&](VkImageViewType type, uint32_t first, uint32_t count) {
    VkImageViewCreateInfo v{};
    v.sType = VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO;
    v.image = image;
    v.viewType = type;
    v.format = format;
    v.subresourceRange = {aspect, 0, 1, first, count};
    VkImageView view = VK_NULL_HANDLE;
    VK_CHECK(vkCreateImageView(device, &v, nullptr, &view));
    return Unique<VkImageView>(device, view, vkDestroyImageView);
  };
  array_view_ = make_view(VK_IMAGE_VIEW_TYPE_2D_ARRAY, 0, layers);
  layer_views_.reserve(layers);
  for (uint32_t i = 0; i < layers; ++i)
    layer_views_.push_back(make_view(VK_IMAGE_VIEW_TYPE_2D, i, 1));
}

Unique<VkShaderModule> load_shader(Context& ctx, std::string_view spirv_name) {
  const std::string path = "spirv/" + std::string(spirv_name) + ".spv";
  const EmbeddedFile& file = embedded_file(path);
  if (file.size == 0 || file.size % 4 != 0)
    throw Error("internal error: " + path + " is " + std::to_string(file.size) +
                " bytes, not a whole number of SPIR-V words");
  // Embedded bytes carry no alignment guarantee; vkCreateShaderModule reads words.
  std::vector<uint32_t> words(file.size / 4);
  std::memcpy(words.data(), file.data, file.size);
  VkShaderModuleCreateInfo info{};
  info.sType = VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO;
  info.codeSize = words.size() * sizeof(uint32_t);
  info.pCode = words.data();
  VkShaderModule module = VK_NULL_HANDLE;
  VK_CHECK(vkCreateShaderModule(ctx.device(), &info, nullptr, &module));
  return Unique<VkShaderModule>(ctx.device(), module, vkDestroyShaderModule);
}

DeviceTimer::DeviceTimer(Context& ctx) : device_(ctx.device()) {
  uint32_t count = 0;
  vkGetPhysicalDeviceQueueFamilyProperties(ctx.physical_device(), &count, nullptr);
  std::vector<VkQueueFamilyProperties> families(count);
  vkGetPhysicalDeviceQueueFamilyProperties(ctx.physical_device(), &count, families.data());
  const uint32_t bits = families.at(ctx.queue_family()).timestampValidBits;
  if (bits == 0) return;  // seconds() reports -1
  valid_mask_ = bits >= 64 ? ~uint64_t{0} : (uint64_t{1} << bits) - 1;
  period_ns_ = static_cast<double>(ctx.properties().limits.timestampPeriod);

  VkQueryPoolCreateInfo info{};
  info.sType = VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO;
  info.queryType = VK_QUERY_TYPE_TIMESTAMP;
  info.queryCount = 2;
  VkQueryPool pool = VK_NULL_HANDLE;
  VK_CHECK(vkCreateQueryPool(device_, &info, nullptr, &pool));
  pool_ = Unique<VkQueryPool>(device_, pool, vkDestroyQueryPool);
}

void DeviceTimer::begin(VkCommandBuffer cmd) {
  if (valid_mask_ == 0) return;
  vkCmdResetQueryPool(cmd, pool_.get(), 0, 2);
  vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, pool_.get(), 0);
}

void DeviceTimer::end(VkCommandBuffer cmd) {
  if (valid_mask_ == 0) return;
  recorded_ = true;
  vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, pool_.get(), 1);
}

double DeviceTimer::seconds() const {
  if (valid_mask_ == 0 || !recorded_) return -1.0;
  uint64_t ticks[2] = {0, 0};
  VK_CHECK(vkGetQueryPoolResults(device_, pool_.get(), 0, 2, sizeof(ticks), ticks, sizeof(uint64_t),
                                 VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT));
  const uint64_t elapsed = ((ticks[1] & valid_mask_) - (ticks[0] & valid_mask_)) & valid_mask_;
  return static_cast<double>(elapsed) * period_ns_ * 1e-9;
}

}  // namespace rg::vk

namespace rg::vk {

Unique<VkRenderPass> create_raster_render_pass(VkDevice device, VkFormat color,
                                               VkImageLayout color_final,
                                               VkPipelineStageFlags consumer_stage,
                                               VkAccessFlags consumer_access) {
  VkAttachmentDescription attachments[2]{};
  attachments[0].format = color;
  attachments[0].samples = VK_SAMPLE_COUNT_1_BIT;
  attachments[0].loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
  attachments[0].storeOp = VK_ATTACHMENT_STORE_OP_STORE;
  attachments[0].stencilLoadOp = VK_ATTACHMENT_LOAD_OP_DONT_CARE;
  attachments[0].stencilStoreOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
  attachments[0].initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;  // cleared anyway
  attachments[0].finalLayout = color_final;
  attachments[1] = attachments[0];
  attachments[1].format = VK_FORMAT_D32_SFLOAT;
  attachments[1].storeOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
  attachments[1].finalLayout = VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL;

  const VkAttachmentReference color_ref{0, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL};
  const VkAttachmentReference depth_ref{1, VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL};
  VkSubpassDescription subpass{};
  subpass.pipelineBindPoint = VK_PIPELINE_BIND_POINT_GRAPHICS;
  subpass.colorAttachmentCount = 1;
  subpass.pColorAttachments = &color_ref;
  subpass.pDepthStencilAttachment = &depth_ref;

  const VkPipelineStageFlags fragment_tests =
      VK_PIPELINE_STAGE_EARLY_FRAGMENT_TESTS_BIT | VK_PIPELINE_STAGE_LATE_FRAGMENT_TESTS_BIT;
  VkSubpassDependency deps[2]{};
  // Before: an earlier pass's depth writes (write after write) and the earlier
  // consumer's reads of the colour image (write after read: execution only) finish
  // before this pass clears and writes them.
  deps[0].srcSubpass = VK_SUBPASS_EXTERNAL;
  deps[0].dstSubpass = 0;
  deps[0].srcStageMask = fragment_tests | consumer_stage;
  deps[0].srcAccessMask = VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT;
  deps[0].dstStageMask = fragment_tests | VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
  deps[0].dstAccessMask = VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_READ_BIT |
                          VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT |
                          VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT;
  // After: the colour writes are visible to the consumer.
  deps[1].srcSubpass = 0;
  deps[1].dstSubpass = VK_SUBPASS_EXTERNAL;
  deps[1].srcStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
  deps[1].srcAccessMask = VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT;
  deps[1].dstStageMask = consumer_stage;
  deps[1].dstAccessMask = consumer_access;

  VkRenderPassCreateInfo info{};
  info.sType = VK_STRUCTURE_TYPE_RENDER_PASS_CREATE_INFO;
  info.attachmentCount = 2;
  info.pAttachments = attachments;
  info.subpassCount = 1;
  info.pSubpasses = &subpass;
  info.dependencyCount = 2;
  info.pDependencies = deps;
  VkRenderPass pass = VK_NULL_HANDLE;
  VK_CHECK(vkCreateRenderPass(device, &info, nullptr, &pass));
  return Unique<VkRenderPass>(device, pass, vkDestroyRenderPass);
}

Unique<VkPipeline> create_raster_pipeline(VkDevice device, VkShaderModule vert, VkShaderModule frag,
                                          VkPipelineLayout layout, VkRenderPass render_pass) {
  return create_raster_pipeline(device, vert, frag, layout, render_pass, RasterState{});
}

Unique<VkPipeline> create_raster_pipeline(VkDevice device, VkShaderModule vert, VkShaderModule frag,
                                          VkPipelineLayout layout, VkRenderPass render_pass,
                                          const RasterState& state) {
  VkPipelineShaderStageCreateInfo stages[2]{};
  stages[0].sType = VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO;
  stages[0].stage = VK_SHADER_STAGE_VERTEX_BIT;
  stages[0].module = vert;
  stages[0].pName = "main";
  stages[1] = stages[0];
  stages[1].stage = VK_SHADER_STAGE_FRAGMENT_BIT;
  stages[1].module = frag;

  const VkVertexInputBindingDescription binding{0, 4 * sizeof(float), VK_VERTEX_INPUT_RATE_VERTEX};
  const VkVertexInputAttributeDescription attribute{0, 0, VK_FORMAT_R32G32B32A32_SFLOAT, 0};
  VkPipelineVertexInputStateCreateInfo vertex_input{};
  vertex_input.sType = VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO;
  vertex_input.vertexBindingDescriptionCount = 1;
  vertex_input.pVertexBindingDescriptions = &binding;
  vertex_input.vertexAttributeDescriptionCount = 1;
  vertex_input.pVertexAttributeDescriptions = &attribute;

  VkPipelineInputAssemblyStateCreateInfo assembly{};
  assembly.sType = VK_STRUCTURE_TYPE_PIPELINE_INPUT_ASSEMBLY_STATE_CREATE_INFO;
  assembly.topology = VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST;

  VkPipelineViewportStateCreateInfo viewport{};
  viewport.sType = VK_STRUCTURE_TYPE_PIPELINE_VIEWPORT_STATE_CREATE_INFO;
  viewport.viewportCount = 1;
  viewport.scissorCount = 1;

  VkPipelineRasterizationStateCreateInfo raster{};
  raster.sType = VK_STRUCTURE_TYPE_PIPELINE_RASTERIZATION_STATE_CREATE_INFO;
  raster.polygonMode = state.polygon_mode;
  raster.cullMode = VK_CULL_MODE_NONE;
  raster.frontFace = VK_FRONT_FACE_COUNTER_CLOCKWISE;
  raster.lineWidth = 1.0f;

  VkPipelineMultisampleStateCreateInfo multisample{};
  multisample.sType = VK_STRUCTURE_TYPE_PIPELINE_MULTISAMPLE_STATE_CREATE_INFO;
  multisample.rasterizationSamples = VK_SAMPLE_COUNT_1_BIT;

  VkPipelineDepthStencilStateCreateInfo depth{};
  depth.sType = VK_STRUCTURE_TYPE_PIPELINE_DEPTH_STENCIL_STATE_CREATE_INFO;
  depth.depthTestEnable = state.depth_test ? VK_TRUE : VK_FALSE;
  depth.depthWriteEnable = state.depth_write ? VK_TRUE : VK_FALSE;
  depth.depthCompareOp = state.depth_compare;

  VkPipelineColorBlendAttachmentState blend_attachment{};
  blend_attachment.colorWriteMask = state.color_write_mask;
  VkPipelineColorBlendStateCreateInfo blend{};
  blend.sType = VK_STRUCTURE_TYPE_PIPELINE_COLOR_BLEND_STATE_CREATE_INFO;
  blend.attachmentCount = 1;
  blend.pAttachments = &blend_attachment;

  const VkDynamicState dynamic_states[] = {VK_DYNAMIC_STATE_VIEWPORT, VK_DYNAMIC_STATE_SCISSOR};
  VkPipelineDynamicStateCreateInfo dynamic{};
  dynamic.sType = VK_STRUCTURE_TYPE_PIPELINE_DYNAMIC_STATE_CREATE_INFO;
  dynamic.dynamicStateCount = 2;
  dynamic.pDynamicStates = dynamic_states;

  VkGraphicsPipelineCreateInfo info{};
  info.sType = VK_STRUCTURE_TYPE_GRAPHICS_PIPELINE_CREATE_INFO;
  info.stageCount = 2;
  info.pStages = stages;
  info.pVertexInputState = &vertex_input;
  info.pInputAssemblyState = &assembly;
  info.pViewportState = &viewport;
  info.pRasterizationState = &raster;
  info.pMultisampleState = &multisample;
  info.pDepthStencilState = &depth;
  info.pColorBlendState = &blend;
  info.pDynamicState = &dynamic;
  info.layout = layout;
  info.renderPass = render_pass;
  VkPipeline pipeline = VK_NULL_HANDLE;
  VK_CHECK(vkCreateGraphicsPipelines(device, VK_NULL_HANDLE, 1, &info, nullptr, &pipeline));
  return Unique<VkPipeline>(device, pipeline, vkDestroyPipeline);
}

}  // namespace rg::vk

namespace rg::vk {

Buffer upload_triangles(Context& ctx, const std::vector<RgTriangle>& tris) {
  if (tris.empty()) throw Error("internal error: a raster pass needs at least one triangle");
  const VkDeviceSize bytes = tris.size() * sizeof(RgTriangle);
  Buffer staging(ctx, bytes, VK_BUFFER_USAGE_TRANSFER_SRC_BIT, true);
  staging.upload(tris.data(), bytes);
  // Also a storage buffer: the direct-light shader reads the occluders' planes from it.
  Buffer vertices(ctx, bytes,
                  VK_BUFFER_USAGE_VERTEX_BUFFER_BIT | VK_BUFFER_USAGE_STORAGE_BUFFER_BIT |
                      VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                  false);
  ctx.submit_and_wait([&](VkCommandBuffer cmd) {
    const VkBufferCopy region{0, 0, bytes};
    vkCmdCopyBuffer(cmd, staging.handle(), vertices.handle(), 1, &region);
    // Later submissions read it as vertices; queue order alone does not make the copy
    // visible to vertex input.
    VkMemoryBarrier barrier{};
    barrier.sType = VK_STRUCTURE_TYPE_MEMORY_BARRIER;
    barrier.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
    barrier.dstAccessMask = VK_ACCESS_VERTEX_ATTRIBUTE_READ_BIT | VK_ACCESS_SHADER_READ_BIT;
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT,
                         VK_PIPELINE_STAGE_VERTEX_INPUT_BIT | VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
                         0, 1, &barrier, 0, nullptr, 0, nullptr);
  });
  return vertices;
}

}  // namespace rg::vk
