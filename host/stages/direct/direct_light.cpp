// Shadow-map batches and the accumulate dispatch of DirectLight.
#include "host/stages/direct/direct_light.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "host/base/basis.h"
#include "host/base/error.h"
#include "vk/barriers.h"
#include "vk/descriptors.h"
#include "vk/raster.h"
#include "vk/shader.h"

namespace rg {

// A light sample's orthonormal frame (t, b, n): the faces are rendered, and looked up
// by direct_light.comp, with these same floats. w of n: the shadow pass's near plane.
struct DirectLight::Frame {
  float t[4], b[4], n[4];
};
static_assert(sizeof(DirectLight::Frame) == 48);

namespace {

// Each texel holds the nearest triangle seen through it (index + 1; 0: nothing), so the
// test can use that triangle's plane (direct_light.comp).
constexpr VkFormat kMapFormat = VK_FORMAT_R32_UINT;
constexpr uint32_t kLayersPerSample = 3;
constexpr uint32_t kGroupSize = 64;  // direct_light.comp's local_size_x

struct RasterPush {
  float right[4], up[4], forward[4], light[4];
};
static_assert(sizeof(RasterPush) == 64);

struct ComputePush {
  uint32_t first_sample, count, num_points, res, num_emitters, last_batch;
};
static_assert(sizeof(ComputePush) == 24);

// The five views of a sample: the face toward n, then the halves of the side faces
// in front of the light's plane (up = n, so the front half is the top rows of the
// face), two to a layer, the second one shifted down by half a face. The face behind
// the light plane sees nothing the light can reach and is never rendered.
struct View {
  int right, up, forward;  // axis of the frame (0 t, 1 b, 2 n) times a sign: +-(1 + axis)
  uint32_t layer;
  bool lower_half;
};
constexpr View kViews[] = {{+1, +2, +3, 0, false},
                           {+2, +3, +1, 1, false},
                           {-2, +3, -1, 1, true},
                           {+1, +3, +2, 2, false},
                           {-1, +3, -2, 2, true}};

void axis_of(const DirectLight::Frame& f, int code, float out[4]) {
  const float* axes[3] = {f.t, f.b, f.n};
  const float* a = axes[std::abs(code) - 1];
  const float sign = code < 0 ? -1.0f : 1.0f;
  for (int i = 0; i < 3; ++i) out[i] = sign * a[i];
  out[3] = 0.0f;
}

DirectLight::Frame make_frame(const RgLightSample& s, const vk::SceneGeometry& geometry) {
  double n[3] = {s.normal[0], s.normal[1], s.normal[2]};
  const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
  if (!(len > 0.0)) throw Error("direct light: a light sample has a zero normal");
  for (double& c : n) c /= len;
  double t[3], b[3];
  orthonormal_basis(n, t, b);
  DirectLight::Frame f{};
  for (int i = 0; i < 3; ++i) {
    f.t[i] = static_cast<float>(t[i]);
    f.b[i] = static_cast<float>(b[i]);
    f.n[i] = static_cast<float>(n[i]);
  }
  f.n[3] = geometry.near_plane(s.pos);
  return f;
}

}  // namespace

DirectLight::DirectLight(vk::Context& ctx, const vk::SceneGeometry& geometry,
                         DirectLightSettings settings)
    : ctx_(ctx), geometry_(geometry), settings_(settings), timer_(ctx) {
  const VkPhysicalDeviceLimits& limits = ctx.properties().limits;
  const uint32_t res = settings.shadow_res;
  if (res < 2 || res % 2 != 0 || res > limits.maxImageDimension2D ||
      res > limits.maxFramebufferWidth || res > limits.maxFramebufferHeight)
    throw Error("direct light: shadow_res " + std::to_string(res) + " must be even and at most " +
                std::to_string(limits.maxFramebufferWidth));
  const uint64_t per_sample = uint64_t{kLayersPerSample} * res * res * sizeof(float);
  batch_ = static_cast<uint32_t>(std::clamp<uint64_t>(
      settings.max_batch_bytes / per_sample, 1, limits.maxImageArrayLayers / kLayersPerSample));

  const VkDevice device = ctx.device();
  render_pass_ = vk::create_raster_render_pass(device, kMapFormat, VK_IMAGE_LAYOUT_GENERAL,
                                               VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
                                               VK_ACCESS_SHADER_READ_BIT);
  raster_layout_ = vk::create_pipeline_layout(device, VK_NULL_HANDLE, VK_SHADER_STAGE_VERTEX_BIT,
                                              sizeof(RasterPush));
  {
    const vk::Unique<VkShaderModule> vert = vk::load_shader(ctx, "shadow.vert");
    const vk::Unique<VkShaderModule> frag = vk::load_shader(ctx, "shadow.frag");
    raster_pipeline_ = vk::create_raster_pipeline(device, vert.get(), frag.get(),
                                                  raster_layout_.get(), render_pass_.get());
  }
  constexpr VkDescriptorType kBuf = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
  // Points, samples, frames, irradiance; the shadow maps; the triangles, the emitters,
  // the unshadowed sums and the noise.
  accumulate_ = vk::ComputePipeline(
      ctx, "direct_light.comp",
      {kBuf, kBuf, kBuf, kBuf, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, kBuf, kBuf, kBuf, kBuf},
      sizeof(ComputePush));
}

void DirectLight::ensure_maps(uint32_t samples) {
  const uint32_t layers = samples * kLayersPerSample;
  if (maps_.layers() >= layers) return;
  const uint32_t res = settings_.shadow_res;
  framebuffers_.clear();
  maps_ = vk::Image(ctx_, kMapFormat, res, res, layers,
                    VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_STORAGE_BIT,
                    VK_IMAGE_ASPECT_COLOR_BIT);
  if (depth_.layers() == 0)
    depth_ = vk::Image(ctx_, VK_FORMAT_D32_SFLOAT, res, res, 1,
                       VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT, VK_IMAGE_ASPECT_DEPTH_BIT);
  for (uint32_t i = 0; i < layers; ++i)
    framebuffers_.push_back(vk::create_framebuffer(
        ctx_.device(), render_pass_.get(), maps_.layer_view(i), depth_.layer_view(0), res, res));
  // The dispatch's descriptor covers every layer, also those a short last batch does
  // not render, so all of them start in the layout the render passes leave behind.
  ctx_.submit_and_wait([&](VkCommandBuffer cmd) {
    vk::to_general(cmd, maps_.handle(), layers, VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT, 0);
  });
}

std::vector<float> DirectLight::irradiance(
    const std::vector<RgGatherPoint>& points, const std::vector<RgLightSample>& samples,
    std::span<const DirectEmitter> emitters,
    const std::function<void(uint32_t, uint32_t)>& progress) {
  device_time_ = {};
  noise_.assign(points.size() * 3, 0.0f);
  if (points.empty() || samples.empty()) return std::vector<float>(points.size() * 3, 0.0f);
  const VkDeviceSize range = ctx_.properties().limits.maxStorageBufferRange;
  if (samples.size() > range / sizeof(RgLightSample) || samples.size() > UINT32_MAX)
    throw Error("direct light: " + std::to_string(samples.size()) +
                " light samples exceed one storage buffer");
  const auto num_samples = static_cast<uint32_t>(samples.size());
  ensure_maps(std::min(batch_, num_samples));

  std::vector<Frame> frames(samples.size());
  for (std::size_t i = 0; i < samples.size(); ++i) frames[i] = make_frame(samples[i], geometry_);
  vk::Buffer sample_buf(ctx_, samples.size() * sizeof(RgLightSample),
                        VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, true);
  sample_buf.upload(samples.data(), sample_buf.size());
  vk::Buffer frame_buf(ctx_, frames.size() * sizeof(Frame), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT,
                       true);
  frame_buf.upload(frames.data(), frame_buf.size());
  if (emitters.size() > range / sizeof(DirectEmitter))
    throw Error("direct light: " + std::to_string(emitters.size()) +
                " emitters exceed one storage buffer");
  const auto num_emitters = static_cast<uint32_t>(emitters.size());
  // A binding needs a buffer even where the pass reads none of it.
  vk::Buffer emitter_buf(ctx_, std::max<std::size_t>(emitters.size(), 1) * sizeof(DirectEmitter),
                         VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, true);
  if (!emitters.empty()) emitter_buf.upload(emitters.data(), emitters.size_bytes());

  vk::PointChunks chunks(ctx_, points, kGroupSize, 2);
  std::vector<vk::Buffer> unshadowed;  // per chunk, a zeroed vec4 per point
  for (const vk::PointChunk& chunk : chunks.chunks()) {
    unshadowed.emplace_back(ctx_, chunk.result.size(), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, true);
    const std::vector<float> zeros(std::size_t{chunk.count} * 4, 0.0f);
    unshadowed.back().upload(zeros.data(), unshadowed.back().size());
  }
  vk::DescriptorPool pool(ctx_.device(),
                          {{&accumulate_.set_layout(), static_cast<uint32_t>(chunks.size())}});
  vk::DescriptorWrites writes;
  for (std::size_t c = 0; c < chunks.size(); ++c) {
    vk::PointChunk& chunk = chunks.chunks()[c];
    chunk.set = pool.allocate(accumulate_.set_layout());
    writes.buffer(chunk.set, 0, chunk.points.handle())
        .buffer(chunk.set, 1, sample_buf.handle())
        .buffer(chunk.set, 2, frame_buf.handle())
        .buffer(chunk.set, 3, chunk.result.handle())
        .storage_image(chunk.set, 4, maps_.array_view())
        .buffer(chunk.set, 5, geometry_.triangles().handle())
        .buffer(chunk.set, 6, emitter_buf.handle())
        .buffer(chunk.set, 7, unshadowed[c].handle())
        .buffer(chunk.set, 8, chunk.noise.handle());
  }
  writes.update(ctx_.device());

  // One submission per batch: a batch already holds many samples' passes, and a
  // bounded command buffer keeps a GPU's watchdog from ever firing on a big scene.
  for (uint32_t first = 0; first < num_samples; first += batch_) {
    const uint32_t count = std::min(batch_, num_samples - first);
    ctx_.submit_and_wait(
        [&](VkCommandBuffer cmd) {
          record_batch(cmd, samples, frames, first, count, num_emitters, chunks);
        },
        "shadow maps + direct light");
    device_time_.add(timer_.seconds());
    if (progress) progress(first + count, num_samples);
  }
  noise_ = chunks.read_noise_rgb();
  return chunks.read_rgb();
}

void DirectLight::record_batch(VkCommandBuffer cmd, const std::vector<RgLightSample>& samples,
                               const std::vector<Frame>& frames, uint32_t first, uint32_t count,
                               uint32_t num_emitters, const vk::PointChunks& chunks) {
  timer_.begin(cmd);
  // The previous batch's accumulation (an earlier submission) is complete and visible
  // before this one reads and adds to it.
  vk::memory_barrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT,
                     VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
                     VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT);

  const uint32_t res = settings_.shadow_res;
  VkClearValue clear{};
  clear.color.uint32[0] = 0;  // no triangle: nothing in the way
  for (uint32_t k = 0; k < count; ++k) {
    const Frame& frame = frames[first + k];
    for (uint32_t layer = 0; layer < kLayersPerSample; ++layer) {
      // Reversed z: depth 0 is infinitely far.
      vk::begin_render_pass(cmd, render_pass_.get(),
                            framebuffers_[k * kLayersPerSample + layer].get(), res, res, clear,
                            0.0f);
      vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, raster_pipeline_.get());
      for (const View& view : kViews) {
        if (view.layer != layer) continue;
        RasterPush push{};
        axis_of(frame, view.right, push.right);
        axis_of(frame, view.up, push.up);
        axis_of(frame, view.forward, push.forward);
        for (int i = 0; i < 3; ++i) push.light[i] = samples[first + k].pos[i];
        push.light[3] = frame.n[3];
        const bool half = view.layer != 0;
        // The whole face's projection, shifted so its top (front) half lands on rows
        // [row0, row0 + res/2); the scissor keeps the rest out.
        const uint32_t row0 = view.lower_half ? res / 2 : 0;
        vk::set_viewport(cmd, res, res, row0, half ? res / 2 : res);
        vkCmdPushConstants(cmd, raster_layout_.get(), VK_SHADER_STAGE_VERTEX_BIT, 0,
                           sizeof(RasterPush), &push);
        geometry_.draw(cmd);
      }
      vkCmdEndRenderPass(cmd);
    }
  }

  chunks.dispatch(cmd, accumulate_, [&](const vk::PointChunk& chunk) {
    const bool last = first + count == samples.size();
    return ComputePush{first, count, chunk.count, res, num_emitters, last ? 1u : 0u};
  });
  timer_.end(cmd);
}

}  // namespace rg
