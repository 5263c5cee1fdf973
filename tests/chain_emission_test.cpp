// The emitted term along specular chains (chain_emission in gather_points.h): a light
// seen only through a glass slab, from a size far below a pixel to several pixels; and a
// glass strip narrower than a pixel in front of a large light, met by no camera sample;
// and the chains kept between a render to a target's rounds (RenderReuse, render.h).
//
// The expected image is known in closed form against the same light seen directly,
// whose image the emitters' images give exactly (emitter_images.h): a slab of
// thickness d and index n between the eye and a light on its axis at distance L moves
// the light's apparent place d (1 - 1/n) nearer (paraxial optics), so its image's area
// grows by (L / (L - d (1 - 1/n)))^2, and passes T = (1 - F)^2 (1 + F^2) of its radiance
// at normal incidence (F = ((n - 1) / (n + 1))^2: straight through, and once round inside,
// the last round trip above the chains' weight cut of 1e-3).
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>

#include "host/base/image.h"
#include "host/base/metrics.h"
#include "host/opencl/cl_context.h"
#include "host/opencl/cl_scene.h"
#include "host/render/render.h"
#include "host/scene/scene.h"
#include "host/stages/primary/gather_points.h"
#include "tests/test_scenes.h"
#include "vk/context.h"

namespace rg {
namespace {

constexpr double kEye = 1.0;    // eye to light, along the axis
constexpr double kSlab = 0.01;  // the slab's thickness
constexpr double kIor = 1.5;

using V3 = std::array<double, 3>;

// The OBJ of the scenes below, quad by quad, and the scene around it: the camera at
// z = -1 looking along +z at the origin, 16 cm across there.
class SceneText {
 public:
  // Corners in order, counter-clockwise seen from the quad's front.
  void quad(const char* mtl, const std::array<V3, 4>& q) {
    obj_ << "usemtl " << mtl << "\n";
    for (const V3& v : q) obj_ << "v " << v[0] << " " << v[1] << " " << v[2] << "\n";
    obj_ << "f " << nv_ + 1 << " " << nv_ + 2 << " " << nv_ + 3 << " " << nv_ + 4 << "\n";
    nv_ += 4;
  }
  // The axis-aligned quad [x0, x1] x [y0, y1] at z, facing -z or +z.
  void quad_z(const char* mtl, double x0, double y0, double x1, double y1, double z,
              bool face_minus_z) {
    if (face_minus_z)
      quad(mtl, {{{x0, y0, z}, {x0, y1, z}, {x1, y1, z}, {x1, y0, z}}});
    else
      quad(mtl, {{{x0, y0, z}, {x1, y0, z}, {x1, y1, z}, {x0, y1, z}}});
  }
  Scene scene(int res) const {
    test::MemoryFiles m;
    m.files["s/s.obj"] = "mtllib s.mtl\n" + obj_.str();
    m.files["s/s.mtl"] =
        "newmtl light\nKd 0 0 0\nKe 10 10 10\nnewmtl wall\nKd 0.5 0.5 0.5\n"
        "newmtl glass\nillum 7\nNi 1.5\nTf 1 1 1\nnewmtl mirror\nillum 5\nKs 0.9 0.9 0.9\n";
    const double fov = 2.0 * std::atan(0.08 / kEye) * 180.0 / 3.14159265358979;
    m.files["s/scene.json"] =
        R"({"obj": "s.obj", "camera": {"eye": [0, 0, -1], "look_at": [0, 0, 0], "up": [0, 1, 0],
        "fov_y": )" +
        std::to_string(fov) + R"(}, "resolution": [)" + std::to_string(res) + ", " +
        std::to_string(res) + "]}";
    return load_scene_from(m, "s/scene.json");
  }

 private:
  std::ostringstream obj_;
  int nv_ = 0;
};

struct Slab {
  double half_width = 0.03, half_height = 0.03, thickness = kSlab;
};

// A square light of side `size` at the origin facing -z, seen from z = -1, and with
// `slab` a glass slab (by default 6 cm x 6 cm, 1 cm thick) from z = -0.3. An unlit wall
// behind the light gives the photons a surface.
Scene slab_scene(double size, bool slab, int res, const Slab& g = {}) {
  SceneText t;
  t.quad_z("light", -size / 2, -size / 2, size / 2, size / 2, 0.0, true);
  t.quad_z("wall", -1, -1, 1, 1, 0.01, true);
  if (slab) {
    const double hx = g.half_width, hy = g.half_height, z0 = -0.3, z1 = z0 + g.thickness;
    t.quad_z("glass", -hx, -hy, hx, hy, z0, true);   // front, facing the eye
    t.quad_z("glass", -hx, -hy, hx, hy, z1, false);  // back, facing the light
    const double c[4][2] = {{-hx, -hy}, {hx, -hy}, {hx, hy}, {-hx, hy}};
    for (int i = 0; i < 4; ++i) {  // the four sides, facing out
      const double* a = c[i];
      const double* b = c[(i + 1) % 4];
      t.quad("glass", {{{a[0], a[1], z0}, {b[0], b[1], z0}, {b[0], b[1], z1}, {a[0], a[1], z1}}});
    }
  }
  return t.scene(res);
}

// Only the emitted term is read: the other stages run at a fraction of their cost.
double emitted_mean(const Scene& s, bool aim) {
  RenderOptions o;
  o.photons.global_photons = o.photons.caustic_photons = 1000;
  o.light_samples = 1;
  o.directions = 4;
  o.gather.aim_emission = aim;
  const RenderResult r = test::render_checked(s, o);
  const Image& e = r.terms[RG_TERM_EMITTED];
  return flux_stats(e, e).mean[0];
}

// The slab's transmittance at normal incidence, as the chains sum it.
double slab_transmittance() {
  const double f = std::pow((kIor - 1.0) / (kIor + 1.0), 2.0);
  return (1.0 - f) * (1.0 - f) * (1.0 + f * f);
}

double expected_ratio() {
  const double shift = kSlab * (1.0 - 1.0 / kIor);
  return slab_transmittance() * std::pow(kEye / (kEye - shift), 2.0);
}

// From a light of 1/1000 of a pixel's area to one of 4 pixels, at 16^2 and 64^2 (pixels
// of 1 cm and 2.5 mm at the light): through the slab, the emitted term's image mean is
// the closed form's ratio to the light seen directly within 0.5%. Without aiming, the
// 64 uniform samples a pixel meet the smallest light in about 0.06 samples (printed, not
// held: a miss is what the aiming is for).
TEST(ChainEmission, LightsBelowAPixelThroughGlassKeepTheirFlux) {
  const double want = expected_ratio();
  for (int res : {16, 64})
    for (double size : {0.000316, 0.002, 0.02}) {
      const double direct = emitted_mean(slab_scene(size, false, res), true);
      ASSERT_GT(direct, 0.0);
      const double aimed = emitted_mean(slab_scene(size, true, res), true) / direct;
      const double uniform = emitted_mean(slab_scene(size, true, res), false) / direct;
      std::printf(
          "%dx%d, light %.4g m: through glass / direct %.5f aimed, %.5f uniform, "
          "%.5f expected\n",
          res, res, size, aimed, uniform, want);
      EXPECT_NEAR(aimed / want, 1.0, 0.005) << res << " " << size;
    }
}

// A periscope: a mirror at 45 degrees 1 m in front of the eye sends the view 30 cm up
// to another that sends it on, to a square light of side `size` facing back along it
// (its twice-mirrored image lies 2 m straight ahead). Neither the light nor the upper
// mirror is in view directly, and the light's image in the lower mirror alone is out
// of view too, so all of its light comes through two reflections: chain emission.
Scene periscope_scene(double size, int res) {
  SceneText t;
  const double h = 0.03, r = h / std::sqrt(2.0), l = size / 2;
  // Both mirrors span x and (0, 1, 1); their winding does not matter (both sides reflect).
  t.quad("mirror", {{{-h, -r, -r}, {h, -r, -r}, {h, r, r}, {-h, r, r}}});
  t.quad("mirror", {{{-h, 0.3 - r, -r}, {h, 0.3 - r, -r}, {h, 0.3 + r, r}, {-h, 0.3 + r, r}}});
  t.quad_z("light", -l, 0.3 - l, l, 0.3 + l, 0.7, true);
  t.quad_z("wall", -1, -1, 1, 1, 1.5, true);
  return t.scene(res);
}

// Through the periscope the light's image is its own square seen face-on from 2 m
// (size / (4 tan(fov / 2)) pixels of an image `res` wide for each side), times the
// mirrors' 0.9 twice, so the emitted image's mean is 0.81 Le size^2 / (16 tan^2(fov / 2))
// at any resolution. From 1/1000 of a pixel up, within 0.5%: the differentials through
// two reflections place the light's image in its pixels.
TEST(ChainEmission, LightsBelowAPixelAfterTwoReflectionsKeepTheirFlux) {
  for (int res : {16, 64})
    for (double size : {0.000632, 0.004, 0.04}) {
      const double want = 0.81 * 10.0 * size * size / (16.0 * 0.08 * 0.08);
      const Scene s = periscope_scene(size, res);
      const double aimed = emitted_mean(s, true) / want;
      const double uniform = emitted_mean(s, false) / want;
      std::printf("%dx%d, light %.4g m: emitted / expected %.5f aimed, %.5f uniform\n", res, res,
                  size, aimed, uniform);
      EXPECT_NEAR(aimed, 1.0, 0.005) << res << " " << size;
    }
}

// A glass strip 1 mm thick and 6 cm tall, from 1/100 of a pixel wide to 2 pixels, in
// front of a light 20 cm across: every camera ray through its front face leaves by its
// back face to the light, so the chains' emission summed over the image is Le T times
// the front face's image area (0.7 m from the eye). No camera sample is given, so no
// pixel has a sampled neighbour that sees glass: the pixels come from the faces' exact
// images, and those the strip covers little of sample its pieces. Within 1%; uniform
// samples alone (printed) meet the narrowest strip in about 0.6 samples a pixel.
TEST(ChainEmission, GlassNarrowerThanAPixelWithNoSampledNeighbourShowsTheLight) {
  ClContext cl;
  for (int res : {16, 64})
    for (double w : {0.00007, 0.0007, 0.014}) {
      Slab g;
      g.half_width = w / 2;
      g.thickness = 0.001;
      const Scene s = slab_scene(0.2, true, res, g);
      const ClScene cs(cl, s);
      const double px_per_m = res / (2.0 * 0.7 * 0.08);  // at the front face
      const double want = 10.0 * slab_transmittance() * (w * px_per_m) * (0.06 * px_per_m);
      double got[2];
      for (int aim = 0; aim < 2; ++aim) {
        GatherSettings gs;
        gs.aim_emission = aim;
        const ChainEmission e = chain_emission(cl, cs, s, {}, {}, res, res, gs, 1);
        ASSERT_GT(e.pixels, 0u);
        double sum = 0.0;
        for (std::size_t i = 0; i < e.emitted.rgb.size(); i += 3) sum += e.emitted.rgb[i];
        got[aim] = sum / want;
      }
      std::printf("%dx%d, strip %.3g px wide: chain emission / expected %.5f aimed, %.5f uniform\n",
                  res, res, w * px_per_m, got[1], got[0]);
      EXPECT_NEAR(got[1], 1.0, 0.01) << res << " " << w;
    }
}

// A render to a target keeps the chains' emission between its rounds (RenderReuse): what
// a render takes from one at other budgets (AA +8, then +2 and more directions) is, bit
// for bit, what a fresh render traces; a reuse of another seed is not taken.
TEST(ChainEmission, ReusedBetweenRendersAsIfTracedAgain) {
  const Scene s = load_scene(test::source_path("scenes/cornell-caustics"));
  vk::Context vk({"", true});
  ClContext cl;
  RenderOptions o;
  o.width = o.height = 48;
  o.light_samples = 4;
  o.directions = 16;
  o.photons.global_photons = o.photons.caustic_photons = 20000;
  o.aa.extra = 8;
  RenderReuse reuse;
  const RenderResult first = render(vk, cl, s, o, &reuse);
  o.aa.extra = 2;
  o.directions = 32;
  const RenderResult fresh = render(vk, cl, s, o);
  const RenderResult again = render(vk, cl, s, o, &reuse);
  EXPECT_EQ(first.chain_emission_reused, 0u);
  EXPECT_EQ(fresh.chain_emission_reused, 0u);
  ASSERT_GT(fresh.chain_emission_pixels, 100u);
  EXPECT_EQ(again.chain_emission_pixels, fresh.chain_emission_pixels);
  // AA +2 sees the sphere in a few pixels fewer or more than +8 did: those are traced.
  EXPECT_GT(10 * again.chain_emission_reused, 9 * again.chain_emission_pixels);
  std::printf("chain pixels %zu, %zu of them reused\n", again.chain_emission_pixels,
              again.chain_emission_reused);
  EXPECT_EQ(again.terms[RG_TERM_EMITTED].rgb, fresh.terms[RG_TERM_EMITTED].rgb);
  EXPECT_EQ(again.noise.stages[RG_TERM_EMITTED].rgb, fresh.noise.stages[RG_TERM_EMITTED].rgb);
  o.seed = 2;
  EXPECT_EQ(render(vk, cl, s, o, &reuse).chain_emission_reused, 0u);
  EXPECT_EQ(vk.validation_message_count(), 0u);
}

}  // namespace
}  // namespace rg
