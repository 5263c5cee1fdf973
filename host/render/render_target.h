// `render --target-error E` and `--time-limit T`: the render chooses its own budgets.
//
// A pilot render at a sixteenth of the scene's photons (as a render without a target
// plans them, photon_budget.h), 8 light samples and a quarter of the directions (64,
// where the irradiance cache runs) measures what each budget buys: its share of the
// estimated relMSE (render_error.h) and its stages' seconds. budget_plan.h then scales
// the budgets, and the render runs again. For a target error, a render whose estimate is
// still above 1.15 E is planned again from its own figures (the exponents now measured
// between the last two rounds), at most three times; for a time limit, there is one
// render after the pilot, planned to fit what the pilot left. The result is the last
// round's render alone: the rounds differ in bias (photons, gather resolution) that the
// estimate does not see, so averaging the pilot in would hide it.
//
// The budgets, as the plan moves them (each measured as its own knob):
//  - light samples (32 at least): the direct term's noise;
//  - directions, with the global photons and the gather resolution tied to them as in the
//    sweep's cheapest steps (photons in proportion, a sixteenth to four times the
//    scene's; R halved up to half the defaults' D): the indirect term's noise;
//  - caustic photons, up to the scene's, the global photons following them too: the
//    caustic term's noise (past that, the k-NN estimate's noise is set by its k, not by
//    the photons: render_error.h);
//  - anti-aliasing samples: the pixel samples' noise.
// The emitted term's chain samples and everything the estimate does not see (blur, bias)
// are the floor: a target below what the budgets reach is reported as not met.
#pragma once

#include <string>
#include <vector>

#include "host/render/render.h"

namespace rg {

struct RenderTarget {
  double error = 0.0;    // > 0: the estimated total relMSE to reach
  double seconds = 0.0;  // > 0: the wall time the renders may take together
};

struct TargetRound {
  RenderOptions options;
  ErrorEstimate estimate;
  double seconds = 0.0;                                   // this render's wall time
  double predicted_error = 0.0, predicted_seconds = 0.0;  // the plan's, 0 for the pilot
};

struct TargetRender {
  RenderResult result;              // the last round's
  RenderOptions options;            // the last round's settings
  std::vector<TargetRound> rounds;  // the pilot first
  bool met = false;                 // the estimate is at most the target, or within time
  double seconds = 0.0;             // all rounds
  std::string note;                 // why it stopped where it did
};

// The render flags a target chooses itself (the CLI refuses them beside a target).
const std::vector<std::string>& target_chosen_flags();

// `base` gives everything else (size, seed, spp, methods); its budgets are ignored.
TargetRender render_to_target(vk::Context& vk, const ClContext& cl, const Scene& scene,
                              const RenderOptions& base, const RenderTarget& target);

}  // namespace rg
