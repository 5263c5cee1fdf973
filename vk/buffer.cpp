// Creation, mapping and host copies of rg::vk::Buffer.
#include "vk/buffer.h"

#include <cstring>
#include <string>
#include <utility>

#include "host/base/error.h"

namespace rg::vk {

Buffer::Buffer(Context& ctx, VkDeviceSize size, VkBufferUsageFlags usage, bool host_visible)
    : Buffer() {
  // Delegating to the empty constructor means a throw below still runs ~Buffer().
  if (size == 0) throw Error("internal error: a Vulkan buffer cannot be empty");
  device_ = ctx.device();
  size_ = size;

  VkBufferCreateInfo info{};
  info.sType = VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO;
  info.size = size;
  info.usage = usage;
  info.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
  VK_CHECK(vkCreateBuffer(device_, &info, nullptr, &buffer_));

  VkMemoryRequirements req{};
  vkGetBufferMemoryRequirements(device_, buffer_, &req);
  const VkMemoryPropertyFlags flags =
      host_visible ? VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT
                   : VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT;
  VkMemoryAllocateInfo alloc{};
  alloc.sType = VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO;
  alloc.allocationSize = req.size;
  alloc.memoryTypeIndex = ctx.find_memory_type(req.memoryTypeBits, flags);
  VK_CHECK(vkAllocateMemory(device_, &alloc, nullptr, &memory_));
  VK_CHECK(vkBindBufferMemory(device_, buffer_, memory_, 0));
  if (host_visible) VK_CHECK(vkMapMemory(device_, memory_, 0, VK_WHOLE_SIZE, 0, &mapped_));
}

Buffer::~Buffer() {
  release();
}

Buffer::Buffer(Buffer&& other) noexcept
    : device_(std::exchange(other.device_, VK_NULL_HANDLE)),
      buffer_(std::exchange(other.buffer_, VK_NULL_HANDLE)),
      memory_(std::exchange(other.memory_, VK_NULL_HANDLE)),
      size_(std::exchange(other.size_, 0)),
      mapped_(std::exchange(other.mapped_, nullptr)) {}

Buffer& Buffer::operator=(Buffer&& other) noexcept {
  if (this != &other) {
    release();
    device_ = std::exchange(other.device_, VK_NULL_HANDLE);
    buffer_ = std::exchange(other.buffer_, VK_NULL_HANDLE);
    memory_ = std::exchange(other.memory_, VK_NULL_HANDLE);
    size_ = std::exchange(other.size_, 0);
    mapped_ = std::exchange(other.mapped_, nullptr);
  }
  return *this;
}

void Buffer::release() noexcept {
  if (device_ == VK_NULL_HANDLE) return;
  if (buffer_ != VK_NULL_HANDLE) vkDestroyBuffer(device_, buffer_, nullptr);
  // Freeing the memory also unmaps it.
  if (memory_ != VK_NULL_HANDLE) vkFreeMemory(device_, memory_, nullptr);
  device_ = VK_NULL_HANDLE;
  buffer_ = VK_NULL_HANDLE;
  memory_ = VK_NULL_HANDLE;
  size_ = 0;
  mapped_ = nullptr;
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

}  // namespace rg::vk
