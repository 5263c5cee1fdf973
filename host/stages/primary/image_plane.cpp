// The image plane's projection and polygon clipping (image_plane.h).
#include "host/stages/primary/image_plane.h"

namespace rg {

using glm::dvec2;
using glm::dvec3;

double signed_area(const std::vector<dvec2>& p) {
  double a = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const dvec2& u = p[i];
    const dvec2& v = p[(i + 1) % p.size()];
    a += u.x * v.y - v.x * u.y;
  }
  return 0.5 * a;
}

namespace {

double cross2(dvec2 a, dvec2 b) {
  return a.x * b.y - a.y * b.x;
}

}  // namespace

std::vector<dvec2> intersect(std::vector<dvec2> subject, const std::vector<dvec2>& window) {
  const double s = signed_area(window) >= 0.0 ? 1.0 : -1.0;
  for (std::size_t i = 0; i < window.size() && subject.size() >= 3; ++i) {
    const dvec2 a = window[i], b = window[(i + 1) % window.size()];
    subject = clip(subject, [&](const dvec2& p) { return s * cross2(b - a, p - a); });
  }
  return subject.size() >= 3 ? subject : std::vector<dvec2>{};
}

ImagePlane::ImagePlane(const RgCamera& c, double near_distance)
    : eye(to_dvec3(c.eye)),
      forward(to_dvec3(c.forward)),
      right(to_dvec3(c.right)),
      up(to_dvec3(c.up)),
      right2(glm::dot(right, right)),
      up2(glm::dot(up, up)),
      near(near_distance),
      width(c.width),
      height(c.height) {}

dvec2 ImagePlane::project(dvec3 p) const {
  const dvec3 d = p - eye;
  const double z = glm::dot(d, forward);
  const double a = glm::dot(d, right) / (z * right2), b = glm::dot(d, up) / (z * up2);
  return {(a + 1.0) * 0.5 * width, (1.0 - b) * 0.5 * height};
}

std::vector<dvec2> ImagePlane::image_of(const std::vector<dvec3>& poly) const {
  const std::vector<dvec3> front =
      clip(poly, [&](const dvec3& p) { return glm::dot(p - eye, forward) - near; });
  if (front.size() < 3) return {};
  std::vector<dvec2> q;
  for (const dvec3& p : front) q.push_back(project(p));
  q = clip(q, [](const dvec2& p) { return p.x; });
  q = clip(q, [&](const dvec2& p) { return width - p.x; });
  q = clip(q, [](const dvec2& p) { return p.y; });
  q = clip(q, [&](const dvec2& p) { return height - p.y; });
  if (q.size() < 3) return {};
  return q;
}

}  // namespace rg
