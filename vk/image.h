// A device-local 2D image of one or more layers with its memory and views, released by
// its destructor, and the sampler the passes read images through.
#pragma once

#include <vulkan/vulkan.h>

#include <cstdint>
#include <vector>

#include "vk/context.h"
#include "vk/unique.h"

namespace rg::vk {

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

// A sampler that fetches the texel a coordinate falls in (nearest, no mips, clamped).
Unique<VkSampler> create_nearest_sampler(VkDevice device);

}  // namespace rg::vk
