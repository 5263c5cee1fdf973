// Shader module, layouts, pipeline and descriptor set of rg::vk::ComputePipeline.
#include "vk/compute.h"

#include <cstring>
#include <utility>
#include <vector>

#include "host/base/embedded_files.h"
#include "host/base/error.h"

namespace rg::vk {
namespace {

constexpr uint32_t kSpirvMagic = 0x07230203;

// Embedded bytes carry no alignment guarantee, and vkCreateShaderModule reads
// uint32_t words, so they are copied into storage that is aligned for them.
std::vector<uint32_t> spirv_words(const std::string& path) {
  const EmbeddedFile& file = embedded_file(path);
  if (file.size == 0 || file.size % 4 != 0)
    throw Error("internal error: " + path + " is " + std::to_string(file.size) +
                " bytes, not a whole number of SPIR-V words");
  std::vector<uint32_t> words(file.size / 4);
  std::memcpy(words.data(), file.data, file.size);
  if (words[0] != kSpirvMagic) throw Error("internal error: " + path + " is not SPIR-V");
  return words;
}

}  // namespace

ComputePipeline::ComputePipeline(Context& ctx, std::string_view spirv_name,
                                 uint32_t num_storage_buffers, uint32_t push_constant_bytes)
    : ComputePipeline() {
  // Delegating to the empty constructor means a throw below still runs the destructor.
  device_ = ctx.device();
  num_buffers_ = num_storage_buffers;
  push_bytes_ = push_constant_bytes;
  name_ = std::string(spirv_name);
  const VkPhysicalDeviceLimits& limits = ctx.properties().limits;
  for (int i = 0; i < 3; ++i) max_groups_[i] = limits.maxComputeWorkGroupCount[i];
  if (push_bytes_ % 4 != 0 || push_bytes_ > limits.maxPushConstantsSize)
    throw Error("internal error: " + name_ + ": " + std::to_string(push_bytes_) +
                " bytes of push constants (must be a multiple of 4, at most " +
                std::to_string(limits.maxPushConstantsSize) + ")");

  const std::vector<uint32_t> words = spirv_words("spirv/" + name_ + ".spv");
  VkShaderModuleCreateInfo module_info{};
  module_info.sType = VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO;
  module_info.codeSize = words.size() * sizeof(uint32_t);
  module_info.pCode = words.data();
  VK_CHECK(vkCreateShaderModule(device_, &module_info, nullptr, &module_));

  std::vector<VkDescriptorSetLayoutBinding> bindings(num_buffers_);
  for (uint32_t i = 0; i < num_buffers_; ++i) {
    bindings[i].binding = i;
    bindings[i].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
    bindings[i].descriptorCount = 1;
    bindings[i].stageFlags = VK_SHADER_STAGE_COMPUTE_BIT;
  }
  VkDescriptorSetLayoutCreateInfo set_info{};
  set_info.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO;
  set_info.bindingCount = num_buffers_;
  set_info.pBindings = bindings.data();
  VK_CHECK(vkCreateDescriptorSetLayout(device_, &set_info, nullptr, &set_layout_));

  VkPushConstantRange range{};
  range.stageFlags = VK_SHADER_STAGE_COMPUTE_BIT;
  range.size = push_bytes_;
  VkPipelineLayoutCreateInfo layout_info{};
  layout_info.sType = VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO;
  layout_info.setLayoutCount = 1;
  layout_info.pSetLayouts = &set_layout_;
  layout_info.pushConstantRangeCount = push_bytes_ > 0 ? 1 : 0;
  layout_info.pPushConstantRanges = &range;
  VK_CHECK(vkCreatePipelineLayout(device_, &layout_info, nullptr, &layout_));

  VkComputePipelineCreateInfo pipeline_info{};
  pipeline_info.sType = VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO;
  pipeline_info.stage.sType = VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO;
  pipeline_info.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
  pipeline_info.stage.module = module_;
  pipeline_info.stage.pName = "main";
  pipeline_info.layout = layout_;
  VK_CHECK(
      vkCreateComputePipelines(device_, VK_NULL_HANDLE, 1, &pipeline_info, nullptr, &pipeline_));

  // A shader without buffers needs no set; a pool with no descriptors is not valid.
  if (num_buffers_ == 0) return;
  VkDescriptorPoolSize pool_size{VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, num_buffers_};
  VkDescriptorPoolCreateInfo pool_info{};
  pool_info.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO;
  pool_info.maxSets = 1;
  pool_info.poolSizeCount = 1;
  pool_info.pPoolSizes = &pool_size;
  VK_CHECK(vkCreateDescriptorPool(device_, &pool_info, nullptr, &pool_));

  VkDescriptorSetAllocateInfo alloc{};
  alloc.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO;
  alloc.descriptorPool = pool_;
  alloc.descriptorSetCount = 1;
  alloc.pSetLayouts = &set_layout_;
  VK_CHECK(vkAllocateDescriptorSets(device_, &alloc, &set_));
}

ComputePipeline::~ComputePipeline() {
  release();
}

ComputePipeline::ComputePipeline(ComputePipeline&& other) noexcept
    : device_(std::exchange(other.device_, VK_NULL_HANDLE)),
      module_(std::exchange(other.module_, VK_NULL_HANDLE)),
      set_layout_(std::exchange(other.set_layout_, VK_NULL_HANDLE)),
      layout_(std::exchange(other.layout_, VK_NULL_HANDLE)),
      pipeline_(std::exchange(other.pipeline_, VK_NULL_HANDLE)),
      pool_(std::exchange(other.pool_, VK_NULL_HANDLE)),
      set_(std::exchange(other.set_, VK_NULL_HANDLE)),
      num_buffers_(std::exchange(other.num_buffers_, 0)),
      push_bytes_(std::exchange(other.push_bytes_, 0)),
      max_groups_(std::exchange(other.max_groups_, {})),
      name_(std::move(other.name_)) {}

ComputePipeline& ComputePipeline::operator=(ComputePipeline&& other) noexcept {
  if (this != &other) {
    release();
    device_ = std::exchange(other.device_, VK_NULL_HANDLE);
    module_ = std::exchange(other.module_, VK_NULL_HANDLE);
    set_layout_ = std::exchange(other.set_layout_, VK_NULL_HANDLE);
    layout_ = std::exchange(other.layout_, VK_NULL_HANDLE);
    pipeline_ = std::exchange(other.pipeline_, VK_NULL_HANDLE);
    pool_ = std::exchange(other.pool_, VK_NULL_HANDLE);
    set_ = std::exchange(other.set_, VK_NULL_HANDLE);
    num_buffers_ = std::exchange(other.num_buffers_, 0);
    push_bytes_ = std::exchange(other.push_bytes_, 0);
    max_groups_ = std::exchange(other.max_groups_, {});
    name_ = std::move(other.name_);
  }
  return *this;
}

void ComputePipeline::release() noexcept {
  if (device_ == VK_NULL_HANDLE) return;
  if (pool_ != VK_NULL_HANDLE) vkDestroyDescriptorPool(device_, pool_, nullptr);
  if (pipeline_ != VK_NULL_HANDLE) vkDestroyPipeline(device_, pipeline_, nullptr);
  if (layout_ != VK_NULL_HANDLE) vkDestroyPipelineLayout(device_, layout_, nullptr);
  if (set_layout_ != VK_NULL_HANDLE) vkDestroyDescriptorSetLayout(device_, set_layout_, nullptr);
  if (module_ != VK_NULL_HANDLE) vkDestroyShaderModule(device_, module_, nullptr);
  device_ = VK_NULL_HANDLE;
  module_ = VK_NULL_HANDLE;
  set_layout_ = VK_NULL_HANDLE;
  layout_ = VK_NULL_HANDLE;
  pipeline_ = VK_NULL_HANDLE;
  pool_ = VK_NULL_HANDLE;
  set_ = VK_NULL_HANDLE;
}

void ComputePipeline::bind_buffers(std::initializer_list<const Buffer*> buffers) {
  if (buffers.size() != num_buffers_)
    throw Error("internal error: " + name_ + " takes " + std::to_string(num_buffers_) +
                " storage buffers, given " + std::to_string(buffers.size()));
  std::vector<VkDescriptorBufferInfo> infos;
  std::vector<VkWriteDescriptorSet> writes;
  infos.reserve(buffers.size());  // writes point into infos: it must not reallocate
  uint32_t binding = 0;
  for (const Buffer* b : buffers) {
    if (b == nullptr || b->handle() == VK_NULL_HANDLE)
      throw Error("internal error: " + name_ + ": binding " + std::to_string(binding) +
                  " given no buffer");
    infos.push_back({b->handle(), 0, VK_WHOLE_SIZE});
    VkWriteDescriptorSet w{};
    w.sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET;
    w.dstSet = set_;
    w.dstBinding = binding++;
    w.descriptorCount = 1;
    w.descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
    w.pBufferInfo = &infos.back();
    writes.push_back(w);
  }
  if (!writes.empty())
    vkUpdateDescriptorSets(device_, static_cast<uint32_t>(writes.size()), writes.data(), 0,
                           nullptr);
}

void ComputePipeline::dispatch(VkCommandBuffer cmd, uint32_t gx, uint32_t gy, uint32_t gz,
                               const void* push, uint32_t push_bytes) const {
  if (push_bytes != push_bytes_ || (push_bytes > 0 && push == nullptr))
    throw Error("internal error: " + name_ + " takes " + std::to_string(push_bytes_) +
                " bytes of push constants, given " + std::to_string(push_bytes));
  const uint32_t groups[3] = {gx, gy, gz};
  for (int i = 0; i < 3; ++i)
    if (groups[i] > max_groups_[i])
      throw Error("internal error: " + name_ + ": dispatch of " + std::to_string(groups[i]) +
                  " workgroups in dimension " + std::to_string(i) + " exceeds the device limit " +
                  std::to_string(max_groups_[i]));

  vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline_);
  if (set_ != VK_NULL_HANDLE)
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, layout_, 0, 1, &set_, 0, nullptr);
  if (push_bytes_ > 0)
    vkCmdPushConstants(cmd, layout_, VK_SHADER_STAGE_COMPUTE_BIT, 0, push_bytes_, push);
  vkCmdDispatch(cmd, gx, gy, gz);
}

}  // namespace rg::vk
