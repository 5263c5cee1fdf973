// Chunked gather points and their results (vk/point_chunks.h).
#include "vk/point_chunks.h"

#include <algorithm>

namespace rg::vk {

namespace {

Buffer zeroed(Context& ctx, std::size_t floats) {
  Buffer b(ctx, floats * sizeof(float), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, true);
  const std::vector<float> zeros(floats, 0.0f);
  b.upload(zeros.data(), b.size());
  return b;
}

// The first `n` floats of every `stride` of each chunk's buffer, in the caller's order.
template <typename Get>
std::vector<float> read_strided(const std::vector<PointChunk>& chunks, std::size_t total,
                                std::size_t n, std::size_t stride, std::size_t offset, Get get) {
  std::vector<float> out(total * n, 0.0f);
  for (const PointChunk& chunk : chunks) {
    const std::vector<float> e = get(chunk).template download<float>();
    for (uint32_t i = 0; i < chunk.count; ++i)
      for (std::size_t c = 0; c < n; ++c)
        out[(std::size_t{chunk.first} + i) * n + c] = e[i * stride + offset + c];
  }
  return out;
}

}  // namespace

PointChunks::PointChunks(Context& ctx, std::span<const RgGatherPoint> points, uint32_t group_size,
                         uint32_t noise_vec4s)
    : total_(points.size()), group_size_(group_size), noise_vec4s_(std::max(noise_vec4s, 1u)) {
  const VkDeviceSize range = ctx.properties().limits.maxStorageBufferRange;
  const std::size_t per_point = std::max<std::size_t>(sizeof(RgGatherPoint), 16 * noise_vec4s_);
  const std::size_t chunk_points =
      std::min<std::size_t>(range / per_point, UINT32_MAX / 2) / group_size * group_size;
  const std::size_t num_chunks = (points.size() + chunk_points - 1) / chunk_points;
  chunks_.resize(num_chunks);
  for (std::size_t c = 0; c < num_chunks; ++c) {
    PointChunk& chunk = chunks_[c];
    chunk.first = static_cast<uint32_t>(c * chunk_points);
    chunk.count = static_cast<uint32_t>(std::min(chunk_points, points.size() - chunk.first));
    chunk.points = Buffer(ctx, VkDeviceSize{chunk.count} * sizeof(RgGatherPoint),
                          VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, true);
    chunk.points.upload(points.data() + chunk.first, chunk.points.size());
    chunk.result = zeroed(ctx, std::size_t{chunk.count} * 4);
    chunk.noise = zeroed(ctx, std::size_t{chunk.count} * 4 * noise_vec4s_);
  }
}

std::vector<float> PointChunks::read_rgb() const {
  return read_strided(chunks_, total_, 3, 4, 0,
                      [](const PointChunk& c) -> const Buffer& { return c.result; });
}

std::vector<float> PointChunks::read_w() const {
  return read_strided(chunks_, total_, 1, 4, 3,
                      [](const PointChunk& c) -> const Buffer& { return c.result; });
}

std::vector<float> PointChunks::read_noise_rgb() const {
  return read_strided(chunks_, total_, 3, 4 * std::size_t{noise_vec4s_}, 0,
                      [](const PointChunk& c) -> const Buffer& { return c.noise; });
}

}  // namespace rg::vk
