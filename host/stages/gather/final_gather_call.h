// Private to the final gather (final_gather.cpp sets a call up, final_gather_batches.cpp
// runs its batches): what one FinalGather::irradiance() call shares, and the push
// constants and constants of the gather's shaders.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "host/stages/gather/final_gather.h"
#include "vk/buffer.h"
#include "vk/descriptors.h"
#include "vk/point_chunks.h"

namespace rg {

// A direction's view: (right, up, forward = w) and the texel grid, exactly the floats
// gather_ortho.vert projects with and gather_resolve.comp looks points up with.
struct FinalGather::Frame {
  float right[4];    // w: u of the centre (texels), jitter included
  float up[4];       // w: v of the centre
  float forward[4];  // w: depth per unit length (0.25 / radius)
  float centre[4];   // w: texels per unit length
};
static_assert(sizeof(FinalGather::Frame) == 64);

struct FinalGather::Call {
  std::vector<Frame> frames;
  float weight = 0.0f;
  bool distances = false;  // FinalGather::inverse_distances(): measure, do not shade
  std::optional<vk::PointChunks> chunks;
  std::vector<vk::Buffer> states;  // peel: per chunk, each point's nearest-so-far
  vk::Buffer frame_buf, nodes;
  uint32_t capacity = 0;  // nodes
  vk::DescriptorPool pool;
  VkDescriptorSet fill_set = VK_NULL_HANDLE, peel_sets[2] = {VK_NULL_HANDLE, VK_NULL_HANDLE};
};

namespace gather {

constexpr uint32_t kGroupSize = 64;  // gather_resolve.comp's local_size_x
constexpr uint32_t kModeLists = 0, kModePeelMerge = 1, kModePeelShade = 2;
constexpr VkDeviceSize kNodeBytes = 8;  // uvec2 (triangle, next)
constexpr uint32_t kCounterSlots = 2;   // [0] nodes allocated, [1] longest list; then per layer
constexpr uint32_t kNodesBinding = 9;   // of the resolve's set (gather_resolve.comp)

struct RasterPush {
  FinalGather::Frame frame;
  uint32_t misc[4];  // layer, node capacity, first peel layer, res
};
static_assert(sizeof(RasterPush) == 80);

struct ResolvePush {
  uint32_t mode, first_dir, count, num_points, layer, capacity, res;
  float weight, offset, texel;
  uint32_t distances;
};
static_assert(sizeof(ResolvePush) == 44);

}  // namespace gather
}  // namespace rg
