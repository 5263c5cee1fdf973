// Exact per-pixel sums of the path tracer (see reference_sums.h).
#include "host/reference/reference_sums.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "host/base/error.h"

namespace rg {
namespace {

constexpr double kScale = 18446744073709551616.0;  // 2^64: the fixed point's unit is 2^-64

// A float of the kernel's output in 2^-64 units: exact for every value down to 2^-64
// (x * 2^64 is exact in double, and whole), so the sums round only in those far digits.
// A finite float is below 2^128 and x * 2^64 below 2^192: beyond what 127 bits hold for
// x at or above 2^63, which no radiance sum reaches; such values are refused.
Fixed128 to_fixed(float x) {
  const double d = static_cast<double>(x) * kScale;
  if (!(std::fabs(d) < 1.7e38))
    throw Error("reference path tracer produced a non-finite or huge value");
  return static_cast<Fixed128>(d);
}

double to_double(Fixed128 v) {
  return static_cast<double>(v) / kScale;
}

__extension__ typedef unsigned __int128 UFixed128;

constexpr char kMagic[8] = {'R', 'G', 'S', 'U', 'M', 'S', '1', '\n'};

}  // namespace

std::vector<Launch> launch_plan(unsigned spp, std::size_t pixels) {
  // About 1M paths a launch keeps launch overhead negligible and a progress update every
  // second or so; the halves alternate, with disjoint sample indices.
  const unsigned per = static_cast<unsigned>(std::clamp<std::size_t>((1u << 20) / pixels, 1, 64));
  std::vector<Launch> plan;
  unsigned done = 0;
  while (done < spp) {
    const unsigned remaining = spp - done;
    const unsigned a = std::min(per, (remaining + 1) / 2);
    plan.push_back({done, a, 0});
    done += a;
    const unsigned b = std::min(a, spp - done);
    if (b > 0) {
      plan.push_back({done, b, 1});
      done += b;
    }
  }
  return plan;
}

LaunchRange part_range(std::size_t launches, unsigned index, unsigned parts) {
  return {launches * index / parts, launches * (index + 1) / parts};
}

ReferenceSums::ReferenceSums(int width, int height) : width_(width), height_(height) {
  for (auto& h : half_) h.assign(pixels() * kSums * 3, 0);
  sumsq_.assign(pixels() * 3, 0);
}

void ReferenceSums::add(const float* out, const Launch& launch) {
  std::vector<Fixed128>& acc = half_[launch.half];
  for (std::size_t i = 0; i < pixels(); ++i) {
    const float* o = out + i * ReferenceSums::kOutPerPixel * 4;
    for (int s = 0; s < kSums; ++s)
      for (int c = 0; c < 3; ++c) acc[(i * kSums + s) * 3 + c] += to_fixed(o[s * 4 + c]);
    for (int c = 0; c < 3; ++c) sumsq_[i * 3 + c] += to_fixed(o[5 * 4 + c]);
  }
  half_spp_[launch.half] += launch.count;
}

void ReferenceSums::merge(const ReferenceSums& other) {
  if (other.width_ != width_ || other.height_ != height_)
    throw Error("internal error: merging reference sums of different sizes");
  for (int h = 0; h < 2; ++h) {
    for (std::size_t i = 0; i < half_[h].size(); ++i) half_[h][i] += other.half_[h][i];
    half_spp_[h] += other.half_spp_[h];
  }
  for (std::size_t i = 0; i < sumsq_.size(); ++i) sumsq_[i] += other.sumsq_[i];
}

double ReferenceSums::sum(int half, std::size_t i, int slot, int c) const {
  const std::size_t k = (i * kSums + slot) * 3 + c;
  if (half >= 0) return to_double(half_[half][k]);
  return to_double(half_[0][k] + half_[1][k]);
}

double ReferenceSums::sum_sq(std::size_t i, int c) const {
  return to_double(sumsq_[i * 3 + c]);
}

std::string ReferenceSums::serialize() const {
  std::string out(kMagic, sizeof kMagic);
  auto put32 = [&](std::uint32_t v) {
    for (int b = 0; b < 4; ++b) out.push_back(static_cast<char>((v >> (8 * b)) & 0xff));
  };
  put32(static_cast<std::uint32_t>(width_));
  put32(static_cast<std::uint32_t>(height_));
  put32(half_spp_[0]);
  put32(half_spp_[1]);
  auto put = [&](const std::vector<Fixed128>& v) {
    for (Fixed128 x : v) {
      const UFixed128 u = static_cast<UFixed128>(x);
      for (int b = 0; b < 16; ++b) out.push_back(static_cast<char>((u >> (8 * b)) & 0xff));
    }
  };
  put(half_[0]);
  put(half_[1]);
  put(sumsq_);
  return out;
}

ReferenceSums ReferenceSums::deserialize(const std::string& bytes, const std::string& what) {
  if (bytes.size() < sizeof kMagic + 16 || std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0)
    throw Error(what + ": not a reference part's sums (bad header)");
  std::size_t pos = sizeof kMagic;
  auto get32 = [&] {
    std::uint32_t v = 0;
    for (int b = 0; b < 4; ++b)
      v |= static_cast<std::uint32_t>(static_cast<unsigned char>(bytes[pos + b])) << (8 * b);
    pos += 4;
    return v;
  };
  const std::uint32_t w = get32(), h = get32();
  if (w < 1 || h < 1 || w > 16384 || h > 16384)
    throw Error(what + ": not a reference part's sums (bad size)");
  ReferenceSums s(static_cast<int>(w), static_cast<int>(h));
  s.half_spp_[0] = get32();
  s.half_spp_[1] = get32();
  const std::size_t need = 16 * (2 * s.half_[0].size() + s.sumsq_.size());
  if (bytes.size() - pos != need)
    throw Error(what + ": " + std::to_string(bytes.size() - pos) + " bytes of sums, expected " +
                std::to_string(need) + " (truncated?)");
  auto get = [&](std::vector<Fixed128>& v) {
    for (Fixed128& x : v) {
      UFixed128 u = 0;
      for (int b = 0; b < 16; ++b)
        u |= static_cast<UFixed128>(static_cast<unsigned char>(bytes[pos + b])) << (8 * b);
      pos += 16;
      x = static_cast<Fixed128>(u);
    }
  };
  get(s.half_[0]);
  get(s.half_[1]);
  get(s.sumsq_);
  return s;
}

}  // namespace rg
