// Partial references (host/reference/reference_part.h): K parts of a run, merged in any
// order, give the single run's images bit for bit; their files round-trip; parts of
// another run, a missing part and a duplicate are refused by name. And the launch plan
// they split: contiguous, disjoint, the whole run.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "host/base/error.h"
#include "host/opencl/cl_context.h"
#include "host/reference/path_tracer.h"
#include "host/reference/reference_part.h"
#include "tests/test_scenes.h"

namespace rg {
namespace {

using ::testing::HasSubstr;

bool same_bits(const Image& a, const Image& b) {
  return a.width == b.width && a.height == b.height && a.rgb.size() == b.rgb.size() &&
         std::memcmp(a.rgb.data(), b.rgb.data(), a.rgb.size() * sizeof(float)) == 0;
}

void expect_same_bits(const ReferenceResult& a, const ReferenceResult& b) {
  EXPECT_EQ(a.spp, b.spp);
  EXPECT_TRUE(same_bits(a.total, b.total));
  EXPECT_TRUE(same_bits(a.variance, b.variance));
  for (int t = 0; t < RG_NUM_TERMS; ++t) EXPECT_TRUE(same_bits(a.terms[t], b.terms[t])) << t;
  EXPECT_EQ(a.halves_relmse, b.halves_relmse);
  EXPECT_EQ(a.term_halves_relmse, b.term_halves_relmse);
}

TEST(ReferenceParts, LaunchPlanCoversTheRunAndPartsSplitIt) {
  for (unsigned spp : {1u, 2u, 7u, 64u, 1000u})
    for (std::size_t px : {1u, 1024u, 65536u}) {
      const std::vector<Launch> plan = launch_plan(spp, px);
      unsigned next = 0, halves[2] = {0, 0};
      for (const Launch& l : plan) {
        EXPECT_EQ(l.first, next);
        EXPECT_GT(l.count, 0u);
        next += l.count;
        halves[l.half] += l.count;
      }
      EXPECT_EQ(next, spp);
      if (spp > 1) {
        EXPECT_GT(halves[1], 0u);
      }
      for (unsigned k : {1u, 2u, 3u}) {
        if (k > plan.size()) continue;
        std::size_t begin = 0;
        for (unsigned i = 0; i < k; ++i) {
          const LaunchRange r = part_range(plan.size(), i, k);
          EXPECT_EQ(r.begin, begin);
          EXPECT_GT(r.end, r.begin);
          begin = r.end;
        }
        EXPECT_EQ(begin, plan.size());
      }
    }
}

class ReferencePartsOnCornell : public ::testing::Test {
 protected:
  // 32x32 at 512 spp: 8 launches of 64, so 4 parts of 2.
  ReferenceOptions options(unsigned part = 0, unsigned parts = 1) const {
    ReferenceOptions o;
    o.spp = 512;
    o.seed = 3;
    o.width = o.height = 32;
    o.progress = false;
    o.part = part;
    o.parts = parts;
    return o;
  }
  ReferencePart part(unsigned i, unsigned k, const Scene& s) const {
    const ReferenceOptions o = options(i, k);
    ReferencePart p;
    p.sums = trace_reference(cl_, s, o).sums;
    p.key = part_key(s, o, 32, 32);
    p.index = i;
    return p;
  }
  ClContext cl_;
  Scene scene_ = load_scene(test::source_path("scenes/cornell-box"));
};

TEST_F(ReferencePartsOnCornell, FourPartsMergeToTheSingleRunsBitsInAnyOrder) {
  const ReferenceResult single = render_reference(cl_, scene_, options());
  std::vector<ReferencePart> parts;
  for (unsigned i = 0; i < 4; ++i) parts.push_back(part(i, 4, scene_));
  const std::vector<std::string> names = {"p1", "p2", "p3", "p4"};
  expect_same_bits(single, finish_reference(merge_parts(parts, names).sums));
  std::vector<ReferencePart> reversed(parts.rbegin(), parts.rend());
  const std::vector<std::string> reversed_names(names.rbegin(), names.rend());
  expect_same_bits(single, finish_reference(merge_parts(reversed, reversed_names).sums));
  // Through the files, as `rastergi merge` reads them.
  const std::string dir = testing::TempDir() + "/rg_parts";
  std::vector<ReferencePart> read;
  for (unsigned i = 0; i < 4; ++i) {
    const std::string d = dir + "/" + std::to_string(i);
    std::filesystem::create_directories(d);
    write_part(d, parts[i]);
    read.push_back(read_part(d));
  }
  expect_same_bits(single, finish_reference(merge_parts(read, names).sums));
  std::filesystem::remove_all(dir);
}

std::string merge_error(std::vector<ReferencePart> parts) {
  std::vector<std::string> names;
  for (std::size_t i = 0; i < parts.size(); ++i) names.push_back("part-" + std::to_string(i));
  try {
    merge_parts(std::move(parts), names);
  } catch (const Error& e) {
    return e.what();
  }
  return "(merged)";
}

TEST_F(ReferencePartsOnCornell, MergeRefusesPartsOfAnotherRunAMissingPartAndADuplicate) {
  const ReferencePart a = part(0, 2, scene_), b = part(1, 2, scene_);
  EXPECT_EQ(merge_error({a, b}), "(merged)");
  EXPECT_THAT(merge_error({a}), HasSubstr("merge: part(s) 2 of 2 missing"));
  EXPECT_THAT(merge_error({a, a, b}), HasSubstr("part-1: part 1 of 2 given twice (also part-0)"));
  ReferencePart other_spp = b;
  other_spp.key.spp = 1024;
  EXPECT_THAT(merge_error({a, other_spp}),
              HasSubstr("part-1: a part of another run: its spp is 1024, not 512 as in part-0"));
  ReferencePart other_seed = b;
  other_seed.key.seed = 4;
  EXPECT_THAT(merge_error({a, other_seed}), HasSubstr("its seed is 4, not 3"));
  Scene moved = scene_;
  moved.triangles[0].v0[0] += 1.0f;
  ReferencePart other_scene = b;
  other_scene.key = part_key(moved, options(1, 2), 32, 32);
  EXPECT_THAT(merge_error({a, other_scene}), HasSubstr("part-1: a part of another run: its scene"));
  ReferencePart other_version = b;
  other_version.key.tracer = "0.0.9+cl.0";
  EXPECT_THAT(merge_error({a, other_version}), HasSubstr("its tracer version is 0.0.9+cl.0"));
}

TEST(ReferenceParts, SumsFilesAreCheckedWhenRead) {
  ReferenceSums s(2, 3);
  const std::string bytes = s.serialize();
  EXPECT_EQ(ReferenceSums::deserialize(bytes, "x").pixels(), 6u);
  EXPECT_THROW(ReferenceSums::deserialize(bytes.substr(0, bytes.size() - 1), "x"), Error);
  EXPECT_THROW(ReferenceSums::deserialize("RGSUMS0\n", "x"), Error);
  EXPECT_THROW(read_part(testing::TempDir() + "/no-such-part"), Error);
}

}  // namespace
}  // namespace rg
