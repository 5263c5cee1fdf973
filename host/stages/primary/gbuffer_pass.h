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
#include "vk/scene_geometry.h"
#include "vk/timer.h"
#include "vk/unique.h"

namespace rg {

class GBufferPass {
 public:
  // geometry: the scene's triangles (texels name them by their scene index).
  GBufferPass(vk::Context& ctx, const vk::SceneGeometry& geometry);

  // cam.width x cam.height texels, row-major, row 0 at the top (v = 0). Pixel (px, py)
  // is sampled at u = (px + jx) / width, v = (py + jy) / height; jx, jy in [0, 1),
  // (0.5, 0.5) is the pixel centre. A texel's t is along the *unnormalised* ray
  // direction d = forward + (2u-1) right + (1-2v) up (the hit is eye + t d); where the
  // ray hits nothing, triangle is RG_NO_TRIANGLE and t is -1.
  std::vector<RgPrimaryHit> render(const RgCamera& cam, float jx, float jy);

  // Device time of the last render() (timestamp queries), or -1 where the queue has
  // no timestamps.
  double last_device_seconds() const { return timer_.seconds(); }

 private:
  void resize(uint32_t width, uint32_t height);

  vk::Context& ctx_;
  const vk::SceneGeometry& geometry_;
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
