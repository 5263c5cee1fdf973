// The scene's triangles on the Vulkan device, uploaded once per render and shared by
// every pass (G-buffer, shadow maps, final gather): one device-local buffer of three
// vec4 vertices a triangle (RgTriangle's layout), which is both the raster passes'
// vertex buffer and the storage buffer the compute shaders read triangle planes from;
// and the bounds, which set the passes' near planes and views.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "cl/shared_types.h"
#include "vk/buffer.h"
#include "vk/context.h"

namespace rg::vk {

class SceneGeometry {
 public:
  // tris: the scene's triangles in scene order (passes name them by that index). They
  // are kept by reference for host-side work: they must outlive this object. emitters
  // (per triangle, or empty for none): the triangles that win depth ties, marked in
  // the uploaded vertices' w (RgTriangle).
  SceneGeometry(Context& ctx, const std::vector<RgTriangle>& tris,
                const std::vector<std::uint8_t>& emitters = {});

  const Buffer& triangles() const { return buffer_; }
  std::span<const RgTriangle> host_triangles() const { return tris_; }
  uint32_t triangle_count() const { return static_cast<uint32_t>(tris_.size()); }
  uint32_t vertex_count() const { return 3 * triangle_count(); }
  // The axis-aligned bounds of every vertex, in double.
  const double* bounds_min() const { return lo_; }
  const double* bounds_max() const { return hi_; }

  // A reversed-z near plane for a view from `eye`: a millionth of the distance to the
  // farthest corner of the bounds. Reversed z keeps relative precision at every depth,
  // so the near plane only has to be small against the scene as seen from there.
  float near_plane(const float eye[3]) const;

  // Binds the buffer as vertex buffer 0 and draws every triangle.
  void draw(VkCommandBuffer cmd) const;

 private:
  std::span<const RgTriangle> tris_;
  double lo_[3], hi_[3];
  Buffer buffer_;
};

}  // namespace rg::vk
