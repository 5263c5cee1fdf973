// The final gather's batches: fragment lists (one pass a direction, rerun with fewer
// directions when the node buffer overflows) or depth peeling (a counting pass, then
// one pass a layer), each followed by the resolve dispatches over every point chunk.
#include <algorithm>
#include <string>

#include "host/base/error.h"
#include "host/stages/gather/final_gather.h"
#include "host/stages/gather/final_gather_call.h"
#include "vk/barriers.h"
#include "vk/raster.h"

namespace rg {
namespace {

using namespace gather;

// Clears heads layers [0, count) and the given counters, then makes the clears visible
// to the fragment shaders.
void clear_for_batch(VkCommandBuffer cmd, VkImage heads, uint32_t count, VkBuffer counters,
                     VkDeviceSize first_counter, VkDeviceSize num_counters) {
  const VkClearColorValue zero{};
  const VkImageSubresourceRange range{VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, count};
  vkCmdClearColorImage(cmd, heads, VK_IMAGE_LAYOUT_GENERAL, &zero, 1, &range);
  vkCmdFillBuffer(cmd, counters, first_counter * sizeof(uint32_t), num_counters * sizeof(uint32_t),
                  0u);
  vk::memory_barrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT,
                     VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT,
                     VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT);
}

}  // namespace

void FinalGather::run_lists(Call& call, uint32_t num_dirs,
                            const std::function<void(uint32_t, uint32_t)>& progress) {
  const VkDeviceSize range = ctx_.properties().limits.maxStorageBufferRange;
  const uint32_t res = settings_.res;
  const uint64_t head_bytes = uint64_t{res} * res * sizeof(uint32_t);
  const auto* counters = static_cast<const uint32_t*>(counters_.mapped());
  // A batch's directions share the node buffer; the batch size follows the fragments
  // per direction seen so far, with a quarter's margin.
  uint32_t batch = std::min<uint32_t>(batch_max_, 2);
  uint64_t most_nodes = 0;
  uint32_t first = 0;
  while (first < num_dirs) {
    const uint32_t count = std::min(batch, num_dirs - first);
    ctx_.submit_and_wait([&](VkCommandBuffer cmd) { record_lists(cmd, call, first, count); },
                         "gather: fragment lists");
    device_time_.add(timer_.seconds());
    const uint64_t used = counters[0];
    peak_bytes_ = std::max(
        peak_bytes_, head_bytes * count + std::min<uint64_t>(used, call.capacity) * kNodeBytes);
    if (used > call.capacity) {
      // Overflow: the resolve skipped this batch (gather_resolve.comp), so it runs
      // again, with fewer directions or, for one direction, a larger node buffer.
      ++overflows_;
      if (count > 1) {
        batch = std::max<uint32_t>(
            1, std::min<uint32_t>(count - 1, static_cast<uint32_t>(uint64_t{count} * call.capacity *
                                                                   4 / 5 / used)));
      } else {
        const uint64_t need = used + used / 8 + 1;
        if (need > range / kNodeBytes || need >= UINT32_MAX)
          throw Error("final gather: one direction has " + std::to_string(used) +
                      " fragments, more than one storage buffer holds (" +
                      std::to_string(range / kNodeBytes) + "); lower the gather res");
        call.capacity = static_cast<uint32_t>(need);
        call.nodes = vk::Buffer(ctx_, VkDeviceSize{call.capacity} * kNodeBytes,
                                VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, false);
        vk::DescriptorWrites writes;
        writes.buffer(call.fill_set, 1, call.nodes.handle());
        for (const vk::PointChunk& chunk : call.chunks->chunks())
          writes.buffer(chunk.set, kNodesBinding, call.nodes.handle());
        writes.update(ctx_.device());
      }
      continue;
    }
    most_nodes = std::max(most_nodes, (used + count - 1) / count);
    batch = static_cast<uint32_t>(std::clamp<uint64_t>(
        call.capacity * 4 / 5 / std::max<uint64_t>(most_nodes, 1), 1, batch_max_));
    first += count;
    if (progress) progress(first, num_dirs);
  }
  layers_ = counters[1];
}

void FinalGather::run_peel(Call& call, uint32_t num_dirs,
                           const std::function<void(uint32_t, uint32_t)>& progress) {
  const uint32_t res = settings_.res;
  const uint64_t head_bytes = uint64_t{res} * res * sizeof(uint32_t);
  const uint64_t key_bytes = uint64_t{res} * res * 2 * sizeof(uint32_t);
  const auto* counters = static_cast<const uint32_t*>(counters_.mapped());
  uint64_t state_bytes = 0;
  for (const vk::Buffer& state : call.states) state_bytes += state.size();
  const uint64_t fixed = 2 * key_bytes + head_bytes + state_bytes;  // keys, depth, state
  for (uint32_t first = 0; first < num_dirs; first += batch_max_) {
    const uint32_t count = std::min(batch_max_, num_dirs - first);
    // The depth complexity of each direction: the layers to peel.
    ctx_.submit_and_wait([&](VkCommandBuffer cmd) { record_count(cmd, call, first, count); },
                         "gather: depth complexity");
    device_time_.add(timer_.seconds());
    const std::vector<uint32_t> layers(counters + kCounterSlots, counters + kCounterSlots + count);
    for (uint32_t l : layers) layers_ = std::max(layers_, l);
    peak_bytes_ = std::max(peak_bytes_, fixed + head_bytes * count);
    ctx_.submit_and_wait([&](VkCommandBuffer cmd) { record_peel(cmd, call, first, count, layers); },
                         "gather: depth peeling");
    device_time_.add(timer_.seconds());
    if (progress) progress(first + count, num_dirs);
  }
}

void FinalGather::raster_pass(VkCommandBuffer cmd, VkPipeline pipeline, VkPipeline lines,
                              VkPipelineLayout layout, VkDescriptorSet set,
                              VkFramebuffer framebuffer, const Frame& frame, uint32_t layer,
                              uint32_t capacity, uint32_t first_layer) {
  const uint32_t res = settings_.res;
  VkClearValue clear{};
  clear.color.uint32[0] = 0;  // no fragment
  // Depth 0 is nearer than every fragment's 0.25 .. 0.75.
  vk::begin_render_pass(cmd, render_pass_.get(), framebuffer, res, res, clear, 0.0f);
  vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipeline);
  vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, layout, 0, 1, &set, 0, nullptr);
  vk::set_viewport(cmd, res, res);
  const RasterPush push{frame, {layer, capacity, first_layer, res}};
  vkCmdPushConstants(cmd, layout, VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0,
                     sizeof(RasterPush), &push);
  geometry_.draw(cmd);
  if (lines != VK_NULL_HANDLE && !line_runs_.empty()) {
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, lines);
    for (const auto& [first, count] : line_runs_) vkCmdDraw(cmd, 3 * count, 1, 3 * first, 0);
  }
  vkCmdEndRenderPass(cmd);
}

void FinalGather::resolve(VkCommandBuffer cmd, const Call& call, uint32_t mode, uint32_t first,
                          uint32_t count, uint32_t layer, uint32_t capacity) {
  call.chunks->dispatch(cmd, resolve_, [&](const vk::PointChunk& chunk) {
    return ResolvePush{mode,
                       first,
                       count,
                       chunk.count,
                       layer,
                       capacity,
                       settings_.res,
                       call.weight,
                       normal_offset_,
                       1.0f / texels_per_unit_,
                       call.distances ? 1u : 0u};
  });
  // The next dispatch reads this one's state and irradiance writes; the next raster
  // pass's clear of the attachments this one read is ordered by the render pass.
  vk::memory_barrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT,
                     VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
                     VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT);
}

void FinalGather::record_lists(VkCommandBuffer cmd, const Call& call, uint32_t first,
                               uint32_t count) {
  timer_.begin(cmd);
  vk::full_barrier(cmd);
  clear_for_batch(cmd, heads_.handle(), count, counters_.handle(), 0, 1);  // keeps [1]
  for (uint32_t k = 0; k < count; ++k)
    raster_pass(cmd, list_pipeline_.get(), list_lines_.get(), fill_layout_.get(), call.fill_set,
                framebuffers_[0].get(), call.frames[first + k], k, call.capacity, 0);
  vk::memory_barrier(cmd, VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT,
                     VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_READ_BIT);
  resolve(cmd, call, kModeLists, first, count, 0, call.capacity);
  timer_.end(cmd);
}

void FinalGather::record_count(VkCommandBuffer cmd, const Call& call, uint32_t first,
                               uint32_t count) {
  timer_.begin(cmd);
  vk::full_barrier(cmd);
  clear_for_batch(cmd, heads_.handle(), count, counters_.handle(), kCounterSlots, count);
  for (uint32_t k = 0; k < count; ++k)
    raster_pass(cmd, count_pipeline_.get(), count_lines_.get(), fill_layout_.get(), call.fill_set,
                framebuffers_[0].get(), call.frames[first + k], k, 0, 0);
  timer_.end(cmd);
}

void FinalGather::record_peel(VkCommandBuffer cmd, const Call& call, uint32_t first, uint32_t count,
                              const std::vector<uint32_t>& layers) {
  timer_.begin(cmd);
  vk::full_barrier(cmd);
  for (uint32_t k = 0; k < count; ++k) {
    const uint32_t d = first + k;
    // Farthest layer first; each one is compared with every point at once (the render
    // pass makes its keys visible to the dispatch and to the next layer's test).
    for (uint32_t l = 0; l < layers[k]; ++l) {
      raster_pass(cmd, peel_pipeline_.get(), peel_lines_.get(), peel_layout_.get(),
                  call.peel_sets[(l + 1) % 2], framebuffers_[l % 2].get(), call.frames[d], 0, 0,
                  l == 0 ? 1u : 0u);
      resolve(cmd, call, kModePeelMerge, d, 1, l % 2, 0);
    }
    if (layers[k] > 0) resolve(cmd, call, kModePeelShade, d, 1, 0, 0);
  }
  timer_.end(cmd);
}

}  // namespace rg
