// The Vulkan device layer end to end: context, buffers, a compute pipeline with its
// descriptors, the shaders' shared struct layouts against cl/shared_types.h, device
// selection, and no validation message on the way.
#include <gtest/gtest.h>

#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <vector>

#include "cl/shared_types.h"
#include "host/base/error.h"
#include "tests/test_scenes.h"
#include "vk/buffer.h"
#include "vk/compute.h"
#include "vk/context.h"
#include "vk/descriptors.h"

namespace rg::vk {
namespace {

using test::joined;

constexpr VkDescriptorType kBuf = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;

TEST(VkDevice, ComputeRoundtripIsExactAndValidationClean) {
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

  ComputePipeline pipeline(ctx, "roundtrip.comp", {kBuf, kBuf}, 8);
  DescriptorPool pool(ctx.device(), {{&pipeline.set_layout(), 1}});
  const VkDescriptorSet set = pool.allocate(pipeline.set_layout());
  DescriptorWrites()
      .buffer(set, 0, in_buf.handle())
      .buffer(set, 1, out_buf.handle())
      .update(ctx.device());
  struct {
    uint32_t n;
    float scale;
  } push{n, scale};
  static_assert(sizeof(push) == 8);
  ctx.submit_and_wait([&](VkCommandBuffer cmd) {
    pipeline.bind(cmd);
    pipeline.dispatch(cmd, set, &push, sizeof(push), (n + 63) / 64);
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

// vk/shaders/shared_types.glsl against cl/shared_types.h: the host fills two elements
// of each shared struct with distinct words, layout_probe.comp writes every field of
// the GLSL declaration back in its order, and each must equal the C struct's field of
// the same name (a wrong offset, stride, order or type reads another word).
TEST(VkDevice, ShaderStructLayoutsMatchTheHost) {
  Context ctx(VkOptions{.device = "", .validation = true});
  uint32_t next = 0;
  auto fill = [&](auto& s) {
    // Normal floats (100, 101, ...): no denormal a device might flush; ints are read
    // back as their bits.
    static_assert(sizeof(s) % 4 == 0);
    for (std::size_t w = 0; w < sizeof(s) / 4; ++w) {
      const float f = 100.0f + static_cast<float>(next++);
      std::memcpy(reinterpret_cast<char*>(&s) + 4 * w, &f, 4);
    }
  };
  RgGatherPoint points[2];
  RgTriangle tris[2];
  RgLightSample samples[2];
  for (auto& p : points) fill(p);
  for (auto& t : tris) fill(t);
  for (auto& s : samples) fill(s);

  // The fields in the GLSL declarations' order, read from the C structs by name.
  std::vector<uint32_t> expected;
  auto put = [&](const auto& field) {
    const auto* w = reinterpret_cast<const uint32_t*>(&field);
    expected.insert(expected.end(), w, w + sizeof(field) / 4);
  };
  for (const RgGatherPoint& g : points) {
    put(g.pos);
    put(g.pixel);
    put(g.normal);
    put(g.triangle);
    put(g.weight);
    put(g.b1);
    put(g.albedo);
    put(g.b2);
  }
  for (const RgTriangle& t : tris) {
    put(t.v0);
    put(t.v1);
    put(t.v2);
  }
  for (const RgLightSample& s : samples) {
    put(s.pos);
    put(s.normal);
    put(s.power);
  }

  auto buffer_of = [&](const void* data, std::size_t bytes) {
    Buffer b(ctx, bytes, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, true);
    b.upload(data, bytes);
    return b;
  };
  const Buffer p_buf = buffer_of(points, sizeof points);
  const Buffer t_buf = buffer_of(tris, sizeof tris);
  const Buffer s_buf = buffer_of(samples, sizeof samples);
  Buffer out(ctx, expected.size() * 4, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, true);
  ComputePipeline probe(ctx, "layout_probe.comp", {kBuf, kBuf, kBuf, kBuf}, 0);
  DescriptorPool pool(ctx.device(), {{&probe.set_layout(), 1}});
  const VkDescriptorSet set = pool.allocate(probe.set_layout());
  DescriptorWrites()
      .buffer(set, 0, p_buf.handle())
      .buffer(set, 1, t_buf.handle())
      .buffer(set, 2, s_buf.handle())
      .buffer(set, 3, out.handle())
      .update(ctx.device());
  ctx.submit_and_wait([&](VkCommandBuffer cmd) {
    probe.bind(cmd);
    probe.dispatch(cmd, set, nullptr, 0, 1);
  });
  const std::vector<uint32_t> got = out.download<uint32_t>();
  ASSERT_EQ(got.size(), expected.size());
  for (std::size_t i = 0; i < got.size(); ++i)
    EXPECT_EQ(got[i], expected[i]) << "word " << i << " of the probe's output";
  EXPECT_EQ(ctx.validation_message_count(), 0u) << joined(ctx.validation_messages());
}

TEST(VkDevice, UnknownDeviceNameListsTheDevicesFound) {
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

TEST(VkDevice, SelectsDeviceByIndexAndByName) {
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
