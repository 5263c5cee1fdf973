// The Vulkan device layer end to end: context, buffers, an embedded compute shader,
// device selection, and no validation message on the way.
#include <gtest/gtest.h>

#include <cctype>
#include <cmath>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "host/base/error.h"
#include "vk/buffer.h"
#include "vk/compute.h"
#include "vk/context.h"

namespace rg::vk {
namespace {

std::string joined(const std::vector<std::string>& lines) {
  std::string s;
  for (const std::string& l : lines) s += l + "\n";
  return s;
}

TEST(VkCompute, RoundtripIsExactAndValidationClean) {
  Context ctx(VkOptions{.device = "", .validation = true});
  ASSERT_TRUE(ctx.validation_enabled());

  constexpr uint32_t n = 100000;
  const float scale = 0.7f;
  std::vector<float> in(n);
  for (uint32_t i = 0; i < n; ++i) in[i] = std::sin(static_cast<float>(i)) * 1000.0f;

  const VkDeviceSize bytes = n * sizeof(float);
  Buffer in_buf(ctx, bytes, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, true);
  Buffer out_buf(ctx, bytes, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, true);
  in_buf.upload(std::span<const float>(in));

  ComputePipeline pipeline(ctx, "roundtrip.comp", 2, 8);
  pipeline.bind_buffers({&in_buf, &out_buf});
  struct {
    uint32_t n;
    float scale;
  } push{n, scale};
  static_assert(sizeof(push) == 8);
  ctx.submit_and_wait([&](VkCommandBuffer cmd) {
    pipeline.dispatch(cmd, (n + 63) / 64, 1, 1, &push, sizeof(push));
  });

  const std::vector<float> out = out_buf.download<float>();
  ASSERT_EQ(out.size(), n);
  uint32_t mismatches = 0;
  for (uint32_t i = 0; i < n; ++i) {
    // Two statements in ISO C++ (no -ffp-contract=fast): unfused, like the shader's
    // `precise`.
    const float product = in[i] * scale;
    const float expected = product + static_cast<float>(i);
    if (out[i] != expected && ++mismatches <= 10)
      ADD_FAILURE() << "out[" << i << "] = " << out[i] << ", expected " << expected;
  }
  EXPECT_EQ(mismatches, 0u);
  EXPECT_EQ(ctx.validation_message_count(), 0u) << joined(ctx.validation_messages());
}

TEST(VkCompute, UnknownDeviceNameListsTheDevicesFound) {
  const std::string name = Context(VkOptions{}).device_name();
  try {
    Context ctx(VkOptions{.device = "no-such-gpu-xyz"});
    FAIL() << "selected " << ctx.device_name() << " for a nonsense --vk-device";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("no-such-gpu-xyz"), std::string::npos) << what;
    EXPECT_NE(what.find("devices found"), std::string::npos) << what;
    EXPECT_NE(what.find("0: " + name), std::string::npos) << what;
  }
}

TEST(VkCompute, SelectsDeviceByIndexAndByName) {
  Context by_index(VkOptions{.device = "0"});
  EXPECT_FALSE(by_index.device_name().empty());
  EXPECT_NE(by_index.device(), VK_NULL_HANDLE);

  // Name matching ignores case.
  std::string upper = by_index.device_name();
  for (char& c : upper) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  Context by_name(VkOptions{.device = upper});
  EXPECT_EQ(by_name.device_name(), by_index.device_name());
}

}  // namespace
}  // namespace rg::vk
