// The reference path tracer's host side: progressive launches of cl/pathtrace.cl,
// exact accumulation (reference_sums.h), two independent halves for the noise
// estimate, and the per-term, total and variance images; or one part of the launches,
// for a run spread over machines (reference_part.h).
#pragma once

#include <array>
#include <atomic>
#include <functional>
#include <vector>

#include "host/base/image.h"
#include "host/base/output.h"
#include "host/opencl/cl_context.h"
#include "host/reference/reference_sums.h"
#include "host/scene/scene.h"

namespace rg {

struct ReferenceOptions {
  unsigned spp = 64;
  unsigned seed = 1;
  unsigned max_depth = 256;
  int width = 0, height = 0;  // 0: the scene's resolution
  // Part `part` (0-based) of `parts`: a contiguous range of the run's launches
  // (trace_reference only).
  unsigned part = 0, parts = 1;
  bool progress = true;
  const std::atomic<bool>* cancel = nullptr;  // set (e.g. by Ctrl-C) to stop after a launch
  // Called when the samples taken first reach each of `checkpoints` (ascending), with
  // the mean so far and the seconds spent sampling; the call itself is not timed. The
  // bench's convergence curve comes from one run this way.
  std::vector<unsigned> checkpoints;
  std::function<void(unsigned spp, double seconds, const TermImages& terms, const Image& total)>
      on_checkpoint;
};

struct ReferenceResult {
  TermImages terms;  // kTermNames order
  Image total;       // accumulated on its own, so terms summing to it is a check
  Image variance;    // per channel: variance of the pixel mean of total
  unsigned spp = 0;  // samples actually taken (fewer when cancelled)
  bool cancelled = false;
  double seconds = 0.0;
  double samples_per_second = 0.0;  // camera paths per second
  // Noise: relMSE between the two independent halves' totals (and terms), and the
  // implied relMSE of the mean itself: E[(A-B)^2] = Var(mean) (na+nb)^2 / (na nb),
  // a quarter of the halves' figure when they hold equal sample counts.
  double halves_relmse = 0.0;
  std::array<double, 4> term_halves_relmse{};
  double halves_to_mean = 0.25;  // na nb / (na+nb)^2
  double mean_relmse() const { return halves_relmse * halves_to_mean; }
};

// The sums of the run's launches (of its part, with options.parts > 1).
struct ReferenceTrace {
  ReferenceSums sums;
  bool cancelled = false;
  double seconds = 0.0;
  double samples_per_second = 0.0;
};
ReferenceTrace trace_reference(const ClContext& cl, const Scene& scene,
                               const ReferenceOptions& options);
// The images and noise figures of a whole run's sums.
ReferenceResult finish_reference(const ReferenceSums& sums);
// Both, for a whole run.
ReferenceResult render_reference(const ClContext& cl, const Scene& scene,
                                 const ReferenceOptions& options);

// Writes total.exr/png, <term>.exr, variance.exr and reference.json into `dir`; `parts`:
// how many parts were merged into `r` (1: a single run).
void write_reference(const std::string& dir, const std::string& scene_name,
                     const std::string& source, const ReferenceResult& r,
                     const ReferenceOptions& options, float exposure, unsigned parts = 1);

}  // namespace rg
