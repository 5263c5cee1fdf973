// A VkBuffer with its own VkDeviceMemory. Host-visible buffers stay mapped for their
// whole life, which is how data moves between host and device (lavapipe and
// integrated GPUs have no separate device memory, so there is no staging copy); data
// every pass reads goes to device-local memory once, through upload_to_device().
#pragma once

#include <vulkan/vulkan.h>

#include <span>
#include <vector>

#include "vk/context.h"
#include "vk/unique.h"

namespace rg::vk {

class Buffer {
 public:
  Buffer() = default;  // empty; only to be assigned to
  // host_visible: HOST_VISIBLE | HOST_COHERENT memory, mapped persistently;
  // else DEVICE_LOCAL.
  Buffer(Context& ctx, VkDeviceSize size, VkBufferUsageFlags usage, bool host_visible);
  Buffer(Buffer&& other) noexcept;
  Buffer& operator=(Buffer&& other) noexcept;

  VkBuffer handle() const { return buffer_.get(); }
  VkDeviceSize size() const { return size_; }
  bool host_visible() const { return mapped_ != nullptr; }
  void* mapped() const { return mapped_; }  // nullptr unless host-visible

  // memcpy to or from the mapping; throw unless host-visible and in range. Callers
  // synchronise with the device (Context::submit_and_wait does).
  void upload(const void* src, VkDeviceSize bytes, VkDeviceSize offset = 0);
  void download(void* dst, VkDeviceSize bytes, VkDeviceSize offset = 0) const;

  template <typename T>
  void upload(std::span<const T> src, VkDeviceSize offset = 0) {
    upload(src.data(), src.size_bytes(), offset);
  }
  // The whole buffer as `size() / sizeof(T)` elements.
  template <typename T>
  std::vector<T> download() const {
    std::vector<T> out(static_cast<std::size_t>(size_ / sizeof(T)));
    download(out.data(), out.size() * sizeof(T));
    return out;
  }

 private:
  void check_range(VkDeviceSize bytes, VkDeviceSize offset) const;

  // Destroyed last to first: the buffer, then its memory (which unmaps it).
  Unique<VkDeviceMemory> memory_;
  Unique<VkBuffer> buffer_;
  VkDeviceSize size_ = 0;
  void* mapped_ = nullptr;
};

// A DEVICE_LOCAL buffer (`usage` plus TRANSFER_DST) holding `bytes` of `data`, copied
// through a staging buffer in one submission whose barrier makes the copy visible to
// `dst_stages` / `dst_access` of every later submission (queue order alone does not).
// On a discrete GPU what every pass reads must not live in host memory.
Buffer upload_to_device(Context& ctx, const void* data, VkDeviceSize bytes,
                        VkBufferUsageFlags usage, VkPipelineStageFlags dst_stages,
                        VkAccessFlags dst_access);

}  // namespace rg::vk
