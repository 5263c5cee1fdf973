// The path tracer's per-pixel sums, kept exactly: every launch's float outputs enter
// as 128-bit fixed-point integers (units of 2^-64), and integer addition does not care
// how it is grouped. So one run, or parts of its sample stream rendered on several
// machines and merged in any order, give the same bits (issue 17's partial references).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace rg {

__extension__ typedef __int128 Fixed128;  // GCC and clang; -Wpedantic allows __extension__

// One launch of cl/pathtrace.cl: samples [first, first + count) of every pixel, summed
// into half `half` (the two halves give the noise estimate).
struct Launch {
  unsigned first = 0, count = 0;
  int half = 0;
};

// The launches of an `spp` run over `pixels` pixels: a fixed function of the two
// (never of timing), so a seed reproduces an image bit for bit, and a part of the run
// is a range of this list.
std::vector<Launch> launch_plan(unsigned spp, std::size_t pixels);

// Launches [begin, end) of part `index` (0-based) of `parts`: contiguous, disjoint and
// together the whole plan.
struct LaunchRange {
  std::size_t begin = 0, end = 0;
};
LaunchRange part_range(std::size_t launches, unsigned index, unsigned parts);

class ReferenceSums {
 public:
  static constexpr int kSums = 5;  // per half: 4 terms + total
  // cl/pathtrace.cl's output: float4s a pixel, its 4 terms, total and total squared.
  static constexpr int kOutPerPixel = 6;
  ReferenceSums() = default;
  ReferenceSums(int width, int height);

  // `out`: the kernel's output (kOutPerPixel float4 a pixel: 4 terms, total, total^2).
  void add(const float* out, const Launch& launch);
  // Adds another part's sums (same size); exact, so the order of merging is free.
  void merge(const ReferenceSums& other);

  int width() const { return width_; }
  int height() const { return height_; }
  std::size_t pixels() const { return static_cast<std::size_t>(width_) * height_; }
  unsigned half_spp(int h) const { return half_spp_[h]; }
  unsigned spp() const { return half_spp_[0] + half_spp_[1]; }
  // Sum of `slot` (0-3 a term, 4 the total) of pixel `i`, channel `c`: of one half, or of
  // both (half -1).
  double sum(int half, std::size_t i, int slot, int c) const;
  double sum_sq(std::size_t i, int c) const;

  // Raw bytes for a part file: the header's sizes, then the integers little-endian.
  std::string serialize() const;
  // Throws rg::Error naming `what` if the bytes are not a serialized ReferenceSums.
  static ReferenceSums deserialize(const std::string& bytes, const std::string& what);

 private:
  int width_ = 0, height_ = 0;
  std::vector<Fixed128> half_[2];  // pixels * kSums * 3
  std::vector<Fixed128> sumsq_;    // pixels * 3
  unsigned half_spp_[2] = {0, 0};
};

}  // namespace rg
