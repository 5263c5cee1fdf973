// Upload, bounds and draw of rg::vk::SceneGeometry.
#include "vk/scene_geometry.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "host/base/error.h"

namespace rg::vk {

SceneGeometry::SceneGeometry(Context& ctx, const std::vector<RgTriangle>& tris,
                             const std::vector<std::uint8_t>& emitters)
    : tris_(tris) {
  if (tris.empty()) throw Error("internal error: a raster pass needs at least one triangle");
  if (tris.size() > UINT32_MAX / 3)
    throw Error(std::to_string(tris.size()) + " triangles are too many for one Vulkan draw");
  for (int a = 0; a < 3; ++a) {
    lo_[a] = HUGE_VAL;
    hi_[a] = -HUGE_VAL;
  }
  for (const RgTriangle& t : tris)
    for (const float* v : {t.v0, t.v1, t.v2})
      for (int a = 0; a < 3; ++a) {
        lo_[a] = std::min(lo_[a], static_cast<double>(v[a]));
        hi_[a] = std::max(hi_[a], static_cast<double>(v[a]));
      }
  if (!emitters.empty() && emitters.size() != tris.size())
    throw Error("internal error: one emitter flag a triangle");
  std::vector<RgTriangle> marked(tris);
  for (std::size_t i = 0; i < emitters.size(); ++i)
    marked[i].v0[3] = marked[i].v1[3] = marked[i].v2[3] = emitters[i] ? 1.0f : 0.0f;
  buffer_ =
      upload_to_device(ctx, marked.data(), marked.size() * sizeof(RgTriangle),
                       VK_BUFFER_USAGE_VERTEX_BUFFER_BIT | VK_BUFFER_USAGE_STORAGE_BUFFER_BIT,
                       VK_PIPELINE_STAGE_VERTEX_INPUT_BIT | VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
                       VK_ACCESS_VERTEX_ATTRIBUTE_READ_BIT | VK_ACCESS_SHADER_READ_BIT);
}

float SceneGeometry::near_plane(const float eye[3]) const {
  double far = 0.0;
  for (int corner = 0; corner < 8; ++corner) {
    double d2 = 0.0;
    for (int a = 0; a < 3; ++a) {
      const double c = ((corner >> a) & 1) != 0 ? hi_[a] : lo_[a];
      d2 += (c - eye[a]) * (c - eye[a]);
    }
    far = std::max(far, std::sqrt(d2));
  }
  return static_cast<float>(std::max(far, 1e-30) * 1e-6);
}

void SceneGeometry::draw(VkCommandBuffer cmd) const {
  const VkDeviceSize offset = 0;
  const VkBuffer vb = buffer_.handle();
  vkCmdBindVertexBuffers(cmd, 0, 1, &vb, &offset);
  vkCmdDraw(cmd, vertex_count(), 1, 0, 0);
}

}  // namespace rg::vk
