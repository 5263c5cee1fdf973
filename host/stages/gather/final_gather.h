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
#include <span>
#include <utility>
#include <vector>

#include "cl/shared_types.h"
#include "host/stages/gather/gather_directions.h"
#include "vk/buffer.h"
#include "vk/compute.h"
#include "vk/context.h"
#include "vk/descriptors.h"
#include "vk/image.h"
#include "vk/scene_geometry.h"
#include "vk/timer.h"
#include "vk/unique.h"

namespace rg {

enum class GatherMethod { peel, lists };
// "lists" or "peel": the flag's values and what render.json records.
const char* gather_method_name(GatherMethod method);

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

// The radiance a gather ray meets, as plain arrays: per scene triangle its Lambertian
// albedo (RGB; 0 for mirror and glass: they occlude, but what they pass on is in the
// caustic term) and where its irradiance lattice lies in `irradiance` (RGB per lattice
// sample), in IrradianceLattice's layout (host/stages/photons/irradiance_lattice.h).
struct GatherShading {
  std::span<const float> albedo;          // 3 per triangle
  std::span<const rg_u32> lattice_first;  // first sample of the front face's lattice
  std::span<const rg_u32> lattice_level;  // level n, 0: no lattice
  // First sample of the back face's lattice, or RG_NO_LATTICE; empty: none has one.
  std::span<const rg_u32> lattice_back_first;
  std::span<const float> irradiance;
};

class FinalGather {
 public:
  FinalGather(vk::Context& ctx, const vk::SceneGeometry& geometry, const GatherShading& shading,
              FinalGatherSettings settings = {});

  // Indirect irradiance, RGB (3 floats) per point in the points' order:
  //   E(x) = sum over directions w with n_x.w > 0 of (4 pi / D) L(hit) n_x.w,
  // hit = the nearest surface along the ray from x along w, but x's own plane (within
  // 1e-4 texel plus float rounding of x) and a plane met from behind within
  // normal_offset() (a neighbour's past a convex edge next to x), L(hit) = albedo/pi *
  // lattice.at(hit triangle, its barycentrics) where the hit triangle's front face
  // (counter-clockwise) faces x (n.w < 0), else 0; nothing hit: 0. D = directions.size().
  // The surface met is the nearest, by its plane, of the triangles rasterized into x's
  // texel; where none lies beyond x (within a texel of a concave edge), of those in the
  // three texels next to it; where the ray meets none inside, a plane met outside its
  // triangle, but only beyond an edge that closes a corner on x's side (closed_edges.h,
  // gather_resolve.comp). Uses each point's pos and normal only. `progress`, if set,
  // hears (directions done, total) after each batch.
  std::vector<float> irradiance(const std::vector<RgGatherPoint>& points,
                                const std::vector<GatherDirection>& directions,
                                const std::function<void(uint32_t, uint32_t)>& progress = nullptr);

  // Per point, the sum over the directions w with n_x.w > 0 of 1 / lambda, lambda the
  // distance from x to the nearest surface (either face) among the triangles rasterized
  // into x's own texel, an inside hit before a plane-only one (0 where none): the
  // irradiance cache's harmonic mean distance (irradiance_cache.h). The same passes as
  // irradiance(), but neither the three texels next to x's nor the lattice: about a
  // third of its cost a direction (cornell-box). Within a texel of an edge it may meet
  // a plane beside the triangle, or what lies behind a silhouette, instead of what the
  // ray meets.
  std::vector<float> inverse_distances(
      const std::vector<RgGatherPoint>& points, const std::vector<GatherDirection>& directions,
      const std::function<void(uint32_t, uint32_t)>& progress = nullptr);

  // Of the last irradiance(): device time (timestamps, summed over its submissions; -1
  // where the queue has none); the memory the lists (head images + nodes used) or the
  // peeling (layer, depth and count images + per-point state) took; peel: the most
  // layers peeled for one direction, lists: the longest list a gather point walked;
  // lists: the batches rerun after a node-buffer overflow.
  double last_device_seconds() const { return device_time_.seconds; }
  uint64_t last_peak_bytes() const { return peak_bytes_; }
  uint32_t last_layers() const { return layers_; }
  uint32_t last_overflows() const { return overflows_; }
  // Of the last irradiance(), RGB per point: its noise, half the difference of the
  // estimates from the directions of even and of odd index (each a spherical Fibonacci
  // set of half the count; host/render/render_error.h).
  const std::vector<float>& last_noise() const { return noise_; }

  // How near x a plane met from behind is taken for a convex neighbour's and passed
  // (world units): one texel.
  float normal_offset() const { return normal_offset_; }
  // The bounding sphere the views cover.
  const float* centre() const { return centre_; }
  float radius() const { return radius_; }

  struct Frame;  // a direction's view (final_gather_batches.cpp)
  struct Call;   // what one irradiance() call shares between its batches

 private:
  void make_pipelines();
  std::vector<float> run(const std::vector<RgGatherPoint>& points,
                         const std::vector<GatherDirection>& directions,
                         const std::function<void(uint32_t, uint32_t)>& progress, bool distances);
  void run_lists(Call& call, uint32_t num_dirs,
                 const std::function<void(uint32_t, uint32_t)>& progress);
  void run_peel(Call& call, uint32_t num_dirs,
                const std::function<void(uint32_t, uint32_t)>& progress);
  void record_lists(VkCommandBuffer cmd, const Call& call, uint32_t first, uint32_t count);
  void record_count(VkCommandBuffer cmd, const Call& call, uint32_t first, uint32_t count);
  void record_peel(VkCommandBuffer cmd, const Call& call, uint32_t first, uint32_t count,
                   const std::vector<uint32_t>& layers);
  void raster_pass(VkCommandBuffer cmd, VkPipeline pipeline, VkPipeline lines,
                   VkPipelineLayout layout, VkDescriptorSet set, VkFramebuffer framebuffer,
                   const Frame& frame, uint32_t layer, uint32_t capacity, uint32_t first_layer);
  void resolve(VkCommandBuffer cmd, const Call& call, uint32_t mode, uint32_t first, uint32_t count,
               uint32_t layer, uint32_t capacity);

  vk::Context& ctx_;
  const vk::SceneGeometry& geometry_;
  FinalGatherSettings settings_;
  uint32_t batch_max_ = 1;
  float centre_[3] = {0, 0, 0};
  float radius_ = 0.0f;
  float texels_per_unit_ = 0.0f;
  float normal_offset_ = 0.0f;
  vk::Buffer shades_, lattice_, counters_, dummy_;
  vk::Unique<VkRenderPass> render_pass_;
  vk::Unique<VkSampler> sampler_;
  vk::SetLayout fill_set_layout_, peel_set_layout_;
  vk::Unique<VkPipelineLayout> fill_layout_, peel_layout_;
  vk::Unique<VkPipeline> list_pipeline_, count_pipeline_, peel_pipeline_;
  vk::Unique<VkPipeline> list_lines_, count_lines_, peel_lines_;  // edges as lines (may be null)
  vk::ComputePipeline resolve_;
  std::vector<std::pair<uint32_t, uint32_t>> line_runs_;  // (first, count) triangles
  // heads: one r32ui layer a direction of a batch (list heads, or peeling's fragment
  // counts); keys: the two peel layers in turn, (depth bits, triangle + 1), also the
  // colour attachment the list and count passes do not write.
  vk::Image heads_, keys_, depth_;
  vk::Unique<VkFramebuffer> framebuffers_[2];
  vk::DeviceTimer timer_;
  vk::DeviceTime device_time_;
  uint64_t peak_bytes_ = 0;
  uint32_t layers_ = 0, overflows_ = 0;
  std::vector<float> noise_;
};

}  // namespace rg
