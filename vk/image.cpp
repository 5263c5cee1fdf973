// Image creation and its views.
#include "vk/image.h"

#include <string>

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
  memory_ = ctx.allocate_memory(req, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
  VK_CHECK(vkBindImageMemory(device, image, memory_.get(), 0));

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

Unique<VkSampler> create_nearest_sampler(VkDevice device) {
  VkSamplerCreateInfo info{};
  info.sType = VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO;
  info.magFilter = VK_FILTER_NEAREST;
  info.minFilter = VK_FILTER_NEAREST;
  info.mipmapMode = VK_SAMPLER_MIPMAP_MODE_NEAREST;
  info.addressModeU = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
  info.addressModeV = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
  info.addressModeW = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
  VkSampler sampler = VK_NULL_HANDLE;
  VK_CHECK(vkCreateSampler(device, &info, nullptr, &sampler));
  return Unique<VkSampler>(device, sampler, vkDestroySampler);
}

}  // namespace rg::vk
