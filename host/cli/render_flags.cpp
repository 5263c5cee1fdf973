// The render flag table.
#include "host/cli/render_flags.h"

#include <charconv>
#include <map>
#include <optional>
#include <type_traits>

#include "cl/photon_types.h"

namespace rg::cli {
namespace {

// A value as the shortest text that reads back as the same value.
template <typename V>
std::string text_of(V v) {
  if constexpr (std::is_floating_point_v<V>) {
    char buf[64];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    return std::string(buf, r.ptr);
  } else {
    return std::to_string(v);
  }
}

// A flag holding one number field of `Options`, reached by `field`; `check` bounds it,
// `unset` (if given) is a value the flag is not spelled for.
template <typename Options, typename Field, typename V>
Flag<Options> number(std::string name, std::string help, Field field, CLI::Validator check,
                     std::optional<V> unset = std::nullopt) {
  Flag<Options> f;
  f.declare = [=](CLI::App& cmd, Options& o) {
    auto& v = field(o);
    CLI::Option* opt = cmd.add_option(name, v, help)->check(check);
    if (!unset || v != *unset) opt->default_val(v);
  };
  f.spell = [=](const Options& o, std::vector<std::string>& out) {
    Options copy = o;
    const auto v = field(copy);  // a copy: `field` reaches into a non-const struct
    if (unset && v == *unset) return;
    out.push_back(name);
    out.push_back(text_of(v));
  };
  return f;
}

// The same flag on an outer struct that holds the inner one at `inner`.
template <typename Outer, typename Inner, typename Get>
Flag<Outer> within(const Flag<Inner>& f, Get inner) {
  return {[=](CLI::App& cmd, Outer& o) { f.declare(cmd, inner(o)); },
          [=](const Outer& o, std::vector<std::string>& out) {
            Outer copy = o;
            f.spell(inner(copy), out);
          }};
}

#define RG_FIELD(T, member) \
  [](T & o) -> auto& {      \
    return o.member;        \
  }

}  // namespace

const std::vector<Flag<PhotonStageSettings>>& photon_flags() {
  using S = PhotonStageSettings;
  static const std::vector<Flag<S>> flags = {
      number<S>("--photons",
                "Global photons emitted (default: from the scene, 250k to 8M, planned from a "
                "pilot pass so that the map's k-NN radius is at most 1% of the scene's diagonal "
                "and the pass's own caustic photons mostly stay within their search cap)",
                RG_FIELD(S, global_photons), CLI::Range(1u, 1u << 28),
                std::optional{kPhotonsFromScene}),
      number<S>("--caustic-photons",
                "Photons aimed at mirror/glass objects (0: no caustic map; default: from the "
                "scene, 500k to 8M, as for --photons)",
                RG_FIELD(S, caustic_photons), CLI::Range(0u, 1u << 28),
                std::optional{kPhotonsFromScene}),
      number<S>("--k", "Neighbours for the irradiance on the model", RG_FIELD(S, k_global),
                CLI::Range(1u, unsigned(RG_KNN_MAX)), std::optional<unsigned>{}),
      number<S>("--irradiance-count",
                "Photons per irradiance estimate; above --k the k-NN radius widens to a fixed "
                "one expected to hold this many (less noise, more blur; 0: plain k-NN)",
                RG_FIELD(S, irradiance_count), CLI::Range(0u, 1u << 24), std::optional{0u}),
      number<S>("--caustic-k", "Neighbours for caustics", RG_FIELD(S, k_caustic),
                CLI::Range(1u, unsigned(RG_KNN_MAX)), std::optional<unsigned>{}),
      number<S>("--caustic-count",
                "Photons per caustic estimate at most; above --caustic-k each estimate's k-NN "
                "radius widens toward one expected to hold this many, as far as its estimate "
                "stays within the narrower radii's noise (0: plain k-NN)",
                RG_FIELD(S, caustic_count), CLI::Range(0u, 1u << 24), std::optional<unsigned>{}),
      number<S>("--irradiance-spacing",
                "Spacing of the irradiance samples on the model, in scene units (default: from "
                "the photon count, a quarter of an estimate's photons a sample: 25 at --k 100; "
                "no finer than a quarter of a pixel's footprint, where each estimate widens to "
                "use the photons of its larger share)",
                RG_FIELD(S, lattice_spacing), CLI::PositiveNumber, std::optional{0.0f}),
  };
  return flags;
}

const std::vector<Flag<RenderOptions>>& render_flags() {
  using O = RenderOptions;
  static const std::vector<Flag<O>> flags = [] {
    std::vector<Flag<O>> f;
    for (const Flag<PhotonStageSettings>& p : photon_flags())
      f.push_back(within<O>(p, RG_FIELD(O, photons)));
    const std::optional<unsigned> always;
    f.push_back(number<O>("--light-samples",
                          "Point samples of the lights for the direct term, one shadow map each",
                          RG_FIELD(O, light_samples), CLI::Range(1u, 65536u), always));
    f.push_back(number<O>("--shadow-res", "Shadow map resolution per cube face",
                          RG_FIELD(O, shadow_res), CLI::Range(16u, 8192u), always));
    f.push_back(number<O>("--directions",
                          "Final gather directions D (spherical Fibonacci, rotated per seed)",
                          RG_FIELD(O, directions), CLI::Range(1u, 65536u), always));
    f.push_back(number<O>("--gather-res",
                          "Final gather resolution R: texels across the scene per direction",
                          RG_FIELD(O, gather_res), CLI::Range(8u, 8192u), always));
    f.push_back({[](CLI::App& cmd, O& o) {
                   std::map<std::string, GatherMethod> names;
                   for (GatherMethod m : {GatherMethod::lists, GatherMethod::peel})
                     names[gather_method_name(m)] = m;
                   cmd.add_option("--gather", o.gather_method,
                                  "Final gather method: lists (per-pixel fragment lists, one "
                                  "pass a direction) or peel (depth peeling, a pass a layer)")
                       ->transform(CLI::CheckedTransformer(names))
                       ->default_str(gather_method_name(o.gather_method));
                 },
                 [](const O& o, std::vector<std::string>& out) {
                   out.insert(out.end(), {"--gather", gather_method_name(o.gather_method)});
                 }});
    // 0 or [kMinCacheAccuracy, kMaxCacheAccuracy], checked by the cache's own rule.
    const CLI::Validator cache_accuracy(
        [](std::string& text) -> std::string {
          try {
            check_cache_accuracy(std::stof(text));
          } catch (const std::exception& e) {
            return e.what();
          }
          return {};
        },
        "0 or in [" + text_of(kMinCacheAccuracy) + ", " + text_of(kMaxCacheAccuracy) + "]");
    f.push_back(number<O>("--gather-cache",
                          "Irradiance cache accuracy a (Ward's): the full final gather runs "
                          "only at records placed about a * R apart (R: the harmonic mean "
                          "distance to what a point sees), the other points interpolate; 0: "
                          "every point gathers in full",
                          RG_FIELD(O, gather_cache.accuracy), cache_accuracy,
                          std::optional<float>{}));
    f.push_back(number<O>("--spp", "G-buffer samples (sub-pixel positions) per pixel",
                          RG_FIELD(O, spp), CLI::Range(1u, 1024u), always));
    f.push_back(number<O>("--aa-samples",
                          "Extra samples in each pixel with a G-buffer discontinuity or a "
                          "mirror/glass surface (selective anti-aliasing; 0: off)",
                          RG_FIELD(O, aa.extra), CLI::Range(0u, 1024u), always));
    f.push_back(
        number<O>("--seed", "Random seed", RG_FIELD(O, seed), CLI::Range(0u, 0xffffffffu), always));
    f.push_back(number<O>("--width", "Image width (default: the scene's)", RG_FIELD(O, width),
                          CLI::Range(1, 16384), std::optional{0}));
    f.push_back(number<O>("--height", "Image height (default: the scene's)", RG_FIELD(O, height),
                          CLI::Range(1, 16384), std::optional{0}));
    f.push_back({[](CLI::App& cmd, O& o) {
                   cmd.add_flag("--serial", o.serial,
                                "Run the caustic estimate after the Vulkan passes, not beside "
                                "them");
                 },
                 [](const O& o, std::vector<std::string>& out) {
                   if (o.serial) out.push_back("--serial");
                 }});
    return f;
  }();
  return flags;
}

void add_photon_flags(CLI::App& cmd, PhotonStageSettings& s) {
  for (const Flag<PhotonStageSettings>& f : photon_flags()) f.declare(cmd, s);
}

void add_render_flags(CLI::App& cmd, RenderOptions& o) {
  for (const Flag<RenderOptions>& f : render_flags()) f.declare(cmd, o);
}

std::vector<std::string> render_args(const RenderOptions& o) {
  std::vector<std::string> out;
  for (const Flag<RenderOptions>& f : render_flags()) f.spell(o, out);
  return out;
}

std::string shortest_text(double v) {
  return text_of(v);
}

}  // namespace rg::cli
