// The Vulkan objects the raster passes (G-buffer, shadow maps) are built from, each
// released by its destructor: Unique<T> for any handle destroyed by a
// vkDestroyX(device, handle) call, Image for a 2D (array) image with its memory and
// views, the render pass and pipeline shape both passes share, shader modules from the
// embedded SPIR-V, and a timestamp pair that measures a command buffer's device time.
#pragma once

#include <vulkan/vulkan.h>

#include <cstdint>
#include <string_view>
#include <utility>
#include <vector>

#include "cl/shared_types.h"
#include "vk/buffer.h"
#include "vk/context.h"

namespace rg::vk {

// Owns one handle of a type whose destroy function has the vkDestroyX signature.
template <typename T>
class Unique {
 public:
  using Destroy = void(VKAPI_PTR*)(VkDevice, T, const VkAllocationCallbacks*);
  Unique() = default;
  Unique(VkDevice device, T handle, Destroy destroy)
      : device_(device), handle_(handle), destroy_(destroy) {}
  ~Unique() { reset(); }
  Unique(Unique&& o) noexcept
      : device_(std::exchange(o.device_, VK_NULL_HANDLE)),
        handle_(std::exchange(o.handle_, VK_NULL_HANDLE)),
        destroy_(std::exchange(o.destroy_, nullptr)) {}
  Unique& operator=(Unique&& o) noexcept {
    if (this != &o) {
      reset();
      device_ = std::exchange(o.device_, VK_NULL_HANDLE);
      handle_ = std::exchange(o.handle_, VK_NULL_HANDLE);
      destroy_ = std::exchange(o.destroy_, nullptr);
    }
    return *this;
  }
  Unique(const Unique&) = delete;
  Unique& operator=(const Unique&) = delete;

  T get() const { return handle_; }
  void reset() noexcept {
    if (handle_ != VK_NULL_HANDLE) destroy_(device_, handle_, nullptr);
    handle_ = VK_NULL_HANDLE;
  }

 private:
  VkDevice device_ = VK_NULL_HANDLE;
  T handle_ = VK_NULL_HANDLE;
  Destroy destroy_ = nullptr;
};

// A device-local 2D image of `layers` layers (optimal tiling, one mip level, one
// sample) with one 2D view per layer, for framebuffers, and one 2D-array view of all
// layers, for shaders.
class Image {
 public:
  Image() = default;  // empty; only to be assigned to
  Image(Context& ctx, VkFormat format, uint32_t width, uint32_t height, uint32_t layers,
        VkImageUsageFlags usage, VkImageAspectFlags aspect);

  VkImage handle() const { return image_.get(); }
  VkImageView layer_view(uint32_t layer) const { return layer_views_[layer].get(); }
  VkImageView array_view() const { return array_view_.get(); }
  uint32_t width() const { return width_; }
  uint32_t height() const { return height_; }
  uint32_t layers() const { return layers_; }

 private:
  // Members are destroyed last to first: the views, then the image, then its memory.
  Unique<VkDeviceMemory> memory_;
  Unique<VkImage> image_;
  Unique<VkImageView> array_view_;
  std::vector<Unique<VkImageView>> layer_views_;
  uint32_t width_ = 0, height_ = 0, layers_ = 0;
};

// The render pass both raster passes use: one colour attachment (cleared, stored, left
// in `color_final` for its consumer at `consumer_stage` / `consumer_access`) and a
// D32_SFLOAT depth attachment (cleared, discarded). Its dependencies also order it after
// an earlier use of the same attachments in the same command buffer, so one depth
// image and one colour image can be reused pass after pass.
Unique<VkRenderPass> create_raster_render_pass(VkDevice device, VkFormat color,
                                               VkImageLayout color_final,
                                               VkPipelineStageFlags consumer_stage,
                                               VkAccessFlags consumer_access);

// The pipeline both raster passes use: vertex buffer 0 of vec4 positions (stride 16,
// which is RgTriangle's layout, so a triangle array is the vertex buffer as it is),
// triangle lists, no culling (both faces are seen), depth test GREATER with writes
// (reversed z: 1 at the near plane, 0 at infinity), dynamic viewport and scissor.
Unique<VkPipeline> create_raster_pipeline(VkDevice device, VkShaderModule vert, VkShaderModule frag,
                                          VkPipelineLayout layout, VkRenderPass render_pass);

// The same pipeline with other fragment tests and colour writes: the final gather's
// fragment-list and counting passes turn the depth test and colour writes off, its
// depth peeling keeps the farthest fragment with GREATER_OR_EQUAL (the last of equal
// depths in primitive order wins). The defaults are the pipeline above.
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
                                          const RasterState& state);

// The triangles as a device-local vertex buffer for create_raster_pipeline (three vec4
// vertices each), uploaded through a staging buffer: on a discrete GPU every pass
// reads it, so it must not live in host memory.
Buffer upload_triangles(Context& ctx, const std::vector<RgTriangle>& tris);

// spirv_name: the shader's file name, e.g. "gbuffer.vert" for "spirv/gbuffer.vert.spv".
Unique<VkShaderModule> load_shader(Context& ctx, std::string_view spirv_name);

// Two timestamps around the commands recorded between begin() and end(); seconds()
// reads them once the command buffer has finished. On a queue without timestamps
// seconds() returns -1.
class DeviceTimer {
 public:
  explicit DeviceTimer(Context& ctx);
  void begin(VkCommandBuffer cmd);  // outside a render pass
  void end(VkCommandBuffer cmd);
  // Waits for the timestamps: only after the command buffer was submitted. -1 if
  // nothing was recorded yet.
  double seconds() const;

 private:
  VkDevice device_ = VK_NULL_HANDLE;
  Unique<VkQueryPool> pool_;
  uint64_t valid_mask_ = 0;  // 0: no timestamps on this queue
  double period_ns_ = 0.0;
  bool recorded_ = false;  // a seconds() wait on never-written queries would not end
};

}  // namespace rg::vk
