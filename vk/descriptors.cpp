// Set layouts, pools and descriptor writes of vk/descriptors.h.
#include "vk/descriptors.h"

#include <map>
#include <string>

#include "host/base/error.h"

namespace rg::vk {

SetLayout::SetLayout(VkDevice device, std::vector<VkDescriptorType> types,
                     VkShaderStageFlags stages)
    : types_(std::move(types)) {
  std::vector<VkDescriptorSetLayoutBinding> bindings(types_.size());
  for (uint32_t i = 0; i < types_.size(); ++i) {
    bindings[i].binding = i;
    bindings[i].descriptorType = types_[i];
    bindings[i].descriptorCount = 1;
    bindings[i].stageFlags = stages;
  }
  VkDescriptorSetLayoutCreateInfo info{};
  info.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO;
  info.bindingCount = static_cast<uint32_t>(bindings.size());
  info.pBindings = bindings.data();
  VkDescriptorSetLayout layout = VK_NULL_HANDLE;
  VK_CHECK(vkCreateDescriptorSetLayout(device, &info, nullptr, &layout));
  layout_ = Unique<VkDescriptorSetLayout>(device, layout, vkDestroyDescriptorSetLayout);
}

Unique<VkPipelineLayout> create_pipeline_layout(VkDevice device, VkDescriptorSetLayout set,
                                                VkShaderStageFlags push_stages,
                                                uint32_t push_bytes) {
  const VkPushConstantRange range{push_stages, 0, push_bytes};
  VkPipelineLayoutCreateInfo info{};
  info.sType = VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO;
  info.setLayoutCount = set != VK_NULL_HANDLE ? 1 : 0;
  info.pSetLayouts = &set;
  info.pushConstantRangeCount = push_bytes > 0 ? 1 : 0;
  info.pPushConstantRanges = &range;
  VkPipelineLayout layout = VK_NULL_HANDLE;
  VK_CHECK(vkCreatePipelineLayout(device, &info, nullptr, &layout));
  return Unique<VkPipelineLayout>(device, layout, vkDestroyPipelineLayout);
}

DescriptorPool::DescriptorPool(VkDevice device,
                               std::initializer_list<std::pair<const SetLayout*, uint32_t>> sets)
    : device_(device) {
  std::map<VkDescriptorType, uint32_t> per_type;
  uint32_t max_sets = 0;
  for (const auto& [layout, count] : sets) {
    max_sets += count;
    for (VkDescriptorType t : layout->types()) per_type[t] += count;
  }
  std::vector<VkDescriptorPoolSize> sizes;
  for (const auto& [type, n] : per_type)
    if (n > 0) sizes.push_back({type, n});
  if (max_sets == 0 || sizes.empty())
    throw Error("internal error: a descriptor pool for no descriptors");
  VkDescriptorPoolCreateInfo info{};
  info.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO;
  info.maxSets = max_sets;
  info.poolSizeCount = static_cast<uint32_t>(sizes.size());
  info.pPoolSizes = sizes.data();
  VkDescriptorPool pool = VK_NULL_HANDLE;
  VK_CHECK(vkCreateDescriptorPool(device, &info, nullptr, &pool));
  pool_ = Unique<VkDescriptorPool>(device, pool, vkDestroyDescriptorPool);
}

VkDescriptorSet DescriptorPool::allocate(const SetLayout& layout) {
  const VkDescriptorSetLayout handle = layout.get();
  VkDescriptorSetAllocateInfo alloc{};
  alloc.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO;
  alloc.descriptorPool = pool_.get();
  alloc.descriptorSetCount = 1;
  alloc.pSetLayouts = &handle;
  VkDescriptorSet set = VK_NULL_HANDLE;
  VK_CHECK(vkAllocateDescriptorSets(device_, &alloc, &set));
  return set;
}

namespace {
VkWriteDescriptorSet write_of(VkDescriptorSet set, uint32_t binding, VkDescriptorType type) {
  VkWriteDescriptorSet w{};
  w.sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET;
  w.dstSet = set;
  w.dstBinding = binding;
  w.descriptorCount = 1;
  w.descriptorType = type;
  return w;
}
}  // namespace

DescriptorWrites& DescriptorWrites::buffer(VkDescriptorSet set, uint32_t binding, VkBuffer buffer) {
  if (buffer == VK_NULL_HANDLE)
    throw Error("internal error: descriptor binding " + std::to_string(binding) +
                " given no buffer");
  buffers_.push_back({buffer, 0, VK_WHOLE_SIZE});
  writes_.push_back(write_of(set, binding, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER));
  writes_.back().pBufferInfo = &buffers_.back();
  return *this;
}

DescriptorWrites& DescriptorWrites::storage_image(VkDescriptorSet set, uint32_t binding,
                                                  VkImageView view) {
  images_.push_back({VK_NULL_HANDLE, view, VK_IMAGE_LAYOUT_GENERAL});
  writes_.push_back(write_of(set, binding, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE));
  writes_.back().pImageInfo = &images_.back();
  return *this;
}

DescriptorWrites& DescriptorWrites::sampled_image(VkDescriptorSet set, uint32_t binding,
                                                  VkSampler sampler, VkImageView view) {
  images_.push_back({sampler, view, VK_IMAGE_LAYOUT_GENERAL});
  writes_.push_back(write_of(set, binding, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER));
  writes_.back().pImageInfo = &images_.back();
  return *this;
}

void DescriptorWrites::update(VkDevice device) {
  if (!writes_.empty())
    vkUpdateDescriptorSets(device, static_cast<uint32_t>(writes_.size()), writes_.data(), 0,
                           nullptr);
  writes_.clear();
  buffers_.clear();
  images_.clear();
}

}  // namespace rg::vk
