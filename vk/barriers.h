// The pipeline barriers the passes record between their steps: a global memory barrier,
// the barrier that orders a batch after everything before it, and the one-time
// transition of an image's layers to GENERAL, where every pass keeps its images.
#pragma once

#include <vulkan/vulkan.h>

#include <cstdint>

namespace rg::vk {

// `src` stages' writes of `src_access` before `dst` stages' `dst_access`.
void memory_barrier(VkCommandBuffer cmd, VkPipelineStageFlags src, VkAccessFlags src_access,
                    VkPipelineStageFlags dst, VkAccessFlags dst_access);

// Every earlier command's writes before every later command's reads and writes (the
// start of a batch that reuses an earlier submission's buffers and images).
void full_barrier(VkCommandBuffer cmd);

// Layers [0, layers) of `image` (colour aspect) from UNDEFINED to GENERAL, before
// `dst_stages` / `dst_access`: for images whose descriptors name every layer from the
// start, also those no pass has written yet.
void to_general(VkCommandBuffer cmd, VkImage image, uint32_t layers,
                VkPipelineStageFlags dst_stages, VkAccessFlags dst_access);

}  // namespace rg::vk
