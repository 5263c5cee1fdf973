// Primary visibility by rasterization: for every pixel, which scene triangle the
// camera ray hits first, where on it (barycentrics) and how far along the ray. The
// projection reproduces the RgCamera ray convention exactly, so a G-buffer texel and
// a ray cast through the same sub-pixel position agree.
#pragma once

#include <cstdint>
#include <vector>

#include "cl/shared_types.h"
#include "vk/buffer.h"
#include "vk/context.h"
#include "vk/image.h"

namespace rg {

struct GBufferTexel {
  static constexpr uint32_t kNone = 0xffffffffu;
  uint32_t triangle;  // scene triangle index, or kNone where the ray hits nothing
  float b1, b2;       // perspective-correct barycentrics of v1 and v2 at the sample
  // The hit is eye + t * d with the *unnormalised* ray direction
  // d = forward + (2u-1) right + (1-2v) up; -1 where the ray hits nothing.
  float t;
};
static_assert(sizeof(GBufferTexel) == 16);

class GBufferPass {
 public:
  // tris: the scene's triangles in scene order (texels name them by that index).
  GBufferPass(vk::Context& ctx, const std::vector<RgTriangle>& tris);

  // cam.width x cam.height texels, row-major, row 0 at the top (v = 0). Pixel (px, py)
  // is sampled at u = (px + jx) / width, v = (py + jy) / height; jx, jy in [0, 1),
  // (0.5, 0.5) is the pixel centre.
  std::vector<GBufferTexel> render(const RgCamera& cam, float jx, float jy);

  // Device time of the last render() (timestamp queries), or -1 where the queue has
  // no timestamps.
  double last_device_seconds() const { return timer_.seconds(); }

 private:
  void resize(uint32_t width, uint32_t height);

  vk::Context& ctx_;
  uint32_t num_vertices_ = 0;
  double bounds_min_[3] = {0, 0, 0}, bounds_max_[3] = {0, 0, 0};
  vk::Buffer vertices_;
  vk::Unique<VkRenderPass> render_pass_;
  vk::Unique<VkPipelineLayout> layout_;
  vk::Unique<VkPipeline> pipeline_;
  vk::DeviceTimer timer_;
  // Sized for the last camera; remade when the resolution changes.
  uint32_t width_ = 0, height_ = 0;
  vk::Image color_, depth_;
  vk::Unique<VkFramebuffer> framebuffer_;
  vk::Buffer readback_;
};

}  // namespace rg
