// Timestamp queries of rg::vk::DeviceTimer.
#include "vk/timer.h"

#include <vector>

#include "host/base/error.h"

namespace rg::vk {

DeviceTimer::DeviceTimer(Context& ctx) : device_(ctx.device()) {
  uint32_t count = 0;
  vkGetPhysicalDeviceQueueFamilyProperties(ctx.physical_device(), &count, nullptr);
  std::vector<VkQueueFamilyProperties> families(count);
  vkGetPhysicalDeviceQueueFamilyProperties(ctx.physical_device(), &count, families.data());
  const uint32_t bits = families.at(ctx.queue_family()).timestampValidBits;
  if (bits == 0) return;  // seconds() reports -1
  valid_mask_ = bits >= 64 ? ~uint64_t{0} : (uint64_t{1} << bits) - 1;
  period_ns_ = static_cast<double>(ctx.properties().limits.timestampPeriod);

  VkQueryPoolCreateInfo info{};
  info.sType = VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO;
  info.queryType = VK_QUERY_TYPE_TIMESTAMP;
  info.queryCount = 2;
  VkQueryPool pool = VK_NULL_HANDLE;
  VK_CHECK(vkCreateQueryPool(device_, &info, nullptr, &pool));
  pool_ = Unique<VkQueryPool>(device_, pool, vkDestroyQueryPool);
}

void DeviceTimer::begin(VkCommandBuffer cmd) {
  if (valid_mask_ == 0) return;
  vkCmdResetQueryPool(cmd, pool_.get(), 0, 2);
  vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, pool_.get(), 0);
}

void DeviceTimer::end(VkCommandBuffer cmd) {
  if (valid_mask_ == 0) return;
  recorded_ = true;
  vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, pool_.get(), 1);
}

double DeviceTimer::seconds() const {
  if (valid_mask_ == 0 || !recorded_) return -1.0;
  uint64_t ticks[2] = {0, 0};
  VK_CHECK(vkGetQueryPoolResults(device_, pool_.get(), 0, 2, sizeof(ticks), ticks, sizeof(uint64_t),
                                 VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT));
  const uint64_t elapsed = ((ticks[1] & valid_mask_) - (ticks[0] & valid_mask_)) & valid_mask_;
  return static_cast<double>(elapsed) * period_ns_ * 1e-9;
}

}  // namespace rg::vk
