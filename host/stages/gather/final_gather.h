// The indirect term by rasterization (DESIGN.md, "indirect"): for every gather
// direction w an orthographic view of the scene along w says which triangles lie in
// each texel; for every gather point x the nearest of those beyond x along w (by its
// plane, not a stored depth) is the surface the ray x + t w meets, and its precomputed
// outgoing radiance albedo/pi * E (the irradiance lattice) is gathered with the weight
// (4 pi / D) cos. Two ways to find a texel's triangles, computing the same thing:
// depth peeling (one layer a pass, the 2003 paper's algorithm) and per-texel fragment
// lists (one pass a direction). Many directions share one command buffer (a batch).
#pragma once

#include <cstdint>
#include <functional>
#include <utility>
#include <vector>

#include "cl/shared_types.h"
#include "host/stages/photons/irradiance_lattice.h"
#include "vk/buffer.h"
#include "vk/context.h"
#include "vk/image.h"

namespace rg {

enum class GatherMethod { peel, lists };

struct FinalGatherSettings {
  // Texels along an edge of a direction's view of the scene's bounding sphere.
  uint32_t res = 256;
  GatherMethod method = GatherMethod::lists;
  // lists: the node buffer (8 bytes a fragment) that one batch's lists share. A batch
  // that needs more is rerun with fewer directions; a single direction that needs more
  // gets a larger buffer (up to one storage binding, maxStorageBufferRange).
  uint64_t max_list_bytes = uint64_t{64} << 20;
  // Upper bound on the directions of one batch (one command buffer).
  uint32_t max_directions_per_batch = 32;
};

struct GatherDirection {
  float dir[4];     // xyz: unit direction w (normalised again on use)
  float jitter[4];  // x, y: sub-texel offset of the texel grid, in [0, 1)
};
static_assert(sizeof(GatherDirection) == 32);

class FinalGather {
 public:
  // tris: the scene's triangles in scene order. lattice: irradiance per scene triangle
  // (tri_first, tri_level, irradiance). albedo: RGB per scene triangle, the Lambertian
  // albedo of a diffuse triangle and 0 for mirror and glass (they occlude, but what
  // they pass on is in the caustic term).
  FinalGather(vk::Context& ctx, const std::vector<RgTriangle>& tris,
              const IrradianceLattice& lattice, const std::vector<float>& albedo,
              FinalGatherSettings settings = {});

  // Indirect irradiance, RGB (3 floats) per point in the points' order:
  //   E(x) = sum over directions w with n_x.w > 0 of (4 pi / D) L(hit) n_x.w,
  // hit = the nearest surface beyond x' along w, x' = x + normal_offset() n_x,
  // L(hit) = albedo/pi * lattice.at(hit triangle, its barycentrics) where the hit
  // triangle's front face (counter-clockwise) faces x (n.w < 0), else 0; nothing hit:
  // 0. D = directions.size(). The surface met is the nearest, by its plane, of the
  // triangles rasterized into x's texel; where none lies beyond x (within a texel of a
  // concave edge), of those in the three texels next to it (gather_resolve.comp).
  // Uses each point's pos and normal only. `progress`, if set, hears (directions
  // done, total) after each batch.
  std::vector<float> irradiance(const std::vector<RgGatherPoint>& points,
                                const std::vector<GatherDirection>& directions,
                                const std::function<void(uint32_t, uint32_t)>& progress = nullptr);

  // Of the last irradiance(): device time (timestamps, summed over its submissions; -1
  // where the queue has none); the memory the lists (head images + nodes used) or the
  // peeling (layer, depth and count images + per-point state) took; peel: the most
  // layers peeled for one direction, lists: the longest list a gather point walked;
  // lists: the batches rerun after a node-buffer overflow.
  double last_device_seconds() const { return device_seconds_; }
  uint64_t last_peak_bytes() const { return peak_bytes_; }
  uint32_t last_layers() const { return layers_; }
  uint32_t last_overflows() const { return overflows_; }

  // The rays' origin offset along the point's normal (world units): one texel.
  float normal_offset() const { return normal_offset_; }
  // The bounding sphere the views cover.
  const float* centre() const { return centre_; }
  float radius() const { return radius_; }

  struct Frame;  // a direction's view (final_gather.cpp)

 private:
  struct PointChunk;
  struct Call;
  void record_lists(VkCommandBuffer cmd, const Call& call, uint32_t first, uint32_t count);
  void record_count(VkCommandBuffer cmd, const Call& call, uint32_t first, uint32_t count);
  void record_peel(VkCommandBuffer cmd, const Call& call, uint32_t first, uint32_t count,
                   const std::vector<uint32_t>& layers);
  void raster_pass(VkCommandBuffer cmd, VkPipeline pipeline, VkPipelineLayout layout,
                   VkDescriptorSet set, VkFramebuffer framebuffer, const Frame& frame,
                   uint32_t layer, uint32_t capacity, uint32_t first_layer);
  void dispatch(VkCommandBuffer cmd, const Call& call, uint32_t mode, uint32_t first,
                uint32_t count, uint32_t layer, uint32_t capacity);
  void add_device_time();

  vk::Context& ctx_;
  FinalGatherSettings settings_;
  uint32_t batch_max_ = 1;
  uint32_t num_vertices_ = 0;
  float centre_[3] = {0, 0, 0};
  float radius_ = 0.0f;
  float texels_per_unit_ = 0.0f;
  float normal_offset_ = 0.0f;
  vk::Buffer vertices_, shades_, lattice_, counters_, dummy_;
  vk::Unique<VkRenderPass> render_pass_;
  vk::Unique<VkSampler> sampler_;
  vk::Unique<VkDescriptorSetLayout> fill_set_layout_, peel_set_layout_, compute_set_layout_;
  vk::Unique<VkPipelineLayout> fill_layout_, peel_layout_, compute_layout_;
  vk::Unique<VkPipeline> list_pipeline_, count_pipeline_, peel_pipeline_, compute_pipeline_;
  vk::Unique<VkPipeline> list_lines_, count_lines_, peel_lines_;  // edges as lines (may be null)
  std::vector<std::pair<uint32_t, uint32_t>> line_runs_;          // (first, count) triangles
  // heads: one r32ui layer a direction of a batch (list heads, or peeling's fragment
  // counts); keys: the two peel layers in turn, (depth bits, triangle + 1), also the
  // colour attachment the list and count passes do not write.
  vk::Image heads_, keys_, depth_;
  vk::Unique<VkFramebuffer> framebuffers_[2];
  vk::DeviceTimer timer_;
  double device_seconds_ = -1.0;
  uint64_t peak_bytes_ = 0;
  uint32_t layers_ = 0, overflows_ = 0;
};

}  // namespace rg
