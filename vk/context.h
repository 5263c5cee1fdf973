// The headless Vulkan instance and device every Vulkan pass shares: device choice
// (a real GPU where there is one, lavapipe otherwise), optional validation that
// records its messages so tests can assert none were emitted, and a one-shot
// submit helper.
#pragma once

#include <vulkan/vulkan.h>

#include <cstddef>
#include <cstdint>
#include <functional>
#include <mutex>
#include <string>
#include <vector>

#include "vk/unique.h"

namespace rg::vk {

struct VkOptions {
  // "" = the best device (discrete > integrated > virtual > CPU); else an index ("0")
  // or a case-insensitive substring of the device name.
  std::string device;
  // Also turned on by RASTERGI_VALIDATION=1 and in RASTERGI_DEBUG builds.
  bool validation = false;
};

class Context {
 public:
  explicit Context(const VkOptions& options);
  ~Context();
  // Not movable: the validation messenger holds a pointer to this object.
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;

  VkInstance instance() const { return instance_; }
  VkPhysicalDevice physical_device() const { return physical_device_; }
  VkDevice device() const { return device_; }
  VkQueue queue() const { return queue_; }
  uint32_t queue_family() const { return queue_family_; }
  std::string device_name() const { return properties_.deviceName; }
  const VkPhysicalDeviceProperties& properties() const { return properties_; }
  // The optional features that were supported, and therefore enabled.
  const VkPhysicalDeviceFeatures& enabled_features() const { return enabled_features_; }

  // A memory type index allowed by `type_bits` with all of `flags`; throws if none.
  uint32_t find_memory_type(uint32_t type_bits, VkMemoryPropertyFlags flags) const;
  // Memory for one buffer or image with requirements `req`, of a type with `flags`.
  Unique<VkDeviceMemory> allocate_memory(const VkMemoryRequirements& req,
                                         VkMemoryPropertyFlags flags) const;

  // Records into a fresh command buffer, submits it and waits for it to finish. Ends
  // with a barrier that makes every device write visible to the host, so results can
  // be read from mapped memory right after. Thread-safe. While a trace is recorded
  // (trace.h), the submission is timed on the device and becomes a slice named `label`.
  void submit_and_wait(const std::function<void(VkCommandBuffer)>& record,
                       const char* label = "setup");

  bool validation_enabled() const { return validation_; }
  std::size_t validation_message_count() const;
  std::vector<std::string> validation_messages() const;

 private:
  // Everything null: the real constructor delegates here so that, if it throws half
  // way, the destructor still runs and destroys what was created.
  Context() = default;

  static VKAPI_ATTR VkBool32 VKAPI_CALL on_message(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                                   VkDebugUtilsMessageTypeFlagsEXT types,
                                                   const VkDebugUtilsMessengerCallbackDataEXT* data,
                                                   void* self);

  void create_instance();
  void pick_physical_device(const std::string& wanted);
  void create_device();

  VkInstance instance_ = VK_NULL_HANDLE;
  VkDebugUtilsMessengerEXT messenger_ = VK_NULL_HANDLE;
  PFN_vkDestroyDebugUtilsMessengerEXT destroy_messenger_ = nullptr;
  VkPhysicalDevice physical_device_ = VK_NULL_HANDLE;
  VkPhysicalDeviceProperties properties_{};
  VkPhysicalDeviceMemoryProperties memory_properties_{};
  VkPhysicalDeviceFeatures enabled_features_{};
  VkDevice device_ = VK_NULL_HANDLE;
  VkQueue queue_ = VK_NULL_HANDLE;
  uint32_t queue_family_ = 0;
  VkCommandPool command_pool_ = VK_NULL_HANDLE;
  VkCommandBuffer command_buffer_ = VK_NULL_HANDLE;
  VkFence fence_ = VK_NULL_HANDLE;
  VkQueryPool trace_pool_ = VK_NULL_HANDLE;  // two timestamps per traced submission
  uint64_t timestamp_mask_ = 0;              // 0: the queue has no timestamps
  std::mutex submit_mutex_;                  // the pool, command buffer, fence and queue

  bool validation_ = false;
  mutable std::mutex messages_mutex_;  // the layer may call back from any thread
  std::vector<std::string> messages_;
};

}  // namespace rg::vk
