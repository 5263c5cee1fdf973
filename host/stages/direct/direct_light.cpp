// Shadow-map batches and the accumulate dispatch of DirectLight.
#include "host/stages/direct/direct_light.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "host/base/error.h"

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
  uint32_t first_sample, count, num_points, res;
};
static_assert(sizeof(ComputePush) == 16);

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

// Duff et al. 2017, "Building an orthonormal basis, revisited": continuous everywhere
// but at n.z = -1 exactly, where it still returns a valid frame.
DirectLight::Frame make_frame(const RgLightSample& s, const double bmin[3], const double bmax[3]) {
  double n[3] = {s.normal[0], s.normal[1], s.normal[2]};
  const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
  if (!(len > 0.0)) throw Error("direct light: a light sample has a zero normal");
  for (double& c : n) c /= len;
  const double sign = std::copysign(1.0, n[2]);
  const double a = -1.0 / (sign + n[2]);
  const double b = n[0] * n[1] * a;
  const double t[3] = {1.0 + sign * n[0] * n[0] * a, sign * b, -sign * n[0]};
  const double bt[3] = {b, sign + n[1] * n[1] * a, -n[1]};
  DirectLight::Frame f{};
  for (int i = 0; i < 3; ++i) {
    f.t[i] = static_cast<float>(t[i]);
    f.b[i] = static_cast<float>(bt[i]);
    f.n[i] = static_cast<float>(n[i]);
  }
  // Reversed z keeps relative precision at every distance, so the near plane only
  // has to be small against the scene as seen from the sample: a millionth of the
  // farthest scene point's distance.
  double far = 0.0;
  for (int corner = 0; corner < 8; ++corner) {
    double d2 = 0.0;
    for (int i = 0; i < 3; ++i) {
      const double c = ((corner >> i) & 1) != 0 ? bmax[i] : bmin[i];
      d2 += (c - s.pos[i]) * (c - s.pos[i]);
    }
    far = std::max(far, std::sqrt(d2));
  }
  f.n[3] = static_cast<float>(std::max(far, 1e-30) * 1e-6);
  return f;
}

}  // namespace

struct DirectLight::PointChunk {
  uint32_t first = 0, count = 0;
  vk::Buffer points, irradiance;
  VkDescriptorSet set = VK_NULL_HANDLE;  // freed with the pool
};

DirectLight::DirectLight(vk::Context& ctx, const std::vector<RgTriangle>& tris,
                         DirectLightSettings settings)
    : ctx_(ctx), settings_(settings), timer_(ctx) {
  const VkPhysicalDeviceLimits& limits = ctx.properties().limits;
  const uint32_t res = settings.shadow_res;
  if (res < 2 || res % 2 != 0 || res > limits.maxImageDimension2D ||
      res > limits.maxFramebufferWidth || res > limits.maxFramebufferHeight)
    throw Error("direct light: shadow_res " + std::to_string(res) + " must be even and at most " +
                std::to_string(limits.maxFramebufferWidth));
  const uint64_t per_sample = uint64_t{kLayersPerSample} * res * res * sizeof(float);
  batch_ = static_cast<uint32_t>(std::clamp<uint64_t>(
      settings.max_batch_bytes / per_sample, 1, limits.maxImageArrayLayers / kLayersPerSample));
  if (tris.size() > UINT32_MAX / 3)
    throw Error("direct light: " + std::to_string(tris.size()) + " triangles are too many");
  num_vertices_ = static_cast<uint32_t>(tris.size() * 3);
  for (int a = 0; a < 3; ++a) {
    bounds_min_[a] = HUGE_VAL;
    bounds_max_[a] = -HUGE_VAL;
  }
  for (const RgTriangle& t : tris)
    for (const float* v : {t.v0, t.v1, t.v2})
      for (int a = 0; a < 3; ++a) {
        bounds_min_[a] = std::min(bounds_min_[a], static_cast<double>(v[a]));
        bounds_max_[a] = std::max(bounds_max_[a], static_cast<double>(v[a]));
      }
  vertices_ = vk::upload_triangles(ctx, tris);

  const VkDevice device = ctx.device();
  render_pass_ = vk::create_raster_render_pass(device, kMapFormat, VK_IMAGE_LAYOUT_GENERAL,
                                               VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
                                               VK_ACCESS_SHADER_READ_BIT);
  const VkPushConstantRange raster_range{VK_SHADER_STAGE_VERTEX_BIT, 0, sizeof(RasterPush)};
  VkPipelineLayoutCreateInfo layout_info{};
  layout_info.sType = VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO;
  layout_info.pushConstantRangeCount = 1;
  layout_info.pPushConstantRanges = &raster_range;
  VkPipelineLayout layout = VK_NULL_HANDLE;
  VK_CHECK(vkCreatePipelineLayout(device, &layout_info, nullptr, &layout));
  raster_layout_ = vk::Unique<VkPipelineLayout>(device, layout, vkDestroyPipelineLayout);
  {
    const vk::Unique<VkShaderModule> vert = vk::load_shader(ctx, "shadow.vert");
    const vk::Unique<VkShaderModule> frag = vk::load_shader(ctx, "shadow.frag");
    raster_pipeline_ = vk::create_raster_pipeline(device, vert.get(), frag.get(),
                                                  raster_layout_.get(), render_pass_.get());
  }

  // Points, samples, frames, irradiance; the shadow maps; the triangles.
  VkDescriptorSetLayoutBinding bindings[6]{};
  for (uint32_t i = 0; i < 6; ++i) {
    bindings[i].binding = i;
    bindings[i].descriptorType =
        i != 4 ? VK_DESCRIPTOR_TYPE_STORAGE_BUFFER : VK_DESCRIPTOR_TYPE_STORAGE_IMAGE;
    bindings[i].descriptorCount = 1;
    bindings[i].stageFlags = VK_SHADER_STAGE_COMPUTE_BIT;
  }
  VkDescriptorSetLayoutCreateInfo set_info{};
  set_info.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO;
  set_info.bindingCount = 6;
  set_info.pBindings = bindings;
  VkDescriptorSetLayout set_layout = VK_NULL_HANDLE;
  VK_CHECK(vkCreateDescriptorSetLayout(device, &set_info, nullptr, &set_layout));
  set_layout_ = vk::Unique<VkDescriptorSetLayout>(device, set_layout, vkDestroyDescriptorSetLayout);

  const VkPushConstantRange compute_range{VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof(ComputePush)};
  layout_info.setLayoutCount = 1;
  layout_info.pSetLayouts = &set_layout;
  layout_info.pPushConstantRanges = &compute_range;
  VK_CHECK(vkCreatePipelineLayout(device, &layout_info, nullptr, &layout));
  compute_layout_ = vk::Unique<VkPipelineLayout>(device, layout, vkDestroyPipelineLayout);

  const vk::Unique<VkShaderModule> comp = vk::load_shader(ctx, "direct_light.comp");
  VkComputePipelineCreateInfo pipeline_info{};
  pipeline_info.sType = VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO;
  pipeline_info.stage.sType = VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO;
  pipeline_info.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
  pipeline_info.stage.module = comp.get();
  pipeline_info.stage.pName = "main";
  pipeline_info.layout = compute_layout_.get();
  VkPipeline pipeline = VK_NULL_HANDLE;
  VK_CHECK(vkCreateComputePipelines(device, VK_NULL_HANDLE, 1, &pipeline_info, nullptr, &pipeline));
  compute_pipeline_ = vk::Unique<VkPipeline>(device, pipeline, vkDestroyPipeline);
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
  for (uint32_t i = 0; i < layers; ++i) {
    const VkImageView views[2] = {maps_.layer_view(i), depth_.layer_view(0)};
    VkFramebufferCreateInfo info{};
    info.sType = VK_STRUCTURE_TYPE_FRAMEBUFFER_CREATE_INFO;
    info.renderPass = render_pass_.get();
    info.attachmentCount = 2;
    info.pAttachments = views;
    info.width = res;
    info.height = res;
    info.layers = 1;
    VkFramebuffer framebuffer = VK_NULL_HANDLE;
    VK_CHECK(vkCreateFramebuffer(ctx_.device(), &info, nullptr, &framebuffer));
    framebuffers_.emplace_back(ctx_.device(), framebuffer, vkDestroyFramebuffer);
  }
  // The dispatch's descriptor covers every layer, also those a short last batch does
  // not render, so all of them start in the layout the render passes leave behind.
  ctx_.submit_and_wait([&](VkCommandBuffer cmd) {
    VkImageMemoryBarrier barrier{};
    barrier.sType = VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER;
    barrier.oldLayout = VK_IMAGE_LAYOUT_UNDEFINED;
    barrier.newLayout = VK_IMAGE_LAYOUT_GENERAL;
    barrier.srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    barrier.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    barrier.image = maps_.handle();
    barrier.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, layers};
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT,
                         VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT, 0, 0, nullptr, 0, nullptr,
                         1, &barrier);
  });
}

std::vector<float> DirectLight::irradiance(
    const std::vector<RgGatherPoint>& points, const std::vector<RgLightSample>& samples,
    const std::function<void(uint32_t, uint32_t)>& progress) {
  std::vector<float> out(points.size() * 3, 0.0f);
  device_seconds_ = 0.0;
  if (points.empty() || samples.empty()) return out;
  const VkDeviceSize range = ctx_.properties().limits.maxStorageBufferRange;
  if (samples.size() > range / sizeof(RgLightSample) || samples.size() > UINT32_MAX)
    throw Error("direct light: " + std::to_string(samples.size()) +
                " light samples exceed one storage buffer");
  const auto num_samples = static_cast<uint32_t>(samples.size());
  ensure_maps(std::min(batch_, num_samples));

  std::vector<Frame> frames(samples.size());
  for (std::size_t i = 0; i < samples.size(); ++i)
    frames[i] = make_frame(samples[i], bounds_min_, bounds_max_);
  vk::Buffer sample_buf(ctx_, samples.size() * sizeof(RgLightSample),
                        VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, true);
  sample_buf.upload(samples.data(), sample_buf.size());
  vk::Buffer frame_buf(ctx_, frames.size() * sizeof(Frame), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT,
                       true);
  frame_buf.upload(frames.data(), frame_buf.size());

  // Points beyond one binding's range (2M on lavapipe) go to further chunks, each with
  // its own buffers and descriptor set; every batch dispatches over all of them.
  const std::size_t chunk_points =
      std::min<std::size_t>(range / sizeof(RgGatherPoint), UINT32_MAX / 2) / kGroupSize *
      kGroupSize;
  const std::size_t num_chunks = (points.size() + chunk_points - 1) / chunk_points;
  const auto num_sets = static_cast<uint32_t>(num_chunks);
  const VkDescriptorPoolSize pool_sizes[2] = {{VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 5 * num_sets},
                                              {VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, num_sets}};
  VkDescriptorPoolCreateInfo pool_info{};
  pool_info.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO;
  pool_info.maxSets = num_sets;
  pool_info.poolSizeCount = 2;
  pool_info.pPoolSizes = pool_sizes;
  VkDescriptorPool pool = VK_NULL_HANDLE;
  VK_CHECK(vkCreateDescriptorPool(ctx_.device(), &pool_info, nullptr, &pool));
  const vk::Unique<VkDescriptorPool> pool_owner(ctx_.device(), pool, vkDestroyDescriptorPool);

  std::vector<PointChunk> chunks(num_chunks);
  for (std::size_t c = 0; c < num_chunks; ++c) {
    PointChunk& chunk = chunks[c];
    chunk.first = static_cast<uint32_t>(c * chunk_points);
    chunk.count = static_cast<uint32_t>(std::min(chunk_points, points.size() - chunk.first));
    chunk.points = vk::Buffer(ctx_, VkDeviceSize{chunk.count} * sizeof(RgGatherPoint),
                              VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, true);
    chunk.points.upload(points.data() + chunk.first, chunk.points.size());
    chunk.irradiance = vk::Buffer(ctx_, VkDeviceSize{chunk.count} * 4 * sizeof(float),
                                  VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, true);
    const std::vector<float> zeros(std::size_t{chunk.count} * 4, 0.0f);
    chunk.irradiance.upload(zeros.data(), chunk.irradiance.size());

    const VkDescriptorSetLayout set_layout = set_layout_.get();
    VkDescriptorSetAllocateInfo alloc{};
    alloc.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO;
    alloc.descriptorPool = pool;
    alloc.descriptorSetCount = 1;
    alloc.pSetLayouts = &set_layout;
    VK_CHECK(vkAllocateDescriptorSets(ctx_.device(), &alloc, &chunk.set));
    const VkDescriptorBufferInfo buffers[6] = {{chunk.points.handle(), 0, VK_WHOLE_SIZE},
                                               {sample_buf.handle(), 0, VK_WHOLE_SIZE},
                                               {frame_buf.handle(), 0, VK_WHOLE_SIZE},
                                               {chunk.irradiance.handle(), 0, VK_WHOLE_SIZE},
                                               {},
                                               {vertices_.handle(), 0, VK_WHOLE_SIZE}};
    const VkDescriptorImageInfo image{VK_NULL_HANDLE, maps_.array_view(), VK_IMAGE_LAYOUT_GENERAL};
    VkWriteDescriptorSet writes[6]{};
    for (uint32_t i = 0; i < 6; ++i) {
      writes[i].sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET;
      writes[i].dstSet = chunk.set;
      writes[i].dstBinding = i;
      writes[i].descriptorCount = 1;
      writes[i].descriptorType =
          i != 4 ? VK_DESCRIPTOR_TYPE_STORAGE_BUFFER : VK_DESCRIPTOR_TYPE_STORAGE_IMAGE;
      if (i != 4)
        writes[i].pBufferInfo = &buffers[i];
      else
        writes[i].pImageInfo = &image;
    }
    vkUpdateDescriptorSets(ctx_.device(), 6, writes, 0, nullptr);
  }

  // One submission per batch: a batch already holds many samples' passes, and a
  // bounded command buffer keeps a GPU's watchdog from ever firing on a big scene.
  for (uint32_t first = 0; first < num_samples; first += batch_) {
    const uint32_t count = std::min(batch_, num_samples - first);
    ctx_.submit_and_wait(
        [&](VkCommandBuffer cmd) { record_batch(cmd, samples, frames, first, count, chunks); },
        "shadow maps + direct light");
    device_seconds_ =
        device_seconds_ < 0.0 || timer_.seconds() < 0.0 ? -1.0 : device_seconds_ + timer_.seconds();
    if (progress) progress(first + count, num_samples);
  }

  for (const PointChunk& chunk : chunks) {
    const std::vector<float> e = chunk.irradiance.download<float>();
    for (uint32_t i = 0; i < chunk.count; ++i)
      for (int c = 0; c < 3; ++c)
        out[(std::size_t{chunk.first} + i) * 3 + c] = e[std::size_t{i} * 4 + c];
  }
  return out;
}

void DirectLight::record_batch(VkCommandBuffer cmd, const std::vector<RgLightSample>& samples,
                               const std::vector<Frame>& frames, uint32_t first, uint32_t count,
                               const std::vector<PointChunk>& chunks) {
  timer_.begin(cmd);
  // The previous batch's accumulation (an earlier submission) is complete and visible
  // before this one reads and adds to it.
  VkMemoryBarrier accumulate{};
  accumulate.sType = VK_STRUCTURE_TYPE_MEMORY_BARRIER;
  accumulate.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT;
  accumulate.dstAccessMask = VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT;
  vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
                       VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, 0, 1, &accumulate, 0, nullptr, 0,
                       nullptr);

  const uint32_t res = settings_.shadow_res;
  const VkDeviceSize offset = 0;
  const VkBuffer vb = vertices_.handle();
  VkClearValue clears[2]{};
  clears[0].color.uint32[0] = 0;       // no triangle: nothing in the way
  clears[1].depthStencil = {0.0f, 0};  // reversed z: 0 is infinitely far
  for (uint32_t k = 0; k < count; ++k) {
    const Frame& frame = frames[first + k];
    for (uint32_t layer = 0; layer < kLayersPerSample; ++layer) {
      VkRenderPassBeginInfo begin{};
      begin.sType = VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO;
      begin.renderPass = render_pass_.get();
      begin.framebuffer = framebuffers_[k * kLayersPerSample + layer].get();
      begin.renderArea = {{0, 0}, {res, res}};
      begin.clearValueCount = 2;
      begin.pClearValues = clears;
      vkCmdBeginRenderPass(cmd, &begin, VK_SUBPASS_CONTENTS_INLINE);
      vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, raster_pipeline_.get());
      vkCmdBindVertexBuffers(cmd, 0, 1, &vb, &offset);
      for (const View& view : kViews) {
        if (view.layer != layer) continue;
        RasterPush push{};
        axis_of(frame, view.right, push.right);
        axis_of(frame, view.up, push.up);
        axis_of(frame, view.forward, push.forward);
        for (int i = 0; i < 3; ++i) push.light[i] = samples[first + k].pos[i];
        push.light[3] = frame.n[3];
        const bool half = view.layer != 0;
        const uint32_t row0 = view.lower_half ? res / 2 : 0;
        // The whole face's projection, shifted so its top (front) half lands on rows
        // [row0, row0 + res/2); the scissor keeps the rest out.
        const VkViewport viewport{
            0.0f, static_cast<float>(row0), static_cast<float>(res), static_cast<float>(res), 0.0f,
            1.0f};
        const VkRect2D scissor{{0, static_cast<int32_t>(row0)}, {res, half ? res / 2 : res}};
        vkCmdSetViewport(cmd, 0, 1, &viewport);
        vkCmdSetScissor(cmd, 0, 1, &scissor);
        vkCmdPushConstants(cmd, raster_layout_.get(), VK_SHADER_STAGE_VERTEX_BIT, 0,
                           sizeof(RasterPush), &push);
        vkCmdDraw(cmd, num_vertices_, 1, 0, 0);
      }
      vkCmdEndRenderPass(cmd);
    }
  }

  vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, compute_pipeline_.get());
  for (const PointChunk& chunk : chunks) {
    const ComputePush push{first, count, chunk.count, res};
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, compute_layout_.get(), 0, 1,
                            &chunk.set, 0, nullptr);
    vkCmdPushConstants(cmd, compute_layout_.get(), VK_SHADER_STAGE_COMPUTE_BIT, 0,
                       sizeof(ComputePush), &push);
    vkCmdDispatch(cmd, (chunk.count + kGroupSize - 1) / kGroupSize, 1, 1);
  }
  timer_.end(cmd);
}

}  // namespace rg
