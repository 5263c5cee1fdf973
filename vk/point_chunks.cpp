// Chunked gather points and their results (vk/point_chunks.h).
#include "vk/point_chunks.h"

#include <algorithm>

namespace rg::vk {

PointChunks::PointChunks(Context& ctx, std::span<const RgGatherPoint> points, uint32_t group_size)
    : total_(points.size()), group_size_(group_size) {
  const VkDeviceSize range = ctx.properties().limits.maxStorageBufferRange;
  const std::size_t chunk_points =
      std::min<std::size_t>(range / sizeof(RgGatherPoint), UINT32_MAX / 2) / group_size *
      group_size;
  const std::size_t num_chunks = (points.size() + chunk_points - 1) / chunk_points;
  chunks_.resize(num_chunks);
  for (std::size_t c = 0; c < num_chunks; ++c) {
    PointChunk& chunk = chunks_[c];
    chunk.first = static_cast<uint32_t>(c * chunk_points);
    chunk.count = static_cast<uint32_t>(std::min(chunk_points, points.size() - chunk.first));
    chunk.points = Buffer(ctx, VkDeviceSize{chunk.count} * sizeof(RgGatherPoint),
                          VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, true);
    chunk.points.upload(points.data() + chunk.first, chunk.points.size());
    chunk.result = Buffer(ctx, VkDeviceSize{chunk.count} * 4 * sizeof(float),
                          VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, true);
    const std::vector<float> zeros(std::size_t{chunk.count} * 4, 0.0f);
    chunk.result.upload(zeros.data(), chunk.result.size());
  }
}

std::vector<float> PointChunks::read_rgb() const {
  std::vector<float> out(total_ * 3, 0.0f);
  for (const PointChunk& chunk : chunks_) {
    const std::vector<float> e = chunk.result.download<float>();
    for (uint32_t i = 0; i < chunk.count; ++i)
      for (int c = 0; c < 3; ++c)
        out[(std::size_t{chunk.first} + i) * 3 + c] = e[std::size_t{i} * 4 + c];
  }
  return out;
}

std::vector<float> PointChunks::read_w() const {
  std::vector<float> out(total_, 0.0f);
  for (const PointChunk& chunk : chunks_) {
    const std::vector<float> e = chunk.result.download<float>();
    for (uint32_t i = 0; i < chunk.count; ++i)
      out[std::size_t{chunk.first} + i] = e[std::size_t{i} * 4 + 3];
  }
  return out;
}

}  // namespace rg::vk
