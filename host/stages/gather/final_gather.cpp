// The final gather's setup: its checks, the shading and lattice on the device, its
// pipelines and images, and each irradiance() call's frames, point chunks and
// descriptor sets (the batches themselves: final_gather_batches.cpp).
#include "host/stages/gather/final_gather.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "host/base/basis.h"
#include "host/base/error.h"
#include "host/stages/gather/closed_edges.h"
#include "host/stages/gather/final_gather_call.h"
#include "vk/barriers.h"
#include "vk/raster.h"
#include "vk/shader.h"

namespace rg {
namespace {

using namespace gather;

constexpr VkFormat kKeyFormat = VK_FORMAT_R32G32_UINT;

// The rays start at x itself (gather_resolve.comp): x's own plane and its coplanar
// neighbours are never met, and a plane met from behind within this many texels is
// passed. That is a neighbour's plane rising past a convex edge next to x (at up to 45
// degrees within the texel the lookup sees: the neighbour shares x's texel only within
// about a texel of the edge), the same argument as direct_light.comp's normal offset; the
// price is seeing through a one-sided surface's back from less than a texel away. The
// rays used to start a texel off the surface, at x + offset n: that origin is nearer
// what lies over x, which then subtends 2 offset / distance more of the hemisphere
// (tir-slab's floor, 37 texels under the glass slab, saw it about 5% larger, and the scene's
// indirect mean read -1.0%, -0.3% now), and next to a concave edge it met the other surface farther
// from the corner, where it is brighter (cornell-box's indirect mean +0.4..+0.9%).
constexpr float kNormalOffsetTexels = 1.0f;

struct Shade {
  float albedo[4];
  // First sample, level, first back-face sample (or RG_NO_LATTICE), closed_edges() bits.
  uint32_t lattice[4];
};
static_assert(sizeof(Shade) == 32);

// The triangles whose edges are also drawn as lines: those with an edge of two texels
// or more. A small triangle seen edge-on is covered by its neighbours; a large one
// (a wall) is the surface a grazing ray would otherwise pass. Runs of consecutive
// triangles, so each run is one draw and gl_VertexIndex still names the triangle.
std::vector<std::pair<uint32_t, uint32_t>> line_runs(std::span<const RgTriangle> tris,
                                                     double min_edge) {
  std::vector<std::pair<uint32_t, uint32_t>> runs;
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
    if (!runs.empty() && runs.back().first + runs.back().second == ti)
      ++runs.back().second;
    else
      runs.push_back({ti, 1u});
  }
  return runs;
}

// The per-triangle records gather_resolve.comp shades a hit with, checked against the
// lattice they index.
std::vector<Shade> shades_of(const GatherShading& s, std::size_t num_tris) {
  if (s.lattice_first.size() != num_tris || s.lattice_level.size() != num_tris ||
      s.albedo.size() != 3 * num_tris ||
      (!s.lattice_back_first.empty() && s.lattice_back_first.size() != num_tris))
    throw Error("internal error: final gather: lattice or albedo not one per triangle");
  std::vector<Shade> shades(num_tris);
  for (std::size_t t = 0; t < num_tris; ++t) {
    Shade& sh = shades[t];
    for (int c = 0; c < 3; ++c) sh.albedo[c] = s.albedo[3 * t + c];
    sh.lattice[0] = s.lattice_first[t];
    sh.lattice[1] = s.lattice_level[t];
    sh.lattice[2] = s.lattice_back_first.empty() ? RG_NO_LATTICE : s.lattice_back_first[t];
    const uint64_t n = s.lattice_level[t];
    for (const uint32_t first : {sh.lattice[0], sh.lattice[2]})
      if (n > 0 && first != RG_NO_LATTICE &&
          (uint64_t{first} + (n + 1) * (n + 2) / 2) * 3 > s.irradiance.size())
        throw Error("internal error: final gather: triangle " + std::to_string(t) +
                    "'s lattice samples lie outside the irradiance array");
  }
  return shades;
}

}  // namespace

const char* gather_method_name(GatherMethod method) {
  return method == GatherMethod::lists ? "lists" : "peel";
}

FinalGather::FinalGather(vk::Context& ctx, const vk::SceneGeometry& geometry,
                         const GatherShading& shading, FinalGatherSettings settings)
    : ctx_(ctx), geometry_(geometry), settings_(settings), timer_(ctx) {
  const VkPhysicalDeviceLimits& limits = ctx.properties().limits;
  const uint32_t res = settings.res;
  if (res < 2 || res > limits.maxImageDimension2D || res > limits.maxFramebufferWidth ||
      res > limits.maxFramebufferHeight)
    throw Error("final gather: res " + std::to_string(res) + " must be in [2, " +
                std::to_string(std::min(limits.maxFramebufferWidth, limits.maxImageDimension2D)) +
                "]");
  if (!ctx.enabled_features().fragmentStoresAndAtomics)
    throw Error("final gather: the Vulkan device has no fragmentStoresAndAtomics");
  const uint32_t num_tris = geometry.triangle_count();
  // The resolve shader keeps three flags above the triangle index (gather_resolve.comp).
  if (num_tris >= (1u << 29) - 1)
    throw Error("final gather: " + std::to_string(num_tris) + " triangles are too many");
  batch_max_ = std::clamp<uint32_t>(settings.max_directions_per_batch, 1,
                                    std::min<uint32_t>(limits.maxImageArrayLayers, 1024));

  // The bounding sphere: the box's centre and half diagonal.
  const double* lo = geometry.bounds_min();
  const double* hi = geometry.bounds_max();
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
  line_runs_ = line_runs(geometry.host_triangles(), 2.0 / texels_per_unit_);

  std::vector<Shade> shades = shades_of(shading, num_tris);
  // A gap thinner than a texel is a corner to the raster.
  const std::vector<uint32_t> closed =
      closed_edges(geometry.host_triangles(), 1.0 / texels_per_unit_);
  for (std::size_t t = 0; t < num_tris; ++t) shades[t].lattice[3] = closed[t];
  constexpr VkBufferUsageFlags kStorage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT;
  constexpr VkPipelineStageFlags kCompute = VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT;
  shades_ = vk::upload_to_device(ctx, shades.data(), shades.size() * sizeof(Shade), kStorage,
                                 kCompute, VK_ACCESS_SHADER_READ_BIT);
  const VkDeviceSize range = limits.maxStorageBufferRange;
  const VkDeviceSize lattice_bytes = shading.irradiance.size() * sizeof(float);
  if (lattice_bytes > range)
    throw Error("final gather: the irradiance lattice (" +
                std::to_string(shading.irradiance.size() / 3) + " samples, " +
                std::to_string(lattice_bytes >> 20) + " MiB) exceeds one storage buffer (" +
                std::to_string(range >> 20) + " MiB); use a coarser lattice spacing");
  const float zero4[4] = {0, 0, 0, 0};
  lattice_ = lattice_bytes > 0 ? vk::upload_to_device(ctx, shading.irradiance.data(), lattice_bytes,
                                                      kStorage, kCompute, VK_ACCESS_SHADER_READ_BIT)
                               : vk::upload_to_device(ctx, zero4, sizeof(zero4), kStorage, kCompute,
                                                      VK_ACCESS_SHADER_READ_BIT);
  counters_ = vk::Buffer(ctx, (kCounterSlots + batch_max_) * sizeof(uint32_t),
                         kStorage | VK_BUFFER_USAGE_TRANSFER_DST_BIT, true);
  dummy_ = vk::Buffer(ctx, 16, kStorage, true);
  dummy_.upload(zero4, sizeof(zero4));

  make_pipelines();

  heads_ = vk::Image(ctx, VK_FORMAT_R32_UINT, res, res, batch_max_,
                     VK_IMAGE_USAGE_STORAGE_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT,
                     VK_IMAGE_ASPECT_COLOR_BIT);
  keys_ = vk::Image(ctx, kKeyFormat, res, res, 2,
                    VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_SAMPLED_BIT,
                    VK_IMAGE_ASPECT_COLOR_BIT);
  depth_ = vk::Image(ctx, VK_FORMAT_D32_SFLOAT, res, res, 1,
                     VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT, VK_IMAGE_ASPECT_DEPTH_BIT);
  for (uint32_t i = 0; i < 2; ++i)
    framebuffers_[i] = vk::create_framebuffer(ctx.device(), render_pass_.get(), keys_.layer_view(i),
                                              depth_.layer_view(0), res, res);
  // The descriptors name every layer in GENERAL from the start, also those a pass has
  // not written yet (the render passes leave theirs in GENERAL too).
  ctx.submit_and_wait([&](VkCommandBuffer cmd) {
    const VkPipelineStageFlags stages = VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT |
                                        VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT |
                                        VK_PIPELINE_STAGE_TRANSFER_BIT;
    const VkAccessFlags access = VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_TRANSFER_WRITE_BIT;
    vk::to_general(cmd, heads_.handle(), batch_max_, stages, access);
    vk::to_general(cmd, keys_.handle(), 2, stages, access);
  });
}

void FinalGather::make_pipelines() {
  const VkDevice device = ctx_.device();
  render_pass_ = vk::create_raster_render_pass(
      device, kKeyFormat, VK_IMAGE_LAYOUT_GENERAL,
      VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT | VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
      VK_ACCESS_SHADER_READ_BIT);
  sampler_ = vk::create_nearest_sampler(device);

  constexpr VkDescriptorType kBuf = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
  constexpr VkDescriptorType kImg = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE;
  constexpr VkDescriptorType kTex = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
  const VkShaderStageFlags raster_stages =
      VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT;
  // Heads (or counts), nodes, counters; the previous peel layer.
  fill_set_layout_ = vk::SetLayout(device, {kImg, kBuf, kBuf}, VK_SHADER_STAGE_FRAGMENT_BIT);
  peel_set_layout_ = vk::SetLayout(device, {kTex}, VK_SHADER_STAGE_FRAGMENT_BIT);
  fill_layout_ =
      vk::create_pipeline_layout(device, fill_set_layout_.get(), raster_stages, sizeof(RasterPush));
  peel_layout_ =
      vk::create_pipeline_layout(device, peel_set_layout_.get(), raster_stages, sizeof(RasterPush));
  // Points, irradiance, peel state, triangles, shades, lattice, frames; heads, peel
  // layers; nodes, counters, noise (gather_resolve.comp).
  resolve_ =
      vk::ComputePipeline(ctx_, "gather_resolve.comp",
                          {kBuf, kBuf, kBuf, kBuf, kBuf, kBuf, kBuf, kImg, kTex, kBuf, kBuf, kBuf},
                          sizeof(ResolvePush));

  const vk::Unique<VkShaderModule> vert = vk::load_shader(ctx_, "gather_ortho.vert");
  const vk::Unique<VkShaderModule> list = vk::load_shader(ctx_, "gather_list.frag");
  const vk::Unique<VkShaderModule> count = vk::load_shader(ctx_, "gather_count.frag");
  const vk::Unique<VkShaderModule> peel = vk::load_shader(ctx_, "gather_peel.frag");
  // Every fragment counts: no depth test, and nothing is written but by the shader.
  const vk::RasterState all_fragments{.depth_test = false,
                                      .depth_write = false,
                                      .depth_compare = VK_COMPARE_OP_ALWAYS,
                                      .color_write_mask = 0};
  const vk::RasterState peel_state{
      .depth_compare = VK_COMPARE_OP_GREATER_OR_EQUAL,
      .color_write_mask = VK_COLOR_COMPONENT_R_BIT | VK_COLOR_COMPONENT_G_BIT};
  auto make = [&](VkShaderModule frag, VkPipelineLayout layout, vk::RasterState state) {
    return vk::create_raster_pipeline(device, vert.get(), frag, layout, render_pass_.get(), state);
  };
  list_pipeline_ = make(list.get(), fill_layout_.get(), all_fragments);
  count_pipeline_ = make(count.get(), fill_layout_.get(), all_fragments);
  peel_pipeline_ = make(peel.get(), peel_layout_.get(), peel_state);
  // The same passes once more over the triangles' edges, as lines: a triangle seen
  // edge-on covers no texel centre, and a ray meeting it at a grazing angle would
  // find only what lies behind it (out of a sealed room). Its edges' lines put it in
  // the texels it crosses. Without fillModeNonSolid the edges are not drawn.
  if (ctx_.enabled_features().fillModeNonSolid) {
    vk::RasterState lines = all_fragments;
    lines.polygon_mode = VK_POLYGON_MODE_LINE;
    vk::RasterState peel_lines = peel_state;
    peel_lines.polygon_mode = VK_POLYGON_MODE_LINE;
    list_lines_ = make(list.get(), fill_layout_.get(), lines);
    count_lines_ = make(count.get(), fill_layout_.get(), lines);
    peel_lines_ = make(peel.get(), peel_layout_.get(), peel_lines);
  }
}

std::vector<float> FinalGather::irradiance(
    const std::vector<RgGatherPoint>& points, const std::vector<GatherDirection>& directions,
    const std::function<void(uint32_t, uint32_t)>& progress) {
  return run(points, directions, progress, false);
}

std::vector<float> FinalGather::inverse_distances(
    const std::vector<RgGatherPoint>& points, const std::vector<GatherDirection>& directions,
    const std::function<void(uint32_t, uint32_t)>& progress) {
  return run(points, directions, progress, true);
}

std::vector<float> FinalGather::run(const std::vector<RgGatherPoint>& points,
                                    const std::vector<GatherDirection>& directions,
                                    const std::function<void(uint32_t, uint32_t)>& progress,
                                    bool distances) {
  device_time_ = {};
  peak_bytes_ = 0;
  layers_ = 0;
  overflows_ = 0;
  if (!distances) noise_.assign(points.size() * 3, 0.0f);
  if (points.empty() || directions.empty())
    return std::vector<float>(points.size() * (distances ? 1 : 3), 0.0f);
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
  call.distances = distances;
  call.frames.resize(num_dirs);
  for (uint32_t d = 0; d < num_dirs; ++d) {
    const GatherDirection& g = directions[d];
    double w[3] = {g.dir[0], g.dir[1], g.dir[2]};
    const double len = std::sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
    if (!(len > 0.0) || !std::isfinite(len))
      throw Error("final gather: direction " + std::to_string(d) + " is zero or not finite");
    for (double& c : w) c /= len;
    double t[3], b[3];
    orthonormal_basis(w, t, b);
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

  call.chunks.emplace(ctx_, points, kGroupSize, 1);
  const auto num_chunks = static_cast<uint32_t>(call.chunks->size());
  call.pool = vk::DescriptorPool(
      device,
      {{&fill_set_layout_, 1}, {&peel_set_layout_, 2}, {&resolve_.set_layout(), num_chunks}});
  vk::DescriptorWrites writes;
  call.fill_set = call.pool.allocate(fill_set_layout_);
  writes.storage_image(call.fill_set, 0, heads_.array_view())
      .buffer(call.fill_set, 1, nodes)
      .buffer(call.fill_set, 2, counters_.handle());
  for (uint32_t i = 0; i < 2; ++i) {
    call.peel_sets[i] = call.pool.allocate(peel_set_layout_);
    writes.sampled_image(call.peel_sets[i], 0, sampler_.get(), keys_.layer_view(i));
  }
  for (vk::PointChunk& chunk : call.chunks->chunks()) {
    VkBuffer state = dummy_.handle();
    if (!lists) {
      // (lambda = +inf, no triangle): the peel shade pass leaves it so again.
      // Two of them: x's texel and the fallback (gather_resolve.comp).
      vk::Buffer& s =
          call.states.emplace_back(ctx_, VkDeviceSize{chunk.count} * 4 * sizeof(uint32_t),
                                   VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, true);
      std::vector<uint32_t> empty(std::size_t{chunk.count} * 4, 0u);
      for (std::size_t i = 0; i < empty.size(); i += 2) empty[i] = 0x7f800000u;
      s.upload(empty.data(), s.size());
      state = s.handle();
    }
    chunk.set = call.pool.allocate(resolve_.set_layout());
    writes.buffer(chunk.set, 0, chunk.points.handle())
        .buffer(chunk.set, 1, chunk.result.handle())
        .buffer(chunk.set, 2, state)
        .buffer(chunk.set, 3, geometry_.triangles().handle())
        .buffer(chunk.set, 4, shades_.handle())
        .buffer(chunk.set, 5, lattice_.handle())
        .buffer(chunk.set, 6, call.frame_buf.handle())
        .storage_image(chunk.set, 7, heads_.array_view())
        .sampled_image(chunk.set, 8, sampler_.get(), keys_.array_view())
        .buffer(chunk.set, kNodesBinding, nodes)
        .buffer(chunk.set, 10, counters_.handle())
        .buffer(chunk.set, 11, chunk.noise.handle());
  }
  writes.update(device);

  auto* counters = static_cast<uint32_t*>(counters_.mapped());
  std::fill(counters, counters + kCounterSlots + batch_max_, 0u);
  if (lists)
    run_lists(call, num_dirs, progress);
  else
    run_peel(call, num_dirs, progress);
  if (distances) return call.chunks->read_w();
  noise_ = call.chunks->read_noise_rgb();
  return call.chunks->read_rgb();
}

}  // namespace rg
