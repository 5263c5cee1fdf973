// Gather points on the device for a compute pass over them: split into chunks that each
// fit one storage binding (maxStorageBufferRange: 2M points on lavapipe), each chunk
// with its points, a zeroed vec4 result per point, zeroed room for the pass's noise
// (the second sum of the halves each estimate is split into) and the descriptor set its
// pass writes, and the dispatch of one pipeline over every chunk.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "cl/shared_types.h"
#include "vk/buffer.h"
#include "vk/compute.h"
#include "vk/context.h"

namespace rg::vk {

struct PointChunk {
  uint32_t first = 0, count = 0;  // the chunk's points in the caller's array
  Buffer points;                  // RgGatherPoint, host-visible
  Buffer result;                  // vec4 per point, zeroed, host-visible
  // noise_vec4s vec4 per point, zeroed, host-visible: where the pass leaves the sums its
  // estimate's noise is measured by (noise_quarters.glsl), in the block's first vec4s.
  Buffer noise;
  VkDescriptorSet set = VK_NULL_HANDLE;  // the pass's, for this chunk (freed with its pool)
  uint32_t groups(uint32_t group_size) const { return (count + group_size - 1) / group_size; }
};

class PointChunks {
 public:
  // group_size: the shader's local_size_x; chunks hold whole workgroups. noise_vec4s:
  // the size of each point's noise block (at least 1).
  PointChunks(Context& ctx, std::span<const RgGatherPoint> points, uint32_t group_size,
              uint32_t noise_vec4s = 1);

  std::vector<PointChunk>& chunks() { return chunks_; }
  const std::vector<PointChunk>& chunks() const { return chunks_; }
  std::size_t size() const { return chunks_.size(); }

  // Records the pipeline's bind and, per chunk, its set, the push constants
  // make_push(chunk) returns and a dispatch over its points.
  template <typename MakePush>
  void dispatch(VkCommandBuffer cmd, const ComputePipeline& pipeline, MakePush&& make_push) const {
    pipeline.bind(cmd);
    for (const PointChunk& chunk : chunks_) {
      const auto push = make_push(chunk);
      pipeline.dispatch(cmd, chunk.set, &push, sizeof(push), chunk.groups(group_size_));
    }
  }

  // The first three floats of each point's result, in the caller's order.
  std::vector<float> read_rgb() const;
  // The fourth float of each point's result, in the caller's order.
  std::vector<float> read_w() const;
  // The first three floats of each point's noise block, in the caller's order.
  std::vector<float> read_noise_rgb() const;

 private:
  std::size_t total_ = 0;
  uint32_t group_size_ = 1, noise_vec4s_ = 1;
  std::vector<PointChunk> chunks_;
};

}  // namespace rg::vk
