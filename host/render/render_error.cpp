// The render's relMSE from its halves' differences (host/render/render_error.h).
//
// The decay exponents that chose p = 1.5, measured with `rastergi render
// scenes/cornell-box` at the defaults but for the budget named, from the stage source's
// mean weighted D^2 (H, which falls as N^-p like V): light samples 16 / 64 / 256 gave H =
// 1.68e-4 / 4.41e-5 / 5.67e-6 (p = 0.96, then 1.48); gather directions 64 / 256 / 1024
// gave 3.85e-3 / 3.32e-4 / 7.12e-5 (p = 1.77, then 1.11).
#include "host/render/render_error.h"

#include <algorithm>
#include <cmath>

#include "host/base/error.h"

namespace rg {
namespace {

// 2^p - 1 (render_error.h): p = 1.5 for the stages' stratified sets; 1 for the photons
// and for the pixel samples, whose halves are independent.
const double kStratified = std::pow(2.0, 1.5) - 1.0;
constexpr double kIndependent = 1.0;

double stratification(bool stages, std::size_t term) {
  return stages && term != RG_TERM_CAUSTIC ? kStratified : kIndependent;
}

// The mean of weights[i] * (sum over the images of d[i] / sqrt(c))^2 over the pixels and
// channels, where each image's c is its own: a source's relMSE against the image the
// weights come from. Images that are empty count as 0.
double source_relmse(const Image& x, const std::vector<std::pair<const Image*, double>>& images) {
  std::vector<double> d;
  for (const auto& [img, c] : images) {
    if (img->rgb.empty()) continue;
    if (img->rgb.size() != x.rgb.size())
      throw Error("internal error: a noise image differs in size from the render");
    if (d.empty()) d.assign(x.rgb.size(), 0.0);
    const double scale = 1.0 / std::sqrt(c);
    for (std::size_t i = 0; i < d.size(); ++i) d[i] += scale * img->rgb[i];
  }
  if (d.empty()) return 0.0;
  double sum = 0.0;
  for (std::size_t i = 0; i < d.size(); ++i) {
    const double v = x.rgb[i];
    sum += d[i] * d[i] / (v * v + 0.01);
  }
  return sum / static_cast<double>(d.size());
}

// The mean of weights[i] * (b[i]^2 - n[i]^2), at least 0: the blur's relMSE against x.
double blur_relmse(const Image& x, const Image& b, const Image& n) {
  if (b.rgb.empty()) return 0.0;
  if (b.rgb.size() != x.rgb.size() || n.rgb.size() != x.rgb.size())
    throw Error("internal error: a blur image differs in size from the render");
  double sum = 0.0;
  for (std::size_t i = 0; i < x.rgb.size(); ++i) {
    const double v = x.rgb[i];
    sum += (double(b.rgb[i]) * b.rgb[i] - double(n.rgb[i]) * n.rgb[i]) / (v * v + 0.01);
  }
  return std::max(sum / static_cast<double>(x.rgb.size()), 0.0);
}

}  // namespace

ErrorEstimate estimate_error(const TermImages& terms, const Image& total,
                             const NoiseImages& noise) {
  ErrorEstimate out;
  for (const TermImages* source : {&noise.stages, &noise.pixels}) {
    const bool stages = source == &noise.stages;
    std::vector<std::pair<const Image*, double>> all;
    for (std::size_t t = 0; t < terms.size(); ++t) {
      const std::pair<const Image*, double> own{&(*source)[t], stratification(stages, t)};
      out.terms[t] += source_relmse(terms[t], {own});
      if (stages) out.stages_in_total[t] = source_relmse(total, {own});
      all.push_back(own);
    }
    (stages ? out.stages : out.pixels) = source_relmse(total, all);
  }
  out.terms[RG_TERM_CAUSTIC] += blur_relmse(terms[RG_TERM_CAUSTIC], noise.blur, noise.blur_noise);
  out.blur = blur_relmse(total, noise.blur, noise.blur_noise);
  out.total = out.stages + out.pixels + out.blur;
  return out;
}
std::vector<float> pixel_half_factors(const std::vector<RgCameraSample>& samples,
                                      const std::vector<rg_u32>& first_point,
                                      std::size_t num_points, std::size_t num_pixels) {
  if (first_point.size() != samples.size())
    throw Error("internal error: gather points' first points and camera samples differ in count");
  std::vector<rg_u32> rank(samples.size()), count(num_pixels, 0);
  for (std::size_t s = 0; s < samples.size(); ++s)
    rank[s] = count[static_cast<std::size_t>(samples[s].pixel)]++;
  std::vector<float> out(num_points, 0.0f);
  for (std::size_t s = 0; s < samples.size(); ++s) {
    const rg_u32 n = count[static_cast<std::size_t>(samples[s].pixel)];
    if (n < 2) continue;
    const float n_a = static_cast<float>((n + 1) / 2), n_b = static_cast<float>(n / 2);
    const float f = rank[s] < (n + 1) / 2 ? std::sqrt(n_b / n_a) : -std::sqrt(n_a / n_b);
    const std::size_t end = s + 1 < samples.size() ? first_point[s + 1] : num_points;
    for (std::size_t i = first_point[s]; i < end; ++i) out[i] = f;
  }
  return out;
}

}  // namespace rg
