// The direct term by shadow maps: every point sample of the area lights renders the
// distances of the scene around it into a cube map over the hemisphere it lights, and
// a compute pass adds its power * cos * cos / d^2 to every gather point that map shows
// visible. Many samples share one command buffer and one dispatch (a batch). Given
// the emissive triangles as well, the samples only estimate the shadowed share, of an
// unshadowed irradiance computed exactly (direct_light.comp).
#pragma once

#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include "cl/shared_types.h"
#include "vk/compute.h"
#include "vk/context.h"
#include "vk/image.h"
#include "vk/point_chunks.h"
#include "vk/scene_geometry.h"
#include "vk/timer.h"
#include "vk/unique.h"

namespace rg {

// An emissive triangle as direct_light.comp reads it (its struct Emitter): emitting
// from the side its winding's normal cross(v1 - v0, v2 - v0) faces. v0[3]: how far in
// front of its plane the light samples on it sit (at least); the other w's unused.
struct DirectEmitter {
  float v0[4], v1[4], v2[4], radiance[4];
};
static_assert(sizeof(DirectEmitter) == 64);

struct DirectLightSettings {
  // Texels along a cube face's edge; even (the side faces are stored as halves).
  uint32_t shadow_res = 512;
  // Upper bound on one batch's shadow maps (3 * shadow_res^2 * 4 bytes per sample); it
  // sets how many light samples go into one command buffer.
  uint64_t max_batch_bytes = uint64_t{96} << 20;
};

class DirectLight {
 public:
  // geometry: the occluders, the scene's triangles.
  DirectLight(vk::Context& ctx, const vk::SceneGeometry& geometry,
              DirectLightSettings settings = {});

  // Irradiance E (W/m^2) at every gather point from all samples, RGB: 3 floats per
  // point, in the points' order. Each sample adds power * max(0, dot(n_l, w)) *
  // max(0, dot(n_x, -w)) / d^2 (cl/shared_types.h) where its shadow map shows x
  // visible; points behind the light's plane get nothing from it. Uses each point's
  // pos and normal only. With `emitters` (the triangles the samples were drawn on), a
  // point gets instead their exact unshadowed irradiance times the samples' shadowed
  // over unshadowed sums, per channel. `progress`, if set, hears (samples done, total)
  // after each batch.
  std::vector<float> irradiance(const std::vector<RgGatherPoint>& points,
                                const std::vector<RgLightSample>& samples,
                                std::span<const DirectEmitter> emitters = {},
                                const std::function<void(uint32_t, uint32_t)>& progress = nullptr);

  // Device time of the last irradiance() (timestamp queries, summed over its
  // submissions), or -1 where the queue has no timestamps.
  double last_device_seconds() const { return device_time_.seconds; }

  // Of the last irradiance(), RGB per point: its noise, half the difference of the
  // estimates from the samples of even and of odd index (light_samples.h makes each a
  // well-spread set; host/render/render_error.h).
  const std::vector<float>& last_noise() const { return noise_; }

  uint32_t samples_per_batch() const { return batch_; }

  struct Frame;  // a light sample's orthonormal frame (direct_light.cpp)

 private:
  void ensure_maps(uint32_t samples);
  void record_batch(VkCommandBuffer cmd, const std::vector<RgLightSample>& samples,
                    const std::vector<Frame>& frames, uint32_t first, uint32_t count,
                    uint32_t num_emitters, const vk::PointChunks& chunks);

  vk::Context& ctx_;
  const vk::SceneGeometry& geometry_;
  DirectLightSettings settings_;
  uint32_t batch_ = 0;  // light samples per batch
  vk::Unique<VkRenderPass> render_pass_;
  vk::Unique<VkPipelineLayout> raster_layout_;
  vk::Unique<VkPipeline> raster_pipeline_;
  vk::ComputePipeline accumulate_;
  // 3 layers per sample of a batch: the +n face, then the front halves of the +-t and
  // +-b faces, two to a layer. One depth image serves every pass in turn.
  vk::Image maps_, depth_;
  std::vector<vk::Unique<VkFramebuffer>> framebuffers_;  // one per layer of maps_
  vk::DeviceTimer timer_;
  vk::DeviceTime device_time_;
  std::vector<float> noise_;
};

}  // namespace rg
