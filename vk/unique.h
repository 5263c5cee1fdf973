// The one ownership idiom of the Vulkan layer: Unique<T> owns one handle of a type whose
// destroy function has the vkDestroyX(device, handle, allocator) signature, and
// destroys it with its owner. Every object of the layer is built from these (the
// Context, which owns the device itself, is the one exception).
#pragma once

#include <vulkan/vulkan.h>

#include <utility>

namespace rg::vk {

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

}  // namespace rg::vk
