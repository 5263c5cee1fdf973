// The pilot, the plan and the rounds of a render to a target (host/render/render_target.h).
#include "host/render/render_target.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string_view>

#include "host/base/error.h"
#include "host/opencl/cl_scene.h"
#include "host/render/budget_plan.h"

namespace rg {
namespace {

enum Knob { kLights, kDirections, kCaustics, kPixels, kNumKnobs };

// The pilot's light samples: at 4 (two a half) large-light's direct estimate was 2.6
// times below its true error, at 8 within 2%.
constexpr unsigned kPilotLights = 8;
// The photon counts the plan's scales are relative to: the scene's, as a render without
// a target plans them (photon_budget.h), once per target.
struct PhotonBase {
  double global = 0.0, caustic = 0.0;  // caustic 0: no caustic map
};
// The fewest a planned render takes. Below it the direct term has an error its halves do
// not show: on tir-slab at 16 and 25 samples its true relMSE was 5.6 and 3.4 times the
// estimate, at 32 1.15 times, at 64 0.6 times (a bias of the shadowed share's ratio at
// few samples, most likely, which falls faster than the noise).
constexpr unsigned kMinLights = 32, kMaxLights = 4096;
constexpr unsigned kMinDirections = 16, kMaxDirections = 4096;
constexpr unsigned kMinExtra = 4, kMaxExtra = 64;
// A round whose estimate is within this factor of the target meets it: the estimate
// itself is good to about 1.5x (README), so rendering again for less is false precision.
constexpr double kReplanAbove = 1.15;
constexpr int kMaxRounds = 4;  // the pilot and three planned renders
// The light samples' exponent until two rounds measure it: render_error.cpp measured 0.96
// from 16 to 64 samples on the Cornell box (1.48 only above), and a target's first plan
// works at such counts.
constexpr double kLightsExponent = 1.0;
// Past what the budgets reach, a render within this factor of the best the whole ranges
// promise is the last: the rest of that factor would cost the rest of the ranges
// (tir-slab at 5e-4 went on from 1.9e-3 at 4 s to 1.6e-3 at 26 s).
constexpr double kOutOfReachStop = 1.5;
constexpr const char* kBelowReach =
    "the target is below what the budgets can reach: the estimate's floor (the emitted "
    "chains' samples) or a budget at the end of its range";
// The first plan aims this far below the target: it extrapolates from the pilot with the
// assumed exponents, and on the Cornell scenes and three hard scenes its estimate came out
// 0.75 to 1.7 times what it planned (the exponents at a pilot's small counts are not yet
// those of render_error.h).
constexpr double kFirstAim = 0.8;
// How far a round's budgets may move from those it measured: the exponents measured at one
// round's counts do not hold far beyond them. nested-glass at 3e-4, planned from the
// pilot alone, went to 4096 directions and light samples and 4M photons (99 s) and
// reached 6.5e-4 where it planned 3.3e-4.
constexpr double kMaxStep = 16.0;
// The range a measured exponent is held to: below it a knob would look nearly useless,
// above it nearly free, on the strength of two noisy estimates.
constexpr double kMinExponent = 0.5, kMaxExponent = 3.0;

unsigned clamp_round(double v, unsigned lo, unsigned hi) {
  return static_cast<unsigned>(std::clamp(std::round(v), double(lo), double(hi)));
}

double stage_seconds(const RenderResult& r, std::string_view prefix) {
  double s = 0.0;
  for (const StageTime& t : r.stages)
    if (std::string_view(t.name).substr(0, prefix.size()) == prefix) s += t.host_seconds;
  return s;
}

// The budgets tied to the knobs. The global photons follow the directions as the sweep's
// cheapest steps tie them ("all/16 D x4" to "all/4 D x4": in proportion to D, reaching the
// defaults' count at four times their D), and the caustic photons too: the global pass
// also makes the caustic paths that leave a diffuse surface first (photon_map.h), which
// carried most of tir-slab's caustic noise (its caustic relMSE 3.1e-3 with 132k global
// photons, 2.1e-3 with 1M). The gather resolution is halved up to half the defaults' D.
void tie_budgets(RenderOptions& o, const PhotonBase& p) {
  const RenderOptions d;
  const double caustic = p.caustic > 0.0 ? o.photons.caustic_photons / p.caustic : 0.0;
  const double f =
      std::clamp(std::max(o.directions / (4.0 * d.directions), caustic), 1.0 / 16.0, 4.0);
  o.photons.global_photons = clamp_round(p.global * f, 1, 1u << 28);
  o.gather_res = o.directions <= d.directions / 2 ? d.gather_res / 2 : d.gather_res;
}

RenderOptions pilot_options(const RenderOptions& base, const PhotonBase& p) {
  const RenderOptions d;
  RenderOptions o = base;
  o.light_samples = kPilotLights;
  o.directions = d.directions / 4;  // from 64 the irradiance cache runs, as in what follows
  o.photons.caustic_photons = clamp_round(p.caustic / 16, 0, 1u << 28);
  tie_budgets(o, p);
  o.aa.extra = d.aa.extra;
  return o;
}

struct Measured {
  std::vector<BudgetKnob> knobs;
  double floor = 0.0, fixed = 0.0;
};

// What each budget of the render `r` (run with `o`) bought and cost.
Measured measure(const RenderResult& r, const RenderOptions& o, const PhotonBase& p) {
  const RenderOptions d;
  const ErrorEstimate& e = r.error_estimate;
  const double photons = stage_seconds(r, "photon maps");
  const bool caustic_map = r.caustic_photons > 0;
  const double emitted =
      double(o.photons.global_photons) + (caustic_map ? o.photons.caustic_photons : 0);
  const double caustic_share = caustic_map ? o.photons.caustic_photons / emitted : 0.0;
  const double direct = stage_seconds(r, "direct light");
  const double gather = stage_seconds(r, "final gather");
  // The cache's pilot gathers every point at a fixed count of directions: that part of
  // the gather does not grow with D.
  const double per_direction =
      cache_runs(o.gather_cache, o.directions)
          ? gather * o.directions / double(o.directions + o.gather_cache.pilot_directions)
          : gather;
  Measured m;
  m.knobs.resize(kNumKnobs);
  m.knobs[kLights] = {e.stages_in_total[RG_TERM_DIRECT], direct, kLightsExponent,
                      double(kMinLights) / o.light_samples, double(kMaxLights) / o.light_samples};
  m.knobs[kDirections] = {
      e.stages_in_total[RG_TERM_INDIRECT],
      per_direction + photons * (1.0 - caustic_share) + stage_seconds(r, "irradiance on the model"),
      1.5, double(kMinDirections) / o.directions, double(kMaxDirections) / o.directions};
  const double c = std::max(o.photons.caustic_photons, 1u);
  // The caustic photons buy off the caustic estimates' blur too (more photons, narrower
  // radii), faster than their noise: the noise's exponent is the cautious one.
  m.knobs[kCaustics] = {e.stages_in_total[RG_TERM_CAUSTIC] + e.blur, photons * caustic_share, 1.0,
                        std::min(1.0, p.caustic / 16.0 / c), std::max(1.0, p.caustic / c)};
  // Without a caustic map the knob buys nothing and stays where it is.
  if (p.caustic <= 0.0) m.knobs[kCaustics].min_scale = m.knobs[kCaustics].max_scale = 1.0;
  // The pixel samples' noise falls with the samples of an anti-aliased pixel, n; the
  // extra samples cost their primary rays and their share of every per-point stage.
  const double n = o.spp + o.aa.extra;
  const double pixels = double(r.total.width) * r.total.height;
  const double extra = double(r.aa_pixels) * o.aa.extra;
  const double share = extra / std::max(pixels * o.spp + extra, 1.0);
  m.knobs[kPixels] = {e.pixels,
                      stage_seconds(r, "selective AA") +
                          share * (stage_seconds(r, "gather points") + direct + gather),
                      1.5, (o.spp + kMinExtra) / n, (o.spp + kMaxExtra) / n};
  if (r.aa_pixels == 0) m.knobs[kPixels].min_scale = m.knobs[kPixels].max_scale = 1.0;
  m.floor = e.stages_in_total[RG_TERM_EMITTED];
  double spent = 0.0;
  for (const BudgetKnob& k : m.knobs) spent += k.seconds;
  m.fixed = std::max(r.seconds - spent, 0.0);
  return m;
}

// Each knob's budget in `o`: what its scale multiplies.
std::array<double, kNumKnobs> budgets(const RenderOptions& o) {
  return {double(o.light_samples), double(o.directions), double(o.photons.caustic_photons),
          double(o.spp + o.aa.extra)};
}

// Each knob's exponent measured between two rounds, where its budget moved by more than a
// fifth and its error share is above 0 in both (else the assumed one stays): the pilot's
// exponents hold for well-stratified sets only, and a scene's edges may fall slower.
void fit_exponents(Measured& now, const RenderOptions& o_now, const Measured& before,
                   const RenderOptions& o_before) {
  const std::array<double, kNumKnobs> a = budgets(o_before), b = budgets(o_now);
  for (std::size_t k = 0; k < kNumKnobs; ++k) {
    const double e0 = before.knobs[k].error, e1 = now.knobs[k].error;
    if (!(e0 > 0.0 && e1 > 0.0) || std::abs(std::log(b[k] / a[k])) < std::log(1.2)) continue;
    const double p = -std::log(e1 / e0) / std::log(b[k] / a[k]);
    now.knobs[k].exponent = std::clamp(p, kMinExponent, kMaxExponent);
  }
}

RenderOptions scaled_options(const RenderOptions& o, const std::vector<double>& s,
                             const PhotonBase& p) {
  const RenderOptions d;
  RenderOptions n = o;
  n.light_samples = clamp_round(o.light_samples * s[kLights], kMinLights, kMaxLights);
  n.directions = clamp_round(o.directions * s[kDirections], kMinDirections, kMaxDirections);
  n.photons.caustic_photons =
      clamp_round(o.photons.caustic_photons * s[kCaustics],
                  clamp_round(p.caustic / 16, 0, 1u << 28), clamp_round(p.caustic, 0, 1u << 28));
  tie_budgets(n, p);
  const double extra = (o.spp + o.aa.extra) * s[kPixels] - o.spp;
  n.aa.extra = clamp_round(extra, kMinExtra, kMaxExtra);
  return n;
}

void say(bool on, const char* what, const TargetRound& t) {
  if (!on) return;
  const RenderOptions& o = t.options;
  std::fprintf(stderr,
               "target: %s: photons %u + %u, light samples %u, directions %u, gather res %u, "
               "AA +%u: estimated relMSE %.3g in %.2f s",
               what, o.photons.global_photons, o.photons.caustic_photons, o.light_samples,
               o.directions, o.gather_res, o.aa.extra, t.estimate.total, t.seconds);
  if (t.predicted_seconds > 0.0)
    std::fprintf(stderr, " (planned %.3g in %.2f s)", t.predicted_error, t.predicted_seconds);
  std::fprintf(stderr, "\n");
}

bool close_enough(const RenderResult& r, const RenderTarget& t) {
  return r.error_estimate.total <= kReplanAbove * t.error;
}

}  // namespace

const std::vector<std::string>& target_chosen_flags() {
  static const std::vector<std::string> f = {"--photons",    "--caustic-photons", "--light-samples",
                                             "--directions", "--gather-res",      "--aa-samples"};
  return f;
}

TargetRender render_to_target(vk::Context& vk, const ClContext& cl, const Scene& scene,
                              const RenderOptions& base, const RenderTarget& target) {
  if ((target.error > 0.0) == (target.seconds > 0.0))
    throw Error("give either a target error or a time limit");
  if (!std::isfinite(target.error) || !std::isfinite(target.seconds))
    throw Error("the target must be a finite number");
  const auto start = std::chrono::steady_clock::now();
  const auto elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  const bool verbose = base.progress;
  TargetRender out;
  RenderReuse reuse;  // the rounds change no setting the chains' emission depends on
  const auto run = [&](const RenderOptions& o, const BudgetPlan* plan) {
    out.options = o;
    out.result = render(vk, cl, scene, o, &reuse);
    out.rounds.push_back({o, out.result.error_estimate, out.result.seconds,
                          plan ? plan->error : 0.0, plan ? plan->seconds : 0.0});
    say(verbose, plan ? "planned" : "pilot", out.rounds.back());
  };
  PhotonBase photons;
  {
    const ClScene cs(cl, scene);
    const PhotonStageSettings planned = with_photon_budget(cl, cs, scene, base.photons, base.seed);
    photons.global = planned.global_photons;
    photons.caustic = planned.caustic_photons;
  }
  run(pilot_options(base, photons), nullptr);

  Measured last;
  for (int round = 1; round < kMaxRounds; ++round) {
    if (target.error > 0.0 && close_enough(out.result, target)) break;
    Measured m = measure(out.result, out.options, photons);
    if (round > 1) fit_exponents(m, out.options, last, out.rounds[out.rounds.size() - 2].options);
    last = m;
    if (verbose) {
      static const char* const names[kNumKnobs] = {"light samples", "directions", "caustic photons",
                                                   "AA samples"};
      std::fprintf(stderr, "target: measured (share of the estimate, seconds, exponent):");
      for (std::size_t k = 0; k < kNumKnobs; ++k)
        std::fprintf(stderr, " %s %.2g, %.2f s, %.2f;", names[k], m.knobs[k].error,
                     m.knobs[k].seconds, m.knobs[k].exponent);
      std::fprintf(stderr, " floor %.2g, fixed %.2f s\n", m.floor, m.fixed);
    }
    BudgetPlan plan;
    bool out_of_reach = false;  // even the knobs' whole ranges cannot reach the target
    if (target.error > 0.0) {
      const double aim = (round == 1 ? kFirstAim : 1.0) * target.error;
      std::vector<BudgetKnob> step = m.knobs;
      for (BudgetKnob& k : step) {  // a range's own least (the light samples' 32) stays
        k.min_scale = std::max(k.min_scale, 1.0 / kMaxStep);
        k.max_scale = std::max(std::min(k.max_scale, kMaxStep), k.min_scale);
      }
      plan = plan_for_error(step, m.floor, m.fixed, aim);
      if (!plan.met) {
        const BudgetPlan whole = plan_for_error(m.knobs, m.floor, m.fixed, aim);
        out_of_reach = !whole.met;
        if (out_of_reach && out.result.error_estimate.total <= kOutOfReachStop * whole.error) {
          out.note = kBelowReach;  // and this render is as close as the budgets come
          break;
        }
      }
    } else {
      plan = plan_for_time(m.knobs, m.floor, m.fixed, target.seconds - elapsed());
      if (!plan.met) {
        out.note = "the time limit leaves no room for a render after the pilot";
        break;
      }
    }
    run(scaled_options(out.options, plan.scales, photons), &plan);
    if (target.seconds > 0.0) {
      out.note = "one render planned to fit the time the pilot left";
      break;
    }
    if (out_of_reach) {
      out.note = kBelowReach;
      break;
    }
  }
  out.seconds = elapsed();
  out.met = target.error > 0.0 ? close_enough(out.result, target) : out.seconds <= target.seconds;
  if (out.note.empty())
    out.note = out.met ? "the estimate is within 15% of the target" : "the rounds ran out";
  return out;
}

}  // namespace rg
