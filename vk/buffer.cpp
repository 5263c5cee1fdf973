// Creation, mapping, host copies and device uploads of rg::vk::Buffer.
#include "vk/buffer.h"

#include <cstring>
#include <string>
#include <utility>

#include "host/base/error.h"
#include "vk/barriers.h"

namespace rg::vk {

Buffer::Buffer(Context& ctx, VkDeviceSize size, VkBufferUsageFlags usage, bool host_visible) {
  if (size == 0) throw Error("internal error: a Vulkan buffer cannot be empty");
  const VkDevice device = ctx.device();
  size_ = size;

  VkBufferCreateInfo info{};
  info.sType = VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO;
  info.size = size;
  info.usage = usage;
  info.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
  VkBuffer buffer = VK_NULL_HANDLE;
  VK_CHECK(vkCreateBuffer(device, &info, nullptr, &buffer));
  buffer_ = Unique<VkBuffer>(device, buffer, vkDestroyBuffer);

  VkMemoryRequirements req{};
  vkGetBufferMemoryRequirements(device, buffer, &req);
  memory_ = ctx.allocate_memory(
      req, host_visible ? VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT
                        : VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
  VK_CHECK(vkBindBufferMemory(device, buffer, memory_.get(), 0));
  if (host_visible) VK_CHECK(vkMapMemory(device, memory_.get(), 0, VK_WHOLE_SIZE, 0, &mapped_));
}

Buffer::Buffer(Buffer&& other) noexcept
    : memory_(std::move(other.memory_)),
      buffer_(std::move(other.buffer_)),
      size_(std::exchange(other.size_, 0)),
      mapped_(std::exchange(other.mapped_, nullptr)) {}

Buffer& Buffer::operator=(Buffer&& other) noexcept {
  if (this != &other) {
    buffer_ = std::move(other.buffer_);  // the old buffer goes before its memory
    memory_ = std::move(other.memory_);
    size_ = std::exchange(other.size_, 0);
    mapped_ = std::exchange(other.mapped_, nullptr);
  }
  return *this;
}

void Buffer::check_range(VkDeviceSize bytes, VkDeviceSize offset) const {
  if (mapped_ == nullptr)
    throw Error("internal error: host copy to or from a Vulkan buffer that is not host-visible");
  if (offset > size_ || bytes > size_ - offset)
    throw Error("internal error: host copy of " + std::to_string(bytes) + " bytes at offset " +
                std::to_string(offset) + " overruns a Vulkan buffer of " + std::to_string(size_) +
                " bytes");
}

void Buffer::upload(const void* src, VkDeviceSize bytes, VkDeviceSize offset) {
  check_range(bytes, offset);
  if (bytes > 0) std::memcpy(static_cast<char*>(mapped_) + offset, src, bytes);
}

void Buffer::download(void* dst, VkDeviceSize bytes, VkDeviceSize offset) const {
  check_range(bytes, offset);
  if (bytes > 0) std::memcpy(dst, static_cast<const char*>(mapped_) + offset, bytes);
}

Buffer upload_to_device(Context& ctx, const void* data, VkDeviceSize bytes,
                        VkBufferUsageFlags usage, VkPipelineStageFlags dst_stages,
                        VkAccessFlags dst_access) {
  Buffer staging(ctx, bytes, VK_BUFFER_USAGE_TRANSFER_SRC_BIT, true);
  staging.upload(data, bytes);
  Buffer out(ctx, bytes, usage | VK_BUFFER_USAGE_TRANSFER_DST_BIT, false);
  ctx.submit_and_wait([&](VkCommandBuffer cmd) {
    const VkBufferCopy region{0, 0, bytes};
    vkCmdCopyBuffer(cmd, staging.handle(), out.handle(), 1, &region);
    memory_barrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT, dst_stages,
                   dst_access);
  });
  return out;
}

}  // namespace rg::vk
