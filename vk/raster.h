// What every raster pass is built from: one render pass shape, one pipeline shape with
// the fragment tests and colour writes a pass chooses, framebuffers over one colour and
// one depth view, and the begin and viewport commands.
#pragma once

#include <vulkan/vulkan.h>

#include <cstdint>

#include "vk/unique.h"

namespace rg::vk {

// The render pass every raster pass uses: one colour attachment (cleared, stored, left
// in `color_final` for its consumer at `consumer_stage` / `consumer_access`) and a
// D32_SFLOAT depth attachment (cleared, discarded). Its dependencies also order it after
// an earlier use of the same attachments in the same command buffer, so one depth
// image and one colour image can be reused pass after pass.
Unique<VkRenderPass> create_raster_render_pass(VkDevice device, VkFormat color,
                                               VkImageLayout color_final,
                                               VkPipelineStageFlags consumer_stage,
                                               VkAccessFlags consumer_access);

// The pipeline every raster pass uses: vertex buffer 0 of vec4 positions (stride 16,
// which is RgTriangle's layout, so a triangle array is the vertex buffer as it is),
// triangle lists, no culling (both faces are seen), dynamic viewport and scissor, and
// the fragment tests and colour writes of `state`. The defaults: depth test GREATER
// with writes (reversed z: 1 at the near plane, 0 at infinity), all colour channels,
// filled polygons. The final gather's fragment-list and counting passes turn the depth
// test and colour writes off; its depth peeling keeps the farthest fragment with
// GREATER_OR_EQUAL (the last of equal depths in primitive order wins).
struct RasterState {
  bool depth_test = true;
  bool depth_write = true;
  VkCompareOp depth_compare = VK_COMPARE_OP_GREATER;
  VkColorComponentFlags color_write_mask = VK_COLOR_COMPONENT_R_BIT | VK_COLOR_COMPONENT_G_BIT |
                                           VK_COLOR_COMPONENT_B_BIT | VK_COLOR_COMPONENT_A_BIT;
  VkPolygonMode polygon_mode = VK_POLYGON_MODE_FILL;  // LINE needs fillModeNonSolid
};
Unique<VkPipeline> create_raster_pipeline(VkDevice device, VkShaderModule vert, VkShaderModule frag,
                                          VkPipelineLayout layout, VkRenderPass render_pass,
                                          const RasterState& state = {});

// A framebuffer of the raster render pass: one colour and one depth view.
Unique<VkFramebuffer> create_framebuffer(VkDevice device, VkRenderPass render_pass,
                                         VkImageView color, VkImageView depth, uint32_t width,
                                         uint32_t height);

// Begins `render_pass` over the whole framebuffer, clearing the colour attachment to
// `color_clear` and depth to `depth_clear`.
void begin_render_pass(VkCommandBuffer cmd, VkRenderPass render_pass, VkFramebuffer framebuffer,
                       uint32_t width, uint32_t height, VkClearValue color_clear,
                       float depth_clear);

// A width x height viewport whose top row lands on `first_row` of the framebuffer, with
// a scissor of `rows` rows from there (0: `height`).
void set_viewport(VkCommandBuffer cmd, uint32_t width, uint32_t height, uint32_t first_row = 0,
                  uint32_t rows = 0);

}  // namespace rg::vk
