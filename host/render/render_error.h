// The render's estimate of its own error, without a reference. Two sources of error are
// split into halves, and for each the render keeps, per term, an image D of (about) half
// the difference of the two halves' estimates:
//  - the stages: each stage's estimate at a gather point sums its samples (light samples,
//    gather directions, photons by path), and those of even and of odd index are the
//    halves, each a well-spread set of its own; the stage returns its D per point and the
//    render splats it like the values. The terms' streams are independent, so the total's
//    D is the sum of the terms';
//  - the pixel samples: in a pixel of n >= 2 camera samples (selective AA, or --spp),
//    its first n_A = ceil(n/2) and the other n_B, two runs of the R2 sequence from
//    independent random starts (camera_samples, selective_aa.h); D is sqrt(n_A n_B) / n
//    times the difference of the halves' means, whose E[D^2] is the pixel's variance for
//    independent halves whose variance goes as 1 / their count. Shared by all terms, so
//    for the total too their D's add first.
//
// For the stages the variance V(N) of an estimate of N samples is not E[D^2], as it is
// for the pixels' independent halves: the halves of one stratified set interleave. For
// halves of equal variance, V(N) = V(N/2) - E[D^2] exactly; where V falls as N^-p, that is
// V(N) = E[D^2] / (2^p - 1). p is 1 for independent samples and about 2 for
// well-stratified ones with edges (the shadows, silhouettes and caustics that carry our
// error); measured on the Cornell box by halving each budget, the light samples give 1.0
// to 1.5 and the gather directions 1.1 to 1.8 (render_error.cpp). So the estimate takes
// p = 1.5, off by at most a factor 1.8 either way for any p in [1, 2]. The photons are the
// exception, p = 1: a k-NN estimate's noise is set by its k, not by the photon count (on
// cornell-caustics the caustic term's mean weighted D^2 moves by under 1.2% from 250k to
// 4M caustic photons, while the other budgets' falls as N^-p), and its halves are two
// thinnings of the photons in its ball, independent for a Poisson process. (Measuring p
// per render from quarters did not work: a spherical Fibonacci set's every fourth point
// is no longer well spread, so its quarters' differences overstate p.) The pixel samples
// were one run of the sequence, split by even and odd rank, until the even ranks of 9
// were found all in the pixel's upper half and the odd ones in its lower half: along a
// horizontal edge their difference overstated the error 7-fold (selective_aa.h).
//
// Each source's relMSE is then the mean of D^2 / (2^p - 1) (p = 1 for the pixels),
// weighted as relmse() weighs (metrics.h, with the render's own value in place of the
// reference's), and the sources' relMSEs add.
//
// One bias is in it too: the caustic estimates' blur. Each estimate that chose its radius
// among several (cl/photon_density.cl) gives its bias from the estimates at two radii, b,
// and that bias's own half difference n, both splatted like the values; per pixel
// B^2 - N^2 is the product of the two photon halves' blurs, whose mean is the square of
// the blur's mean, so the mean of the weighted B^2 - N^2 (held at 0 or above) estimates
// the blur's relMSE without its noise counted twice. The other biases (the lattice's, the
// global map's k-NN radius, the gather's texels) and the error of pixels sampled once
// (edges the AA mask misses) are not in it.
#pragma once

#include <array>
#include <vector>

#include "cl/shared_types.h"
#include "host/base/image.h"
#include "host/base/output.h"

namespace rg {

struct ErrorEstimate {
  std::array<double, RG_NUM_TERMS> terms{};  // relMSE per term, in RG_TERM_* order
  double total = 0.0;
  // The total's share from each source, and from the caustic estimates' blur.
  double stages = 0.0, pixels = 0.0, blur = 0.0;
  // Each term's stage noise weighed as the total is (its part of `stages`, whose terms'
  // streams are independent): what a term's own budget can buy off the total.
  std::array<double, RG_NUM_TERMS> stages_in_total{};
};

// Per term, each source's D; an empty image where a term has none from the source (the
// emitted term), which counts as 0.
struct NoiseImages {
  TermImages stages, pixels;
  Image blur, blur_noise;  // the caustic term's; empty without caustic estimates
};

ErrorEstimate estimate_error(const TermImages& terms, const Image& total, const NoiseImages& noise);

// Per gather point, the factor that turns its share of its pixel into its share of the
// pixel samples' D, for a pixel of n >= 2 samples (in the order of `samples`) of which
// the first n_A = ceil(n/2) are one half and the other n_B the other: +sqrt(n_B / n_A)
// in the first, -sqrt(n_A / n_B) in the second; 0 in a pixel of one sample.
// first_point: per sample, its first gather point (GatherSet).
std::vector<float> pixel_half_factors(const std::vector<RgCameraSample>& samples,
                                      const std::vector<rg_u32>& first_point,
                                      std::size_t num_points, std::size_t num_pixels);

}  // namespace rg
