// Direction frames, the batches of list / peel passes and the resolve dispatches of
// FinalGather.
#include "host/stages/gather/final_gather.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "host/base/error.h"

namespace rg {

// A direction's view: (right, up, forward = w) and the texel grid, exactly the floats
// gather_ortho.vert projects with and gather_resolve.comp looks points up with.
struct FinalGather::Frame {
  float right[4];    // w: u of the centre (texels), jitter included
  float up[4];       // w: v of the centre
  float forward[4];  // w: depth per unit length (0.25 / radius)
  float centre[4];   // w: texels per unit length
};
static_assert(sizeof(FinalGather::Frame) == 64);

namespace {

constexpr uint32_t kGroupSize = 64;  // gather_resolve.comp's local_size_x
constexpr uint32_t kModeLists = 0, kModePeelMerge = 1, kModePeelShade = 2;
constexpr VkDeviceSize kNodeBytes = 8;  // uvec2 (triangle, next)
constexpr VkFormat kKeyFormat = VK_FORMAT_R32G32_UINT;
constexpr uint32_t kCounterSlots = 2;  // [0] nodes allocated, [1] longest list; then per layer

// The ray origin moves this many texels off the point's surface along its normal. Any
// offset above float rounding puts x' in front of its own plane (lambda < 0 for it: no
// self-hit); one texel also lifts it over a neighbour's plane rising past a convex edge
// at up to 45 degrees within the texel the lookup sees (the neighbour shares x's texel
// only within about a texel of the edge), the same argument as direct_light.comp's
// normal offset. It stays in units of the texel, so it is the same at any scale; the
// price is light leaking through gaps thinner than a texel.
constexpr float kNormalOffsetTexels = 1.0f;

struct RasterPush {
  FinalGather::Frame frame;
  uint32_t misc[4];  // layer, node capacity, first peel layer, res
};
static_assert(sizeof(RasterPush) == 80);

struct ComputePush {
  uint32_t mode, first_dir, count, num_points, layer, capacity, res;
  float weight, offset, texel;
};
static_assert(sizeof(ComputePush) == 40);

struct Shade {
  float albedo[4];
  uint32_t lattice[4];  // first sample, level, first back-face sample (or kNoBack)
};
static_assert(sizeof(Shade) == 32);

// A device-local storage buffer holding `bytes` of `data`, through a staging copy.
vk::Buffer device_buffer(vk::Context& ctx, const void* data, VkDeviceSize bytes) {
  vk::Buffer staging(ctx, bytes, VK_BUFFER_USAGE_TRANSFER_SRC_BIT, true);
  staging.upload(data, bytes);
  vk::Buffer out(ctx, bytes, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                 false);
  ctx.submit_and_wait([&](VkCommandBuffer cmd) {
    const VkBufferCopy region{0, 0, bytes};
    vkCmdCopyBuffer(cmd, staging.handle(), out.handle(), 1, &region);
    VkMemoryBarrier barrier{};
    barrier.sType = VK_STRUCTURE_TYPE_MEMORY_BARRIER;
    barrier.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
    barrier.dstAccessMask = VK_ACCESS_SHADER_READ_BIT;
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
                         0, 1, &barrier, 0, nullptr, 0, nullptr);
  });
  return out;
}

// Every earlier command's writes before every later command's reads and writes: the
// start of a batch (an earlier submission's resolve and this one's clears).
void full_barrier(VkCommandBuffer cmd) {
  VkMemoryBarrier barrier{};
  barrier.sType = VK_STRUCTURE_TYPE_MEMORY_BARRIER;
  barrier.srcAccessMask = VK_ACCESS_MEMORY_WRITE_BIT;
  barrier.dstAccessMask = VK_ACCESS_MEMORY_READ_BIT | VK_ACCESS_MEMORY_WRITE_BIT;
  vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_ALL_COMMANDS_BIT, VK_PIPELINE_STAGE_ALL_COMMANDS_BIT,
                       0, 1, &barrier, 0, nullptr, 0, nullptr);
}

void memory_barrier(VkCommandBuffer cmd, VkPipelineStageFlags src, VkAccessFlags src_access,
                    VkPipelineStageFlags dst, VkAccessFlags dst_access) {
  VkMemoryBarrier barrier{};
  barrier.sType = VK_STRUCTURE_TYPE_MEMORY_BARRIER;
  barrier.srcAccessMask = src_access;
  barrier.dstAccessMask = dst_access;
  vkCmdPipelineBarrier(cmd, src, dst, 0, 1, &barrier, 0, nullptr, 0, nullptr);
}

vk::Unique<VkDescriptorSetLayout> make_set_layout(VkDevice device,
                                                  const std::vector<VkDescriptorType>& types,
                                                  VkShaderStageFlags stages) {
  std::vector<VkDescriptorSetLayoutBinding> bindings(types.size());
  for (uint32_t i = 0; i < types.size(); ++i) {
    bindings[i].binding = i;
    bindings[i].descriptorType = types[i];
    bindings[i].descriptorCount = 1;
    bindings[i].stageFlags = stages;
  }
  VkDescriptorSetLayoutCreateInfo info{};
  info.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO;
  info.bindingCount = static_cast<uint32_t>(bindings.size());
  info.pBindings = bindings.data();
  VkDescriptorSetLayout layout = VK_NULL_HANDLE;
  VK_CHECK(vkCreateDescriptorSetLayout(device, &info, nullptr, &layout));
  return vk::Unique<VkDescriptorSetLayout>(device, layout, vkDestroyDescriptorSetLayout);
}

vk::Unique<VkPipelineLayout> make_pipeline_layout(VkDevice device, VkDescriptorSetLayout set,
                                                  VkShaderStageFlags stages, uint32_t push_bytes) {
  const VkPushConstantRange range{stages, 0, push_bytes};
  VkPipelineLayoutCreateInfo info{};
  info.sType = VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO;
  info.setLayoutCount = 1;
  info.pSetLayouts = &set;
  info.pushConstantRangeCount = 1;
  info.pPushConstantRanges = &range;
  VkPipelineLayout layout = VK_NULL_HANDLE;
  VK_CHECK(vkCreatePipelineLayout(device, &info, nullptr, &layout));
  return vk::Unique<VkPipelineLayout>(device, layout, vkDestroyPipelineLayout);
}

VkDescriptorSet allocate_set(VkDevice device, VkDescriptorPool pool, VkDescriptorSetLayout layout) {
  VkDescriptorSetAllocateInfo alloc{};
  alloc.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO;
  alloc.descriptorPool = pool;
  alloc.descriptorSetCount = 1;
  alloc.pSetLayouts = &layout;
  VkDescriptorSet set = VK_NULL_HANDLE;
  VK_CHECK(vkAllocateDescriptorSets(device, &alloc, &set));
  return set;
}

// One descriptor write: a whole buffer, or an image view in GENERAL layout.
VkWriteDescriptorSet write_of(VkDescriptorSet set, uint32_t binding, VkDescriptorType type,
                              const VkDescriptorBufferInfo* buffer,
                              const VkDescriptorImageInfo* image) {
  VkWriteDescriptorSet w{};
  w.sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET;
  w.dstSet = set;
  w.dstBinding = binding;
  w.descriptorCount = 1;
  w.descriptorType = type;
  w.pBufferInfo = buffer;
  w.pImageInfo = image;
  return w;
}

// Duff et al. 2017, "Building an orthonormal basis, revisited" (as direct_light.cpp).
void basis(const double n[3], double t[3], double b[3]) {
  const double sign = std::copysign(1.0, n[2]);
  const double a = -1.0 / (sign + n[2]);
  const double c = n[0] * n[1] * a;
  t[0] = 1.0 + sign * n[0] * n[0] * a;
  t[1] = sign * c;
  t[2] = -sign * n[0];
  b[0] = c;
  b[1] = sign + n[1] * n[1] * a;
  b[2] = -n[1];
}

}  // namespace

struct FinalGather::PointChunk {
  uint32_t first = 0, count = 0;
  vk::Buffer points, irradiance, state;
  VkDescriptorSet set = VK_NULL_HANDLE;  // freed with the call's pool
};

// What one irradiance() call shares between its batches.
struct FinalGather::Call {
  std::vector<Frame> frames;
  float weight = 0.0f;
  std::vector<PointChunk> chunks;
  vk::Buffer frame_buf, nodes;
  uint32_t capacity = 0;  // nodes
  VkDescriptorSet fill_set = VK_NULL_HANDLE, peel_sets[2] = {VK_NULL_HANDLE, VK_NULL_HANDLE};
};

FinalGather::FinalGather(vk::Context& ctx, const std::vector<RgTriangle>& tris,
                         const IrradianceLattice& lattice, const std::vector<float>& albedo,
                         FinalGatherSettings settings)
    : ctx_(ctx), settings_(settings), timer_(ctx) {
  const VkPhysicalDeviceLimits& limits = ctx.properties().limits;
  const uint32_t res = settings.res;
  if (res < 2 || res > limits.maxImageDimension2D || res > limits.maxFramebufferWidth ||
      res > limits.maxFramebufferHeight)
    throw Error("final gather: res " + std::to_string(res) + " must be in [2, " +
                std::to_string(std::min(limits.maxFramebufferWidth, limits.maxImageDimension2D)) +
                "]");
  if (!ctx.enabled_features().fragmentStoresAndAtomics)
    throw Error("final gather: the Vulkan device has no fragmentStoresAndAtomics");
  if (tris.empty()) throw Error("final gather: the scene has no triangles");
  // The resolve shader keeps two flags above the triangle index (gather_resolve.comp).
  if (tris.size() >= (1u << 30) - 1)
    throw Error("final gather: " + std::to_string(tris.size()) + " triangles are too many");
  if (lattice.tri_first.size() != tris.size() || lattice.tri_level.size() != tris.size() ||
      albedo.size() != 3 * tris.size())
    throw Error("internal error: final gather: lattice or albedo not one per triangle");
  batch_max_ = std::clamp<uint32_t>(settings.max_directions_per_batch, 1,
                                    std::min<uint32_t>(limits.maxImageArrayLayers, 1024));
  num_vertices_ = static_cast<uint32_t>(tris.size() * 3);

  // The bounding sphere: the box's centre and half diagonal.
  double lo[3] = {HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi[3] = {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
  for (const RgTriangle& t : tris)
    for (const float* v : {t.v0, t.v1, t.v2})
      for (int a = 0; a < 3; ++a) {
        lo[a] = std::min(lo[a], static_cast<double>(v[a]));
        hi[a] = std::max(hi[a], static_cast<double>(v[a]));
      }
  double r2 = 0.0;
  for (int a = 0; a < 3; ++a) {
    centre_[a] = static_cast<float>(0.5 * (lo[a] + hi[a]));
    r2 += 0.25 * (hi[a] - lo[a]) * (hi[a] - lo[a]);
  }
  // A little margin: float centre and rounding must not put a vertex outside.
  const double radius = std::sqrt(r2) * (1.0 + 1e-5);
  if (!(radius > 0.0) || !std::isfinite(radius))
    throw Error("final gather: the scene's bounds are empty or not finite");
  radius_ = static_cast<float>(radius);
  // The sphere's diameter spans res - 1 texels, so any jitter in [0, 1) keeps it inside.
  texels_per_unit_ = static_cast<float>((res - 1) / (2.0 * radius));
  normal_offset_ = static_cast<float>(kNormalOffsetTexels * 2.0 * radius / (res - 1));

  // The triangles whose edges are also drawn as lines: those with an edge of two texels
  // or more. A small triangle seen edge-on is covered by its neighbours; a large one
  // (a wall) is the surface a grazing ray would otherwise pass. Runs of consecutive
  // triangles, so each run is one draw and gl_VertexIndex still names the triangle.
  {
    const double min_edge = 2.0 / texels_per_unit_;
    for (std::size_t t = 0; t < tris.size(); ++t) {
      const float* v[3] = {tris[t].v0, tris[t].v1, tris[t].v2};
      double longest = 0.0;
      for (int e = 0; e < 3; ++e) {
        double l2 = 0.0;
        for (int a = 0; a < 3; ++a) {
          const double d = static_cast<double>(v[(e + 1) % 3][a]) - v[e][a];
          l2 += d * d;
        }
        longest = std::max(longest, std::sqrt(l2));
      }
      if (longest < min_edge) continue;
      const auto ti = static_cast<uint32_t>(t);
      if (!line_runs_.empty() && line_runs_.back().first + line_runs_.back().second == ti)
        ++line_runs_.back().second;
      else
        line_runs_.push_back({ti, 1u});
    }
  }

  vertices_ = vk::upload_triangles(ctx, tris);
  std::vector<Shade> shades(tris.size());
  for (std::size_t t = 0; t < tris.size(); ++t) {
    Shade& s = shades[t];
    for (int c = 0; c < 3; ++c) s.albedo[c] = albedo[3 * t + c];
    s.lattice[0] = lattice.tri_first[t];
    s.lattice[1] = lattice.tri_level[t];
    s.lattice[2] =
        t < lattice.tri_back_first.size() ? lattice.tri_back_first[t] : IrradianceLattice::kNoBack;
    const uint64_t n = lattice.tri_level[t];
    for (const uint32_t first : {s.lattice[0], s.lattice[2]})
      if (n > 0 && first != IrradianceLattice::kNoBack &&
          (uint64_t{first} + (n + 1) * (n + 2) / 2) * 3 > lattice.irradiance.size())
        throw Error("internal error: final gather: triangle " + std::to_string(t) +
                    "'s lattice samples lie outside the irradiance array");
  }
  shades_ = device_buffer(ctx, shades.data(), shades.size() * sizeof(Shade));
  const VkDeviceSize range = limits.maxStorageBufferRange;
  const VkDeviceSize lattice_bytes = lattice.irradiance.size() * sizeof(float);
  if (lattice_bytes > range)
    throw Error("final gather: the irradiance lattice (" + std::to_string(lattice.samples()) +
                " samples, " + std::to_string(lattice_bytes >> 20) +
                " MiB) exceeds one storage buffer (" + std::to_string(range >> 20) +
                " MiB); use a coarser lattice spacing");
  const float zero4[4] = {0, 0, 0, 0};
  lattice_ = lattice_bytes > 0 ? device_buffer(ctx, lattice.irradiance.data(), lattice_bytes)
                               : device_buffer(ctx, zero4, sizeof(zero4));
  counters_ =
      vk::Buffer(ctx, (kCounterSlots + batch_max_) * sizeof(uint32_t),
                 VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT, true);
  dummy_ = vk::Buffer(ctx, 16, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, true);
  dummy_.upload(zero4, sizeof(zero4));

  const VkDevice device = ctx.device();
  render_pass_ = vk::create_raster_render_pass(
      device, kKeyFormat, VK_IMAGE_LAYOUT_GENERAL,
      VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT | VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
      VK_ACCESS_SHADER_READ_BIT);
  VkSamplerCreateInfo sampler_info{};
  sampler_info.sType = VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO;
  sampler_info.magFilter = VK_FILTER_NEAREST;
  sampler_info.minFilter = VK_FILTER_NEAREST;
  sampler_info.mipmapMode = VK_SAMPLER_MIPMAP_MODE_NEAREST;
  sampler_info.addressModeU = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
  sampler_info.addressModeV = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
  sampler_info.addressModeW = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
  VkSampler sampler = VK_NULL_HANDLE;
  VK_CHECK(vkCreateSampler(device, &sampler_info, nullptr, &sampler));
  sampler_ = vk::Unique<VkSampler>(device, sampler, vkDestroySampler);

  constexpr VkDescriptorType kBuf = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
  constexpr VkDescriptorType kImg = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE;
  constexpr VkDescriptorType kTex = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
  const VkShaderStageFlags raster_stages =
      VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT;
  fill_set_layout_ = make_set_layout(device, {kImg, kBuf, kBuf}, VK_SHADER_STAGE_FRAGMENT_BIT);
  peel_set_layout_ = make_set_layout(device, {kTex}, VK_SHADER_STAGE_FRAGMENT_BIT);
  compute_set_layout_ =
      make_set_layout(device, {kBuf, kBuf, kBuf, kBuf, kBuf, kBuf, kBuf, kImg, kTex, kBuf, kBuf},
                      VK_SHADER_STAGE_COMPUTE_BIT);
  fill_layout_ =
      make_pipeline_layout(device, fill_set_layout_.get(), raster_stages, sizeof(RasterPush));
  peel_layout_ =
      make_pipeline_layout(device, peel_set_layout_.get(), raster_stages, sizeof(RasterPush));
  compute_layout_ = make_pipeline_layout(device, compute_set_layout_.get(),
                                         VK_SHADER_STAGE_COMPUTE_BIT, sizeof(ComputePush));
  {
    const vk::Unique<VkShaderModule> vert = vk::load_shader(ctx, "gather_ortho.vert");
    const vk::Unique<VkShaderModule> list = vk::load_shader(ctx, "gather_list.frag");
    const vk::Unique<VkShaderModule> count = vk::load_shader(ctx, "gather_count.frag");
    const vk::Unique<VkShaderModule> peel = vk::load_shader(ctx, "gather_peel.frag");
    // Every fragment counts: no depth test, and nothing is written but by the shader.
    const vk::RasterState all_fragments{.depth_test = false,
                                        .depth_write = false,
                                        .depth_compare = VK_COMPARE_OP_ALWAYS,
                                        .color_write_mask = 0};
    list_pipeline_ = vk::create_raster_pipeline(device, vert.get(), list.get(), fill_layout_.get(),
                                                render_pass_.get(), all_fragments);
    count_pipeline_ = vk::create_raster_pipeline(
        device, vert.get(), count.get(), fill_layout_.get(), render_pass_.get(), all_fragments);
    const vk::RasterState peel_state{
        .depth_compare = VK_COMPARE_OP_GREATER_OR_EQUAL,
        .color_write_mask = VK_COLOR_COMPONENT_R_BIT | VK_COLOR_COMPONENT_G_BIT};
    peel_pipeline_ = vk::create_raster_pipeline(device, vert.get(), peel.get(), peel_layout_.get(),
                                                render_pass_.get(), peel_state);
    // The same passes once more over the triangles' edges, as lines: a triangle seen
    // edge-on covers no texel centre, and a ray meeting it at a grazing angle would
    // find only what lies behind it (out of a sealed room). Its edges' lines put it in
    // the texels it crosses. Without fillModeNonSolid the edges are not drawn.
    if (ctx.enabled_features().fillModeNonSolid) {
      vk::RasterState lines = all_fragments;
      lines.polygon_mode = VK_POLYGON_MODE_LINE;
      list_lines_ = vk::create_raster_pipeline(device, vert.get(), list.get(), fill_layout_.get(),
                                               render_pass_.get(), lines);
      count_lines_ = vk::create_raster_pipeline(device, vert.get(), count.get(), fill_layout_.get(),
                                                render_pass_.get(), lines);
      vk::RasterState peel_lines = peel_state;
      peel_lines.polygon_mode = VK_POLYGON_MODE_LINE;
      peel_lines_ = vk::create_raster_pipeline(device, vert.get(), peel.get(), peel_layout_.get(),
                                               render_pass_.get(), peel_lines);
    }
  }
  const vk::Unique<VkShaderModule> comp = vk::load_shader(ctx, "gather_resolve.comp");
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

  heads_ = vk::Image(ctx, VK_FORMAT_R32_UINT, res, res, batch_max_,
                     VK_IMAGE_USAGE_STORAGE_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT,
                     VK_IMAGE_ASPECT_COLOR_BIT);
  keys_ = vk::Image(ctx, kKeyFormat, res, res, 2,
                    VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_SAMPLED_BIT,
                    VK_IMAGE_ASPECT_COLOR_BIT);
  depth_ = vk::Image(ctx, VK_FORMAT_D32_SFLOAT, res, res, 1,
                     VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT, VK_IMAGE_ASPECT_DEPTH_BIT);
  for (uint32_t i = 0; i < 2; ++i) {
    const VkImageView views[2] = {keys_.layer_view(i), depth_.layer_view(0)};
    VkFramebufferCreateInfo info{};
    info.sType = VK_STRUCTURE_TYPE_FRAMEBUFFER_CREATE_INFO;
    info.renderPass = render_pass_.get();
    info.attachmentCount = 2;
    info.pAttachments = views;
    info.width = res;
    info.height = res;
    info.layers = 1;
    VkFramebuffer framebuffer = VK_NULL_HANDLE;
    VK_CHECK(vkCreateFramebuffer(device, &info, nullptr, &framebuffer));
    framebuffers_[i] = vk::Unique<VkFramebuffer>(device, framebuffer, vkDestroyFramebuffer);
  }
  // The descriptors name every layer in GENERAL from the start, also those a pass has
  // not written yet (the render passes leave theirs in GENERAL too).
  ctx.submit_and_wait([&](VkCommandBuffer cmd) {
    VkImageMemoryBarrier barriers[2]{};
    for (int i = 0; i < 2; ++i) {
      barriers[i].sType = VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER;
      barriers[i].oldLayout = VK_IMAGE_LAYOUT_UNDEFINED;
      barriers[i].newLayout = VK_IMAGE_LAYOUT_GENERAL;
      barriers[i].srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
      barriers[i].dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
      barriers[i].dstAccessMask = VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_TRANSFER_WRITE_BIT;
    }
    barriers[0].image = heads_.handle();
    barriers[0].subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, batch_max_};
    barriers[1].image = keys_.handle();
    barriers[1].subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 2};
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT,
                         VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT |
                             VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT,
                         0, 0, nullptr, 0, nullptr, 2, barriers);
  });
}

void FinalGather::add_device_time() {
  const double s = timer_.seconds();
  device_seconds_ = device_seconds_ < 0.0 || s < 0.0 ? -1.0 : device_seconds_ + s;
}

std::vector<float> FinalGather::irradiance(
    const std::vector<RgGatherPoint>& points, const std::vector<GatherDirection>& directions,
    const std::function<void(uint32_t, uint32_t)>& progress) {
  std::vector<float> out(points.size() * 3, 0.0f);
  device_seconds_ = 0.0;
  peak_bytes_ = 0;
  layers_ = 0;
  overflows_ = 0;
  if (points.empty() || directions.empty()) return out;
  const VkDevice device = ctx_.device();
  const VkDeviceSize range = ctx_.properties().limits.maxStorageBufferRange;
  if (directions.size() > range / sizeof(Frame) || directions.size() > UINT32_MAX)
    throw Error("final gather: " + std::to_string(directions.size()) +
                " directions exceed one storage buffer");
  const auto num_dirs = static_cast<uint32_t>(directions.size());
  const bool lists = settings_.method == GatherMethod::lists;
  const uint32_t res = settings_.res;

  Call call;
  call.weight = static_cast<float>(4.0 / static_cast<double>(num_dirs));
  call.frames.resize(num_dirs);
  for (uint32_t d = 0; d < num_dirs; ++d) {
    const GatherDirection& g = directions[d];
    double w[3] = {g.dir[0], g.dir[1], g.dir[2]};
    const double len = std::sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
    if (!(len > 0.0) || !std::isfinite(len))
      throw Error("final gather: direction " + std::to_string(d) + " is zero or not finite");
    for (double& c : w) c /= len;
    double t[3], b[3];
    basis(w, t, b);
    const double jx = g.jitter[0] - std::floor(g.jitter[0]);
    const double jy = g.jitter[1] - std::floor(g.jitter[1]);
    Frame& f = call.frames[d];
    for (int a = 0; a < 3; ++a) {
      f.right[a] = static_cast<float>(t[a]);
      f.up[a] = static_cast<float>(b[a]);
      f.forward[a] = static_cast<float>(w[a]);
      f.centre[a] = centre_[a];
    }
    const double half = 0.5 * (res - 1);  // the centre's texel coordinate, before jitter
    f.right[3] = static_cast<float>(half + jx);
    f.up[3] = static_cast<float>(half + jy);
    f.forward[3] = 0.25f / radius_;
    f.centre[3] = texels_per_unit_;
  }
  call.frame_buf = vk::Buffer(ctx_, call.frames.size() * sizeof(Frame),
                              VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, true);
  call.frame_buf.upload(call.frames.data(), call.frame_buf.size());

  if (lists) {
    call.capacity = static_cast<uint32_t>(
        std::clamp<uint64_t>(settings_.max_list_bytes / kNodeBytes, 1,
                             std::min<uint64_t>(range / kNodeBytes, UINT32_MAX - 1)));
    call.nodes = vk::Buffer(ctx_, VkDeviceSize{call.capacity} * kNodeBytes,
                            VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, false);
  }
  const VkBuffer nodes = lists ? call.nodes.handle() : dummy_.handle();

  // Points beyond one binding's range (2M on lavapipe) go to further chunks, each with
  // its own buffers and descriptor set; every batch dispatches over all of them.
  const std::size_t chunk_points =
      std::min<std::size_t>(range / sizeof(RgGatherPoint), UINT32_MAX / 2) / kGroupSize *
      kGroupSize;
  const std::size_t num_chunks = (points.size() + chunk_points - 1) / chunk_points;
  const auto num_sets = static_cast<uint32_t>(num_chunks + 3);
  const VkDescriptorPoolSize pool_sizes[3] = {
      {VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 9 * num_sets},
      {VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, num_sets},
      {VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, num_sets}};
  VkDescriptorPoolCreateInfo pool_info{};
  pool_info.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO;
  pool_info.maxSets = num_sets;
  pool_info.poolSizeCount = 3;
  pool_info.pPoolSizes = pool_sizes;
  VkDescriptorPool pool = VK_NULL_HANDLE;
  VK_CHECK(vkCreateDescriptorPool(device, &pool_info, nullptr, &pool));
  const vk::Unique<VkDescriptorPool> pool_owner(device, pool, vkDestroyDescriptorPool);

  const VkDescriptorImageInfo heads_info{VK_NULL_HANDLE, heads_.array_view(),
                                         VK_IMAGE_LAYOUT_GENERAL};
  const VkDescriptorImageInfo keys_info{sampler_.get(), keys_.array_view(),
                                        VK_IMAGE_LAYOUT_GENERAL};
  const VkDescriptorBufferInfo counters_info{counters_.handle(), 0, VK_WHOLE_SIZE};
  const VkDescriptorBufferInfo nodes_info{nodes, 0, VK_WHOLE_SIZE};
  {
    call.fill_set = allocate_set(device, pool, fill_set_layout_.get());
    const VkWriteDescriptorSet writes[3] = {
        write_of(call.fill_set, 0, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, nullptr, &heads_info),
        write_of(call.fill_set, 1, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, &nodes_info, nullptr),
        write_of(call.fill_set, 2, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, &counters_info, nullptr)};
    vkUpdateDescriptorSets(device, 3, writes, 0, nullptr);
    for (uint32_t i = 0; i < 2; ++i) {
      call.peel_sets[i] = allocate_set(device, pool, peel_set_layout_.get());
      const VkDescriptorImageInfo layer{sampler_.get(), keys_.layer_view(i),
                                        VK_IMAGE_LAYOUT_GENERAL};
      const VkWriteDescriptorSet w = write_of(
          call.peel_sets[i], 0, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, nullptr, &layer);
      vkUpdateDescriptorSets(device, 1, &w, 0, nullptr);
    }
  }
  call.chunks.resize(num_chunks);
  for (std::size_t c = 0; c < num_chunks; ++c) {
    PointChunk& chunk = call.chunks[c];
    chunk.first = static_cast<uint32_t>(c * chunk_points);
    chunk.count = static_cast<uint32_t>(std::min(chunk_points, points.size() - chunk.first));
    chunk.points = vk::Buffer(ctx_, VkDeviceSize{chunk.count} * sizeof(RgGatherPoint),
                              VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, true);
    chunk.points.upload(points.data() + chunk.first, chunk.points.size());
    chunk.irradiance = vk::Buffer(ctx_, VkDeviceSize{chunk.count} * 4 * sizeof(float),
                                  VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, true);
    const std::vector<float> zeros(std::size_t{chunk.count} * 4, 0.0f);
    chunk.irradiance.upload(zeros.data(), chunk.irradiance.size());
    if (!lists) {
      // (lambda = +inf, no triangle): the peel shade pass leaves it so again.
      // Two of them: x's texel and the fallback (gather_resolve.comp).
      chunk.state = vk::Buffer(ctx_, VkDeviceSize{chunk.count} * 4 * sizeof(uint32_t),
                               VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, true);
      std::vector<uint32_t> empty(std::size_t{chunk.count} * 4, 0u);
      for (std::size_t i = 0; i < empty.size(); i += 2) empty[i] = 0x7f800000u;
      chunk.state.upload(empty.data(), chunk.state.size());
    }
    chunk.set = allocate_set(device, pool, compute_set_layout_.get());
    const VkDescriptorBufferInfo buffers[11] = {
        {chunk.points.handle(), 0, VK_WHOLE_SIZE},
        {chunk.irradiance.handle(), 0, VK_WHOLE_SIZE},
        {lists ? dummy_.handle() : chunk.state.handle(), 0, VK_WHOLE_SIZE},
        {vertices_.handle(), 0, VK_WHOLE_SIZE},
        {shades_.handle(), 0, VK_WHOLE_SIZE},
        {lattice_.handle(), 0, VK_WHOLE_SIZE},
        {call.frame_buf.handle(), 0, VK_WHOLE_SIZE},
        {},
        {},
        nodes_info,
        counters_info};
    VkWriteDescriptorSet writes[11];
    for (uint32_t i = 0; i < 11; ++i)
      writes[i] = write_of(chunk.set, i, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, &buffers[i], nullptr);
    writes[7] = write_of(chunk.set, 7, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, nullptr, &heads_info);
    writes[8] =
        write_of(chunk.set, 8, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, nullptr, &keys_info);
    vkUpdateDescriptorSets(device, 11, writes, 0, nullptr);
  }

  auto* counters = static_cast<uint32_t*>(counters_.mapped());
  std::fill(counters, counters + kCounterSlots + batch_max_, 0u);
  const uint64_t head_bytes = uint64_t{res} * res * sizeof(uint32_t);
  const uint64_t key_bytes = uint64_t{res} * res * 2 * sizeof(uint32_t);
  if (lists) {
    // A batch's directions share the node buffer; the batch size follows the fragments
    // per direction seen so far, with a quarter's margin.
    uint32_t batch = std::min<uint32_t>(batch_max_, 2);
    uint64_t most_nodes = 0;
    uint32_t first = 0;
    while (first < num_dirs) {
      const uint32_t count = std::min(batch, num_dirs - first);
      ctx_.submit_and_wait([&](VkCommandBuffer cmd) { record_lists(cmd, call, first, count); },
                           "gather: fragment lists");
      add_device_time();
      const uint64_t used = counters[0];
      peak_bytes_ = std::max(
          peak_bytes_, head_bytes * count + std::min<uint64_t>(used, call.capacity) * kNodeBytes);
      if (used > call.capacity) {
        // Overflow: the resolve skipped this batch (gather_resolve.comp), so it runs
        // again, with fewer directions or, for one direction, a larger node buffer.
        ++overflows_;
        if (count > 1) {
          batch = std::max<uint32_t>(
              1, std::min<uint32_t>(
                     count - 1,
                     static_cast<uint32_t>(uint64_t{count} * call.capacity * 4 / 5 / used)));
        } else {
          const uint64_t need = used + used / 8 + 1;
          if (need > range / kNodeBytes || need >= UINT32_MAX)
            throw Error("final gather: one direction has " + std::to_string(used) +
                        " fragments, more than one storage buffer holds (" +
                        std::to_string(range / kNodeBytes) + "); lower the gather res");
          call.capacity = static_cast<uint32_t>(need);
          call.nodes = vk::Buffer(ctx_, VkDeviceSize{call.capacity} * kNodeBytes,
                                  VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, false);
          const VkDescriptorBufferInfo grown{call.nodes.handle(), 0, VK_WHOLE_SIZE};
          std::vector<VkWriteDescriptorSet> writes{
              write_of(call.fill_set, 1, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, &grown, nullptr)};
          for (const PointChunk& chunk : call.chunks)
            writes.push_back(
                write_of(chunk.set, 9, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, &grown, nullptr));
          vkUpdateDescriptorSets(device, static_cast<uint32_t>(writes.size()), writes.data(), 0,
                                 nullptr);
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
  } else {
    uint64_t state_bytes = 0;
    for (const PointChunk& chunk : call.chunks) state_bytes += chunk.state.size();
    const uint64_t fixed = 2 * key_bytes + head_bytes + state_bytes;  // keys, depth, state
    for (uint32_t first = 0; first < num_dirs; first += batch_max_) {
      const uint32_t count = std::min(batch_max_, num_dirs - first);
      // The depth complexity of each direction: the layers to peel.
      ctx_.submit_and_wait([&](VkCommandBuffer cmd) { record_count(cmd, call, first, count); },
                           "gather: depth complexity");
      add_device_time();
      const std::vector<uint32_t> layers(counters + kCounterSlots,
                                         counters + kCounterSlots + count);
      for (uint32_t l : layers) layers_ = std::max(layers_, l);
      peak_bytes_ = std::max(peak_bytes_, fixed + head_bytes * count);
      ctx_.submit_and_wait(
          [&](VkCommandBuffer cmd) { record_peel(cmd, call, first, count, layers); },
          "gather: depth peeling");
      add_device_time();
      if (progress) progress(first + count, num_dirs);
    }
  }

  for (const PointChunk& chunk : call.chunks) {
    const std::vector<float> e = chunk.irradiance.download<float>();
    for (uint32_t i = 0; i < chunk.count; ++i)
      for (int c = 0; c < 3; ++c)
        out[(std::size_t{chunk.first} + i) * 3 + c] = e[std::size_t{i} * 4 + c];
  }
  return out;
}

void FinalGather::raster_pass(VkCommandBuffer cmd, VkPipeline pipeline, VkPipelineLayout layout,
                              VkDescriptorSet set, VkFramebuffer framebuffer, const Frame& frame,
                              uint32_t layer, uint32_t capacity, uint32_t first_layer) {
  const uint32_t res = settings_.res;
  VkClearValue clears[2]{};
  clears[0].color.uint32[0] = 0;       // no fragment
  clears[1].depthStencil = {0.0f, 0};  // nearer than every fragment's 0.25 .. 0.75
  VkRenderPassBeginInfo begin{};
  begin.sType = VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO;
  begin.renderPass = render_pass_.get();
  begin.framebuffer = framebuffer;
  begin.renderArea = {{0, 0}, {res, res}};
  begin.clearValueCount = 2;
  begin.pClearValues = clears;
  vkCmdBeginRenderPass(cmd, &begin, VK_SUBPASS_CONTENTS_INLINE);
  vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipeline);
  const VkDeviceSize offset = 0;
  const VkBuffer vb = vertices_.handle();
  vkCmdBindVertexBuffers(cmd, 0, 1, &vb, &offset);
  vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, layout, 0, 1, &set, 0, nullptr);
  const VkViewport viewport{0.0f, 0.0f, static_cast<float>(res), static_cast<float>(res),
                            0.0f, 1.0f};
  const VkRect2D scissor{{0, 0}, {res, res}};
  vkCmdSetViewport(cmd, 0, 1, &viewport);
  vkCmdSetScissor(cmd, 0, 1, &scissor);
  const RasterPush push{frame, {layer, capacity, first_layer, res}};
  vkCmdPushConstants(cmd, layout, VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0,
                     sizeof(RasterPush), &push);
  vkCmdDraw(cmd, num_vertices_, 1, 0, 0);
  const VkPipeline lines = pipeline == list_pipeline_.get()    ? list_lines_.get()
                           : pipeline == count_pipeline_.get() ? count_lines_.get()
                                                               : peel_lines_.get();
  if (lines != VK_NULL_HANDLE && !line_runs_.empty()) {
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, lines);
    for (const auto& [first, count] : line_runs_) vkCmdDraw(cmd, 3 * count, 1, 3 * first, 0);
  }
  vkCmdEndRenderPass(cmd);
}

void FinalGather::dispatch(VkCommandBuffer cmd, const Call& call, uint32_t mode, uint32_t first,
                           uint32_t count, uint32_t layer, uint32_t capacity) {
  vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, compute_pipeline_.get());
  for (const PointChunk& chunk : call.chunks) {
    const ComputePush push{
        mode,     first,         count,       chunk.count,    layer,
        capacity, settings_.res, call.weight, normal_offset_, 1.0f / texels_per_unit_};
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, compute_layout_.get(), 0, 1,
                            &chunk.set, 0, nullptr);
    vkCmdPushConstants(cmd, compute_layout_.get(), VK_SHADER_STAGE_COMPUTE_BIT, 0,
                       sizeof(ComputePush), &push);
    vkCmdDispatch(cmd, (chunk.count + kGroupSize - 1) / kGroupSize, 1, 1);
  }
  // The next dispatch reads this one's state and irradiance writes; the next raster
  // pass's clear of the attachments this one read is ordered by the render pass.
  memory_barrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT,
                 VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
                 VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT);
}

// Clears heads layers [0, count) and the given counters, then makes the clears visible
// to the fragment shaders.
namespace {
void clear_for_batch(VkCommandBuffer cmd, VkImage heads, uint32_t count, VkBuffer counters,
                     VkDeviceSize first_counter, VkDeviceSize num_counters) {
  const VkClearColorValue zero{};
  const VkImageSubresourceRange range{VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, count};
  vkCmdClearColorImage(cmd, heads, VK_IMAGE_LAYOUT_GENERAL, &zero, 1, &range);
  vkCmdFillBuffer(cmd, counters, first_counter * sizeof(uint32_t), num_counters * sizeof(uint32_t),
                  0u);
  memory_barrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT,
                 VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT,
                 VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT);
}
}  // namespace

void FinalGather::record_lists(VkCommandBuffer cmd, const Call& call, uint32_t first,
                               uint32_t count) {
  timer_.begin(cmd);
  full_barrier(cmd);
  clear_for_batch(cmd, heads_.handle(), count, counters_.handle(), 0, 1);  // keeps [1]
  for (uint32_t k = 0; k < count; ++k)
    raster_pass(cmd, list_pipeline_.get(), fill_layout_.get(), call.fill_set,
                framebuffers_[0].get(), call.frames[first + k], k, call.capacity, 0);
  memory_barrier(cmd, VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT,
                 VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_READ_BIT);
  dispatch(cmd, call, kModeLists, first, count, 0, call.capacity);
  timer_.end(cmd);
}

void FinalGather::record_count(VkCommandBuffer cmd, const Call& call, uint32_t first,
                               uint32_t count) {
  timer_.begin(cmd);
  full_barrier(cmd);
  clear_for_batch(cmd, heads_.handle(), count, counters_.handle(), kCounterSlots, count);
  for (uint32_t k = 0; k < count; ++k)
    raster_pass(cmd, count_pipeline_.get(), fill_layout_.get(), call.fill_set,
                framebuffers_[0].get(), call.frames[first + k], k, 0, 0);
  timer_.end(cmd);
}

void FinalGather::record_peel(VkCommandBuffer cmd, const Call& call, uint32_t first, uint32_t count,
                              const std::vector<uint32_t>& layers) {
  timer_.begin(cmd);
  full_barrier(cmd);
  for (uint32_t k = 0; k < count; ++k) {
    const uint32_t d = first + k;
    // Farthest layer first; each one is compared with every point at once (the render
    // pass makes its keys visible to the dispatch and to the next layer's test).
    for (uint32_t l = 0; l < layers[k]; ++l) {
      raster_pass(cmd, peel_pipeline_.get(), peel_layout_.get(), call.peel_sets[(l + 1) % 2],
                  framebuffers_[l % 2].get(), call.frames[d], 0, 0, l == 0 ? 1u : 0u);
      dispatch(cmd, call, kModePeelMerge, d, 1, l % 2, 0);
    }
    if (layers[k] > 0) dispatch(cmd, call, kModePeelShade, d, 1, 0, 0);
  }
  timer_.end(cmd);
}

}  // namespace rg
