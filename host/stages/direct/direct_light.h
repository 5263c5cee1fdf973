// The direct term by shadow maps: every point sample of the area lights renders the
// distances of the scene around it into a cube map over the hemisphere it lights, and
// a compute pass adds its power * cos * cos / d^2 to every gather point that map shows
// visible. Many samples share one command buffer and one dispatch (a batch).
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "cl/shared_types.h"
#include "vk/buffer.h"
#include "vk/context.h"
#include "vk/image.h"

namespace rg {

struct DirectLightSettings {
  // Texels along a cube face's edge; even (the side faces are stored as halves).
  uint32_t shadow_res = 512;
  // Upper bound on one batch's shadow maps (3 * shadow_res^2 * 4 bytes per sample); it
  // sets how many light samples go into one command buffer.
  uint64_t max_batch_bytes = uint64_t{96} << 20;
};

class DirectLight {
 public:
  // tris: the occluders, the scene's triangles (order does not matter).
  DirectLight(vk::Context& ctx, const std::vector<RgTriangle>& tris,
              DirectLightSettings settings = {});

  // Irradiance E (W/m^2) at every gather point from all samples, RGB: 3 floats per
  // point, in the points' order. Each sample adds power * max(0, dot(n_l, w)) *
  // max(0, dot(n_x, -w)) / d^2 (cl/shared_types.h) where its shadow map shows x
  // visible; points behind the light's plane get nothing from it. Uses each point's
  // pos and normal only. `progress`, if set, hears (samples done, total) after each
  // batch.
  std::vector<float> irradiance(const std::vector<RgGatherPoint>& points,
                                const std::vector<RgLightSample>& samples,
                                const std::function<void(uint32_t, uint32_t)>& progress = nullptr);

  // Device time of the last irradiance() (timestamp queries, summed over its
  // submissions), or -1 where the queue has no timestamps.
  double last_device_seconds() const { return device_seconds_; }

  uint32_t samples_per_batch() const { return batch_; }

  struct Frame;  // a light sample's orthonormal frame (direct_light.cpp)

 private:
  struct PointChunk;
  void ensure_maps(uint32_t samples);
  void record_batch(VkCommandBuffer cmd, const std::vector<RgLightSample>& samples,
                    const std::vector<Frame>& frames, uint32_t first, uint32_t count,
                    const std::vector<PointChunk>& chunks);

  vk::Context& ctx_;
  DirectLightSettings settings_;
  uint32_t batch_ = 0;  // light samples per batch
  uint32_t num_vertices_ = 0;
  double bounds_min_[3] = {0, 0, 0}, bounds_max_[3] = {0, 0, 0};
  vk::Buffer vertices_;
  vk::Unique<VkRenderPass> render_pass_;
  vk::Unique<VkPipelineLayout> raster_layout_;
  vk::Unique<VkPipeline> raster_pipeline_;
  vk::Unique<VkDescriptorSetLayout> set_layout_;
  vk::Unique<VkPipelineLayout> compute_layout_;
  vk::Unique<VkPipeline> compute_pipeline_;
  // 3 layers per sample of a batch: the +n face, then the front halves of the +-t and
  // +-b faces, two to a layer. One depth image serves every pass in turn.
  vk::Image maps_, depth_;
  std::vector<vk::Unique<VkFramebuffer>> framebuffers_;  // one per layer of maps_
  vk::DeviceTimer timer_;
  double device_seconds_ = -1.0;
};

}  // namespace rg
