// Pipeline, per-resolution targets and the render of GBufferPass.
#include "host/stages/primary/gbuffer_pass.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

#include "host/base/error.h"

namespace rg {
namespace {

constexpr VkFormat kTexelFormat = VK_FORMAT_R32G32B32A32_UINT;

struct Push {
  float to_cam[3][4];
  float eye[4];
  float params[4];
};
static_assert(sizeof(Push) == 80);

// Rows of the inverse of the matrix with columns right, up, forward: it maps p - eye
// to (a s, b s, s). Inverted in double; right/up/forward need not be orthogonal.
void camera_inverse(const RgCamera& cam, float out[3][4]) {
  const double m[3][3] = {{cam.right[0], cam.up[0], cam.forward[0]},
                          {cam.right[1], cam.up[1], cam.forward[1]},
                          {cam.right[2], cam.up[2], cam.forward[2]}};
  const double det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
                     m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
                     m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
  if (!(std::abs(det) > 0.0)) throw Error("internal error: G-buffer camera frame is singular");
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      // inverse[r][c] = cofactor[c][r] / det
      const int r1 = (c + 1) % 3, r2 = (c + 2) % 3, c1 = (r + 1) % 3, c2 = (r + 2) % 3;
      out[r][c] = static_cast<float>((m[r1][c1] * m[r2][c2] - m[r1][c2] * m[r2][c1]) / det);
    }
    out[r][3] = 0.0f;
  }
}

}  // namespace

GBufferPass::GBufferPass(vk::Context& ctx, const std::vector<RgTriangle>& tris)
    : ctx_(ctx), timer_(ctx) {
  if (tris.size() > UINT32_MAX / 3)
    throw Error("G-buffer: " + std::to_string(tris.size()) + " triangles are too many");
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
  render_pass_ =
      vk::create_raster_render_pass(device, kTexelFormat, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                                    VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_READ_BIT);
  const VkPushConstantRange range{VK_SHADER_STAGE_VERTEX_BIT, 0, sizeof(Push)};
  VkPipelineLayoutCreateInfo layout_info{};
  layout_info.sType = VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO;
  layout_info.pushConstantRangeCount = 1;
  layout_info.pPushConstantRanges = &range;
  VkPipelineLayout layout = VK_NULL_HANDLE;
  VK_CHECK(vkCreatePipelineLayout(device, &layout_info, nullptr, &layout));
  layout_ = vk::Unique<VkPipelineLayout>(device, layout, vkDestroyPipelineLayout);

  const vk::Unique<VkShaderModule> vert = vk::load_shader(ctx, "gbuffer.vert");
  const vk::Unique<VkShaderModule> frag = vk::load_shader(ctx, "gbuffer.frag");
  pipeline_ =
      vk::create_raster_pipeline(device, vert.get(), frag.get(), layout_.get(), render_pass_.get());
}

void GBufferPass::resize(uint32_t width, uint32_t height) {
  if (width == width_ && height == height_) return;
  framebuffer_.reset();
  color_ = vk::Image(ctx_, kTexelFormat, width, height, 1,
                     VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT,
                     VK_IMAGE_ASPECT_COLOR_BIT);
  depth_ = vk::Image(ctx_, VK_FORMAT_D32_SFLOAT, width, height, 1,
                     VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT, VK_IMAGE_ASPECT_DEPTH_BIT);
  const VkImageView views[2] = {color_.layer_view(0), depth_.layer_view(0)};
  VkFramebufferCreateInfo info{};
  info.sType = VK_STRUCTURE_TYPE_FRAMEBUFFER_CREATE_INFO;
  info.renderPass = render_pass_.get();
  info.attachmentCount = 2;
  info.pAttachments = views;
  info.width = width;
  info.height = height;
  info.layers = 1;
  VkFramebuffer framebuffer = VK_NULL_HANDLE;
  VK_CHECK(vkCreateFramebuffer(ctx_.device(), &info, nullptr, &framebuffer));
  framebuffer_ = vk::Unique<VkFramebuffer>(ctx_.device(), framebuffer, vkDestroyFramebuffer);
  readback_ = vk::Buffer(ctx_, VkDeviceSize{width} * height * sizeof(GBufferTexel),
                         VK_BUFFER_USAGE_TRANSFER_DST_BIT, true);
  width_ = width;
  height_ = height;
}

std::vector<GBufferTexel> GBufferPass::render(const RgCamera& cam, float jx, float jy) {
  if (cam.width <= 0 || cam.height <= 0)
    throw Error("G-buffer: camera resolution " + std::to_string(cam.width) + "x" +
                std::to_string(cam.height) + " is empty");
  const auto width = static_cast<uint32_t>(cam.width);
  const auto height = static_cast<uint32_t>(cam.height);
  resize(width, height);

  Push push{};
  camera_inverse(cam, push.to_cam);
  for (int a = 0; a < 3; ++a) push.eye[a] = cam.eye[a];
  push.params[0] = 2.0f * (jx - 0.5f) / static_cast<float>(width);
  push.params[1] = 2.0f * (jy - 0.5f) / static_cast<float>(height);
  // Reversed z keeps relative precision at any depth, so the near plane only has to be
  // small against the scene: a millionth of the farthest scene point's distance. No
  // surface the camera can resolve is nearer than that.
  double far = 0.0;
  for (int corner = 0; corner < 8; ++corner) {
    double d2 = 0.0;
    for (int a = 0; a < 3; ++a) {
      const double c = ((corner >> a) & 1) != 0 ? bounds_max_[a] : bounds_min_[a];
      d2 += (c - cam.eye[a]) * (c - cam.eye[a]);
    }
    far = std::max(far, std::sqrt(d2));
  }
  push.params[2] = static_cast<float>(std::max(far, 1e-30) * 1e-6);

  ctx_.submit_and_wait(
      [&](VkCommandBuffer cmd) {
        timer_.begin(cmd);
        VkClearValue clears[2]{};
        const float no_t = -1.0f;
        clears[0].color.uint32[0] = GBufferTexel::kNone;
        std::memcpy(&clears[0].color.uint32[3], &no_t, sizeof(float));
        clears[1].depthStencil = {0.0f, 0};  // reversed z: 0 is infinitely far
        VkRenderPassBeginInfo begin{};
        begin.sType = VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO;
        begin.renderPass = render_pass_.get();
        begin.framebuffer = framebuffer_.get();
        begin.renderArea = {{0, 0}, {width, height}};
        begin.clearValueCount = 2;
        begin.pClearValues = clears;
        vkCmdBeginRenderPass(cmd, &begin, VK_SUBPASS_CONTENTS_INLINE);
        vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipeline_.get());
        const VkViewport viewport{0.0f, 0.0f, static_cast<float>(width), static_cast<float>(height),
                                  0.0f, 1.0f};
        const VkRect2D scissor{{0, 0}, {width, height}};
        vkCmdSetViewport(cmd, 0, 1, &viewport);
        vkCmdSetScissor(cmd, 0, 1, &scissor);
        vkCmdPushConstants(cmd, layout_.get(), VK_SHADER_STAGE_VERTEX_BIT, 0, sizeof(Push), &push);
        const VkDeviceSize offset = 0;
        const VkBuffer vb = vertices_.handle();
        vkCmdBindVertexBuffers(cmd, 0, 1, &vb, &offset);
        vkCmdDraw(cmd, num_vertices_, 1, 0, 0);
        vkCmdEndRenderPass(cmd);

        VkBufferImageCopy region{};
        region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
        region.imageExtent = {width, height, 1};
        vkCmdCopyImageToBuffer(cmd, color_.handle(), VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                               readback_.handle(), 1, &region);
        timer_.end(cmd);
      },
      "G-buffer");
  ;
  return readback_.download<GBufferTexel>();
}

}  // namespace rg
