// Pipeline, per-resolution targets and the render of GBufferPass.
#include "host/stages/primary/gbuffer_pass.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

#include "host/base/error.h"
#include "vk/descriptors.h"
#include "vk/raster.h"
#include "vk/shader.h"

namespace rg {
namespace {

static_assert(sizeof(RgPrimaryHit) == 16, "the texel format holds one RgPrimaryHit");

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

GBufferPass::GBufferPass(vk::Context& ctx, const vk::SceneGeometry& geometry)
    : ctx_(ctx), geometry_(geometry), timer_(ctx) {
  const VkDevice device = ctx.device();
  render_pass_ =
      vk::create_raster_render_pass(device, kTexelFormat, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                                    VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_READ_BIT);
  layout_ =
      vk::create_pipeline_layout(device, VK_NULL_HANDLE, VK_SHADER_STAGE_VERTEX_BIT, sizeof(Push));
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
  framebuffer_ = vk::create_framebuffer(ctx_.device(), render_pass_.get(), color_.layer_view(0),
                                        depth_.layer_view(0), width, height);
  readback_ = vk::Buffer(ctx_, VkDeviceSize{width} * height * sizeof(RgPrimaryHit),
                         VK_BUFFER_USAGE_TRANSFER_DST_BIT, true);
  width_ = width;
  height_ = height;
}

std::vector<RgPrimaryHit> GBufferPass::render(const RgCamera& cam, float jx, float jy) {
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
  // No surface the camera can resolve is nearer than the near plane.
  push.params[2] = geometry_.near_plane(cam.eye);

  ctx_.submit_and_wait(
      [&](VkCommandBuffer cmd) {
        timer_.begin(cmd);
        VkClearValue clear{};
        const float no_t = -1.0f;
        clear.color.uint32[0] = RG_NO_TRIANGLE;
        std::memcpy(&clear.color.uint32[3], &no_t, sizeof(float));
        // Reversed z: depth 0 is infinitely far.
        vk::begin_render_pass(cmd, render_pass_.get(), framebuffer_.get(), width, height, clear,
                              0.0f);
        vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipeline_.get());
        vk::set_viewport(cmd, width, height);
        vkCmdPushConstants(cmd, layout_.get(), VK_SHADER_STAGE_VERTEX_BIT, 0, sizeof(Push), &push);
        geometry_.draw(cmd);
        vkCmdEndRenderPass(cmd);

        VkBufferImageCopy region{};
        region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
        region.imageExtent = {width, height, 1};
        vkCmdCopyImageToBuffer(cmd, color_.handle(), VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                               readback_.handle(), 1, &region);
        timer_.end(cmd);
      },
      "G-buffer");
  return readback_.download<RgPrimaryHit>();
}

}  // namespace rg
