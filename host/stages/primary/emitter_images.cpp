// Emitters' images on the image plane, exact polygon clipping per pixel, and the
// visibility launches over samples of the pieces.
#include "host/stages/primary/emitter_images.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <glm/glm.hpp>
#include <set>
#include <vector>

#include "cl/shared_types.h"
#include "host/stages/primary/image_plane.h"

namespace rg {
namespace {

using glm::dvec2;
using glm::dvec3;

dvec3 front_normal(const RgTriangle& t) {
  const dvec3 v0 = to_dvec3(t.v0);
  return glm::normalize(glm::cross(to_dvec3(t.v1) - v0, to_dvec3(t.v2) - v0));
}

std::uint64_t mix(std::uint64_t x) {  // splitmix64's finaliser
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

double unit(std::uint64_t x) {
  return static_cast<double>(x >> 11) * 0x1.0p-53;
}

// Samples the pieces of each image and runs their visibility in batches of bounded size.
class Batches {
 public:
  Batches(const ClContext& cl, const ClScene& cs, const RgCamera& cam, unsigned samples,
          unsigned seed, Image& emitted, EmitterImages& stats)
      : cl_(cl),
        cs_(cs),
        prog_(cl.build("emitter_images.cl")),
        kernel_(make_kernel(prog_, "emitter_images")),
        cam_(cl.buffer(sizeof cam, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, &cam)),
        samples_(std::max(samples, 1u)),
        seed_(seed),
        emitted_(emitted),
        stats_(stats) {}

  // Every pixel piece of `image` (convex, in pixels), with samples_ rays each spread
  // evenly over the piece's area.
  void add(const std::vector<dvec2>& image, int emitter, int reflector) {
    ++stats_.images;
    for_each_pixel_piece(image, emitted_.width, emitted_.height,
                         [&](const std::vector<dvec2>& piece, rg_u32 pixel) {
                           sample_piece(piece, emitter, reflector, pixel);
                         });
  }

  void flush() {
    if (pending_.empty()) return;
    const rg_u32 n = static_cast<rg_u32>(pending_.size());
    ClMem smp = cl_.upload(pending_);
    ClMem out = cl_.buffer(pending_.size() * sizeof(float) * 4, CL_MEM_WRITE_ONLY);
    set_args(kernel_, cs_.tris, cs_.nodes, cs_.tri_material, cs_.materials, cam_,
             cs_.arrays.ray_epsilon, smp, n, out);
    stats_.device_seconds += cl_.run(kernel_, pending_.size());
    std::vector<float> radiance(4 * pending_.size());
    cl_.read(out, radiance.data(), radiance.size() * sizeof(float));
    for (std::size_t k = 0; k < pending_.size(); ++k) {
      float* px = emitted_.rgb.data() + 3 * static_cast<std::size_t>(pending_[k].pixel);
      for (int c = 0; c < 3; ++c) px[c] += radiance[4 * k + c];
    }
    pending_.clear();
  }

 private:
  static constexpr std::size_t kBatch = 1u << 20;

  void sample_piece(const std::vector<dvec2>& piece, int emitter, int reflector, rg_u32 pixel) {
    // Fan triangles, by cumulative area: a stratified u over [0, area) picks one and
    // places the sample in it uniformly, so the samples are uniform over the piece.
    std::array<double, 32> cum{};  // a piece has at most about 21 corners
    const std::size_t fans = std::min<std::size_t>(piece.size() - 2, cum.size());
    double area = 0.0;
    for (std::size_t k = 0; k < fans; ++k) {
      area += std::abs(signed_area({piece[0], piece[k + 1], piece[k + 2]}));
      cum[k] = area;
    }
    if (!(area > 0.0)) return;
    ++stats_.pieces;
    const std::uint64_t key = mix(mix(mix(seed_) ^ static_cast<std::uint64_t>(emitter)) ^
                                  (static_cast<std::uint64_t>(reflector + 1) << 32 | pixel));
    const double r1 = unit(key), r2 = unit(mix(key));
    for (unsigned s = 0; s < samples_; ++s) {
      const double u = std::min((s + r1) / samples_, 1.0 - 0x1.0p-53) * area;
      std::size_t k = 0;
      while (k + 1 < fans && cum[k] <= u) ++k;
      const double lo = k ? cum[k - 1] : 0.0;
      const double t = cum[k] > lo ? std::clamp((u - lo) / (cum[k] - lo), 0.0, 1.0) : 0.5;
      double v = r2 + 0.6180339887498949 * s;
      v -= std::floor(v);
      const double su = std::sqrt(t);
      const dvec2 p = (1.0 - su) * piece[0] + su * (1.0 - v) * piece[k + 1] + su * v * piece[k + 2];
      RgEmitterSample e{};
      e.x = static_cast<float>(p.x);
      e.y = static_cast<float>(p.y);
      e.emitter = emitter;
      e.reflector = reflector;
      e.weight = static_cast<float>(area / samples_);
      e.pixel = pixel;
      pending_.push_back(e);
    }
    if (pending_.size() >= kBatch) flush();
  }

  const ClContext& cl_;
  const ClScene& cs_;
  ClProgram prog_;
  ClKernel kernel_;
  ClMem cam_;
  unsigned samples_, seed_;
  Image& emitted_;
  EmitterImages& stats_;
  std::vector<RgEmitterSample> pending_;
};

// The triangle's corners as bits, sorted, and for `oriented` which way it is wound:
// equal for copies of one triangle (oriented: facing the same way).
std::array<std::uint32_t, 10> coincident_key(const RgTriangle& t, bool oriented) {
  std::array<std::array<std::uint32_t, 3>, 3> v;
  const float* c[3] = {t.v0, t.v1, t.v2};
  for (int i = 0; i < 3; ++i)
    for (int a = 0; a < 3; ++a) std::memcpy(&v[i][a], &c[i][a], sizeof(float));
  std::array<int, 3> order = {0, 1, 2};
  std::sort(order.begin(), order.end(), [&](int a, int b) { return v[a] < v[b]; });
  std::array<std::uint32_t, 10> key{};
  for (int i = 0; i < 3; ++i)
    for (int a = 0; a < 3; ++a) key[3 * i + a] = v[order[i]][a];
  // Sorted corners are a rotation of (v0, v1, v2) or of its reverse.
  const bool rotation = (order[1] - order[0] + 3) % 3 == 1;
  key[9] = oriented && rotation ? 1u : 0u;
  return key;
}

bool emits(const RgMaterial& m) {
  return m.emission[0] > 0.0f || m.emission[1] > 0.0f || m.emission[2] > 0.0f;
}

}  // namespace

EmitterImages emitter_images(const ClContext& cl, const ClScene& cs, const Scene& scene, int width,
                             int height, unsigned seed, const EmitterImageSettings& settings) {
  EmitterImages out;
  out.emitted = Image(width, height);
  const RgCamera cam = make_camera(scene.camera, width, height);
  // Anything nearer than the ray epsilon is inside the camera's own offset.
  const ImagePlane plane(cam, cs.arrays.ray_epsilon);

  // A copy of a triangle in the same place would add its image again where a camera ray
  // meets one surface: a mirror modelled two-sided as two triangles back to back (both
  // reflect), an emitter given twice facing the same way. One of each is kept.
  std::vector<int> emitters, reflectors;
  std::set<std::array<std::uint32_t, 10>> seen_emitters, seen_reflectors;
  for (std::size_t i = 0; i < scene.triangles.size(); ++i) {
    const RgMaterial& m = scene.materials[scene.tri_material[i]];
    const RgTriangle& t = scene.triangles[i];
    if (emits(m) && seen_emitters.insert(coincident_key(t, true)).second)
      emitters.push_back(static_cast<int>(i));
    if ((m.type == RG_MAT_MIRROR || m.type == RG_MAT_GLASS) &&
        seen_reflectors.insert(coincident_key(t, false)).second)
      reflectors.push_back(static_cast<int>(i));
  }
  if (emitters.empty()) return out;
  Batches batches(cl, cs, cam, settings.samples_per_piece, seed, out.emitted, out);

  // Seen directly: the emitter's front face toward the eye.
  for (int e : emitters) {
    const RgTriangle& t = scene.triangles[e];
    if (glm::dot(front_normal(t), plane.eye - to_dvec3(t.v0)) <= 0.0) continue;
    const std::vector<dvec2> img = plane.image_of(corners(t));
    if (!img.empty()) batches.add(img, cs.arrays.scene_to_bvh[e], -1);
  }

  // Seen in a reflector: the part of the emitter on the eye's side of the reflector's
  // plane, mirrored to the far side, seen through the reflector's own image. Emitters
  // are first culled by their bounding spheres against the pyramid from the virtual eye
  // through the reflector (where a point must be for its mirror image to show in it),
  // so the pairs cost a few dot products each unless they can be seen.
  struct Sphere {
    dvec3 c;
    double r;
  };
  std::vector<Sphere> bounds;
  for (int e : emitters) {
    const std::vector<dvec3> v = corners(scene.triangles[e]);
    const dvec3 c = (v[0] + v[1] + v[2]) / 3.0;
    bounds.push_back(
        {c, std::max({glm::length(v[0] - c), glm::length(v[1] - c), glm::length(v[2] - c)})});
  }
  for (int r : settings.reflections ? reflectors : std::vector<int>()) {
    const RgTriangle& m = scene.triangles[r];
    const std::vector<dvec2> window = plane.image_of(corners(m));
    if (window.empty()) continue;
    const dvec3 n = front_normal(m), m0 = to_dvec3(m.v0);
    const double eye_side = glm::dot(plane.eye - m0, n);
    if (eye_side == 0.0) continue;  // edge-on: covers no area
    const dvec3 virtual_eye = plane.eye - 2.0 * eye_side * n;
    const dvec3 toward_eye = eye_side > 0.0 ? n : -n;
    // The pyramid's side planes, normals pointing in.
    const std::vector<dvec3> mv = corners(m);
    const dvec3 inside = (mv[0] + mv[1] + mv[2]) / 3.0;
    std::array<dvec3, 3> side;
    for (int k = 0; k < 3; ++k) {
      side[k] = glm::cross(mv[k] - virtual_eye, mv[(k + 1) % 3] - virtual_eye);
      if (glm::dot(side[k], inside - virtual_eye) < 0.0) side[k] = -side[k];
    }
    for (std::size_t ei = 0; ei < emitters.size(); ++ei) {
      const int e = emitters[ei];
      if (e == r) continue;
      const Sphere& b = bounds[ei];
      if (glm::dot(b.c - m0, toward_eye) < -b.r) continue;
      bool outside = false;
      for (const dvec3& sn : side)
        outside = outside || glm::dot(b.c - virtual_eye, sn) < -b.r * glm::length(sn);
      if (outside) continue;
      const RgTriangle& t = scene.triangles[e];
      if (glm::dot(front_normal(t), virtual_eye - to_dvec3(t.v0)) <= 0.0) continue;
      std::vector<dvec3> near_side = clip(corners(t), [&](const dvec3& p) {
        return glm::dot(p - m0, n) * (eye_side > 0.0 ? 1.0 : -1.0);
      });
      if (near_side.size() < 3) continue;
      for (dvec3& p : near_side) p -= 2.0 * glm::dot(p - m0, n) * n;
      std::vector<dvec2> img = plane.image_of(near_side);
      if (img.empty()) continue;
      img = intersect(std::move(img), window);
      if (!img.empty()) batches.add(img, cs.arrays.scene_to_bvh[e], cs.arrays.scene_to_bvh[r]);
    }
  }
  batches.flush();
  return out;
}

}  // namespace rg
