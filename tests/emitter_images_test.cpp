// The emitters' images against an independent integral: a pixel's emitted value is Le
// times the image-plane area its camera rays reach the emitter through, so the image's
// sum (in pixel units) is Le times the emitter's projected area, which
// test::unhidden_emitter_flux integrates over the emitter by the midpoint rule (no
// clipping), at every resolution from 32^2 to 512^2: the light is far smaller than a
// pixel at the low ones and covers a few at the high ones.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <glm/glm.hpp>
#include <utility>

#include "host/opencl/cl_context.h"
#include "host/opencl/cl_scene.h"
#include "host/scene/scene.h"
#include "host/stages/primary/emitter_images.h"
#include "tests/test_scenes.h"

namespace rg {
namespace {

RgTriangle tri(glm::dvec3 a, glm::dvec3 b, glm::dvec3 c) {
  RgTriangle t{};
  for (int i = 0; i < 3; ++i) {
    t.v0[i] = static_cast<float>(a[i]);
    t.v1[i] = static_cast<float>(b[i]);
    t.v2[i] = static_cast<float>(c[i]);
  }
  return t;
}

RgMaterial material(int type, glm::vec3 color, glm::vec3 emission) {
  RgMaterial m{};
  for (int c = 0; c < 3; ++c) m.color[c] = color[c], m.emission[c] = emission[c];
  m.type = type;
  m.ior = 1.5f;
  return m;
}

// A parallelogram at `o` spanned by u and v (front face along u x v), as two triangles.
void add_quad(Scene& s, glm::dvec3 o, glm::dvec3 u, glm::dvec3 v, int mat) {
  s.triangles.push_back(tri(o, o + u, o + u + v));
  s.triangles.push_back(tri(o, o + u + v, o + v));
  for (int i = 0; i < 2; ++i) s.tri_material.push_back(mat), s.tri_object.push_back(0);
}

const glm::vec3 kLe{40.0f, 20.0f, 10.0f};
constexpr int kWall = 0, kLight = 1;

// Camera at (0, 0, 3) looking down -z; a large wall (material 0) at z = -1 behind
// everything, so the scene has extent.
Scene base_scene(const RgMaterial& wall) {
  Scene s;
  s.object_names = {"all"};
  s.materials = {wall, material(RG_MAT_DIFFUSE, {0, 0, 0}, kLe)};
  s.material_names = {"wall", "light"};
  add_quad(s, {-3, -3, -1}, {6, 0, 0}, {0, 6, 0}, kWall);
  s.camera.eye = {0, 0, 3};
  s.camera.look_at = {0, 0, 0};
  s.camera.up = {0, 1, 0};
  s.camera.fov_y_deg = 40.0f;
  return s;
}

// A 4 mm light facing the camera near the image's corner, off any pixel grid.
const glm::dvec3 kLightO{-0.6137, 0.4321, 0.0}, kLightU{0.004, 0, 0}, kLightV{0, 0.004, 0};

Scene direct_scene() {
  Scene s = base_scene(material(RG_MAT_DIFFUSE, {0.5f, 0.5f, 0.5f}, {0, 0, 0}));
  add_quad(s, kLightO, kLightU, kLightV, kLight);
  return s;
}

// The scene with only its lights (what unhidden_emitter_flux should integrate).
Scene lights_of(const Scene& s) {
  Scene out = s;
  out.triangles.clear();
  out.tri_material.clear();
  for (std::size_t i = 0; i < s.triangles.size(); ++i)
    if (s.tri_material[i] == kLight) {
      out.triangles.push_back(s.triangles[i]);
      out.tri_material.push_back(kLight);
    }
  return out;
}

glm::dvec3 image_sum(const Image& img) {
  glm::dvec3 s(0.0);
  for (std::size_t p = 0; p < img.pixels(); ++p)
    for (int c = 0; c < 3; ++c) s[c] += img.rgb[3 * p + c];
  return s;
}

// The image's sum against `expected` (per channel), relative.
void expect_flux(const Image& img, const std::array<double, 3>& expected, double tolerance,
                 const char* what) {
  const glm::dvec3 s = image_sum(img);
  for (int c = 0; c < 3; ++c)
    EXPECT_NEAR(s[c] / expected[c], 1.0, tolerance)
        << what << " at " << img.width << "x" << img.height << ", channel " << c;
}

TEST(EmitterImages, SubPixelLightSeenDirectlyHasItsExactFluxAtEveryResolution) {
  const Scene s = direct_scene();
  ClContext cl;
  const ClScene cs(cl, s);
  for (int res : {32, 48, 64, 128, 256, 512}) {
    const EmitterImages e = emitter_images(cl, cs, s, res, res, 1);
    const std::array<double, 3> flux = test::unhidden_emitter_flux(s, res);
    std::printf("%dx%d: light covers %.4f pixels, %zu pieces\n", res, res, flux[0] / kLe[0],
                e.pieces);
    expect_flux(e.emitted, flux, 1e-4, "direct");
    // Every value is Le times a covered fraction of its pixel.
    for (float v : e.emitted.rgb) EXPECT_LE(v, kLe[0] * 1.0001f);
  }
  // Not square: the same light in a 96 x 32 image.
  const EmitterImages wide = emitter_images(cl, cs, s, 96, 32, 1);
  expect_flux(wide.emitted, test::unhidden_emitter_flux(s, 32), 1e-4, "direct, 96x32");
}

TEST(EmitterImages, LightFacingAwayAndLightBehindTheCameraGiveNothing) {
  Scene s = direct_scene();
  for (std::size_t i = 0; i < s.triangles.size(); ++i)  // turned around
    if (s.tri_material[i] == kLight) std::swap(s.triangles[i].v1, s.triangles[i].v2);
  add_quad(s, {-0.2, -0.2, 4.0}, {0, 0.4, 0}, {0.4, 0, 0}, kLight);  // faces the eye, behind it
  ClContext cl;
  const ClScene cs(cl, s);
  const EmitterImages e = emitter_images(cl, cs, s, 64, 64, 1);
  EXPECT_EQ(image_sum(e.emitted), glm::dvec3(0.0));
}

// A bar between eye and light whose edge lies in the plane through the eye and the
// light's middle hides the light's left half, wherever the pixel grid falls. The
// visibility rays are random within each piece, so the flux (that of the right half)
// is held to a few per cent, averaged over seeds.
TEST(EmitterImages, HalfHiddenLightGivesHalfItsFlux) {
  Scene s = direct_scene();
  const double mid_x = kLightO.x + 0.5 * kLightU.x;
  add_quad(s, {0.5 * mid_x - 1.0, -3, 1.5}, {1.0, 0, 0}, {0, 6, 0}, kWall);  // eye at x = 0
  Scene right_half = base_scene(s.materials[kWall]);
  add_quad(right_half, kLightO + 0.5 * kLightU, 0.5 * kLightU, kLightV, kLight);
  ClContext cl;
  const ClScene cs(cl, s);
  // Each seed's estimate is unbiased; 64 rays a piece and 32 seeds leave about 1.5%
  // noise (measured: 1.2% and 1.0% above at 32^2 and 256^2 with 4 rays and 512 seeds).
  for (int res : {32, 256}) {
    Image mean(res, res);
    const int seeds = 32;
    for (int seed = 1; seed <= seeds; ++seed) {
      const EmitterImages e = emitter_images(cl, cs, s, res, res, seed, {.samples_per_piece = 64});
      for (std::size_t i = 0; i < mean.rgb.size(); ++i) mean.rgb[i] += e.emitted.rgb[i] / seeds;
    }
    const std::array<double, 3> flux = test::unhidden_emitter_flux(lights_of(right_half), res);
    std::printf("%dx%d: visible flux / expected %.4f\n", res, res, image_sum(mean)[0] / flux[0]);
    expect_flux(mean, flux, 0.05, "half hidden");
  }
}

// A light in front of a mirror wall, facing it: the camera sees only its mirror image,
// which is the light reflected in the mirror's plane (facing the camera), times the
// mirror's reflectance.
TEST(EmitterImages, LightSeenInAMirrorHasTheMirrorImagesFlux) {
  const glm::vec3 rho{0.9f, 0.8f, 0.7f};
  Scene s = base_scene(material(RG_MAT_MIRROR, rho, {0, 0, 0}));
  const glm::dvec3 o{0.3137, -0.2219, 0.5}, u{0, 0.004, 0}, v{0.004, 0, 0};  // faces -z
  add_quad(s, o, u, v, kLight);
  // Mirrored in z = -1 (z -> -2 - z), u and v swapped so that it faces +z.
  Scene image = base_scene(s.materials[kWall]);
  add_quad(image, {o.x, o.y, -2.0 - o.z}, v, u, kLight);
  // The same mirror again, wound the other way in the same plane (a two-sided mirror
  // modelled as two triangles a side): the light must still be reflected once.
  Scene twice = s;
  add_quad(twice, {-3, -3, -1}, {0, 6, 0}, {6, 0, 0}, kWall);
  ClContext cl;
  for (const Scene* scene : {&s, &twice}) {
    const ClScene cs(cl, *scene);
    for (int res : {32, 128, 512}) {
      const EmitterImages e = emitter_images(cl, cs, *scene, res, res, 1);
      std::array<double, 3> flux = test::unhidden_emitter_flux(lights_of(image), res);
      for (int c = 0; c < 3; ++c) flux[c] *= rho[c];
      expect_flux(e.emitted, flux, 1e-4, scene == &s ? "mirror image" : "doubled mirror");
    }
  }
  // Chains of depth 0 see no reflection.
  const ClScene cs(cl, s);
  EXPECT_EQ(image_sum(emitter_images(cl, cs, s, 64, 64, 1, {.reflections = false}).emitted),
            glm::dvec3(0.0));
}

}  // namespace
}  // namespace rg
