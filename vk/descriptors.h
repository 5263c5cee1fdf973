// Descriptor plumbing every pass shares: a set layout that remembers its binding types
// (binding i has type i), a pool sized from the layouts it serves, and a batch of
// descriptor writes (one line a binding) applied in one vkUpdateDescriptorSets.
#pragma once

#include <vulkan/vulkan.h>

#include <cstdint>
#include <deque>
#include <initializer_list>
#include <utility>
#include <vector>

#include "vk/unique.h"

namespace rg::vk {

class SetLayout {
 public:
  SetLayout() = default;
  SetLayout(VkDevice device, std::vector<VkDescriptorType> types, VkShaderStageFlags stages);
  VkDescriptorSetLayout get() const { return layout_.get(); }
  const std::vector<VkDescriptorType>& types() const { return types_; }

 private:
  Unique<VkDescriptorSetLayout> layout_;
  std::vector<VkDescriptorType> types_;
};

// A pipeline layout of one set (or none: `set` null) and one push-constant range at
// offset 0 (none when push_bytes is 0).
Unique<VkPipelineLayout> create_pipeline_layout(VkDevice device, VkDescriptorSetLayout set,
                                                VkShaderStageFlags push_stages,
                                                uint32_t push_bytes);

class DescriptorPool {
 public:
  DescriptorPool() = default;
  // Room for `count` sets of each layout.
  DescriptorPool(VkDevice device,
                 std::initializer_list<std::pair<const SetLayout*, uint32_t>> sets);
  // Freed with the pool.
  VkDescriptorSet allocate(const SetLayout& layout);

 private:
  VkDevice device_ = VK_NULL_HANDLE;
  Unique<VkDescriptorPool> pool_;
};

class DescriptorWrites {
 public:
  // A whole storage buffer.
  DescriptorWrites& buffer(VkDescriptorSet set, uint32_t binding, VkBuffer buffer);
  // A storage image in GENERAL layout.
  DescriptorWrites& storage_image(VkDescriptorSet set, uint32_t binding, VkImageView view);
  // A combined image sampler over an image in GENERAL layout.
  DescriptorWrites& sampled_image(VkDescriptorSet set, uint32_t binding, VkSampler sampler,
                                  VkImageView view);
  void update(VkDevice device);

 private:
  // Deques: the writes point at these, so they must not move as they grow.
  std::deque<VkDescriptorBufferInfo> buffers_;
  std::deque<VkDescriptorImageInfo> images_;
  std::vector<VkWriteDescriptorSet> writes_;
};

}  // namespace rg::vk
