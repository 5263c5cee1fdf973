// Device time of recorded work, by timestamp queries on the device's own clock.
#pragma once

#include <vulkan/vulkan.h>

#include <cstdint>

#include "vk/context.h"
#include "vk/unique.h"

namespace rg::vk {

// Two timestamps around the commands recorded between begin() and end(); seconds()
// reads them once the command buffer has finished. On a queue without timestamps
// seconds() returns -1.
class DeviceTimer {
 public:
  explicit DeviceTimer(Context& ctx);
  void begin(VkCommandBuffer cmd);  // outside a render pass
  void end(VkCommandBuffer cmd);
  // Waits for the timestamps: only after the command buffer was submitted. -1 if
  // nothing was recorded yet.
  double seconds() const;

 private:
  VkDevice device_ = VK_NULL_HANDLE;
  Unique<VkQueryPool> pool_;
  uint64_t valid_mask_ = 0;  // 0: no timestamps on this queue
  double period_ns_ = 0.0;
  bool recorded_ = false;  // a seconds() wait on never-written queries would not end
};

// A sum of device times in which one unknown time (-1: a queue without timestamps)
// makes the whole sum unknown.
struct DeviceTime {
  double seconds = 0.0;
  void add(double s) { seconds = seconds < 0.0 || s < 0.0 ? -1.0 : seconds + s; }
};

}  // namespace rg::vk
