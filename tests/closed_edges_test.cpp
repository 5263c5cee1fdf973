// Which edges close a corner for the final gather's plane-only hits
// (host/stages/gather/closed_edges.h), on a small room modelled as users do: separate
// quads meeting at T-junctions, an open front, a box with a bottom standing on the
// floor, a light laid just under the ceiling, a wall a gap above the floor.
#include "host/stages/gather/closed_edges.h"

#include <gtest/gtest.h>

#include <array>
#include <optional>
#include <vector>

namespace rg {
namespace {

using P = std::array<float, 3>;

// A quad a b c d, counter-clockwise seen from its front, as (a, b, c) and (a, c, d).
void quad(std::vector<RgTriangle>& out, P a, P b, P c, P d) {
  for (const std::array<P, 3>& t : {std::array<P, 3>{a, b, c}, std::array<P, 3>{a, c, d}}) {
    RgTriangle r{};
    float* v[3] = {r.v0, r.v1, r.v2};
    for (int k = 0; k < 3; ++k)
      for (int c2 = 0; c2 < 3; ++c2) v[k][c2] = t[k][c2];
    out.push_back(r);
  }
}

// The closure of edge p-q of the first triangle that has it, facing `n` if given (the
// sign of each component of its normal): {front, back}.
std::optional<std::array<bool, 2>> closure(const std::vector<RgTriangle>& tris,
                                           const std::vector<uint32_t>& bits, P p, P q,
                                           std::optional<P> n) {
  for (std::size_t t = 0; t < tris.size(); ++t) {
    const float* v[3] = {tris[t].v0, tris[t].v1, tris[t].v2};
    if (n) {
      const float e1[3] = {v[1][0] - v[0][0], v[1][1] - v[0][1], v[1][2] - v[0][2]};
      const float e2[3] = {v[2][0] - v[0][0], v[2][1] - v[0][1], v[2][2] - v[0][2]};
      const P c{e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2],
                e1[0] * e2[1] - e1[1] * e2[0]};
      bool same = true;
      for (int a = 0; a < 3; ++a)
        same = same && (c[a] > 0.0f) == ((*n)[a] > 0.0f) && (c[a] < 0.0f) == ((*n)[a] < 0.0f);
      if (!same) continue;
    }
    for (int k = 0; k < 3; ++k) {
      const P a{v[(k + 1) % 3][0], v[(k + 1) % 3][1], v[(k + 1) % 3][2]};
      const P b{v[(k + 2) % 3][0], v[(k + 2) % 3][1], v[(k + 2) % 3][2]};
      if ((a == p && b == q) || (a == q && b == p))
        return std::array<bool, 2>{(bits[t] >> k & 1u) != 0u, (bits[t] >> (3 + k) & 1u) != 0u};
    }
  }
  return std::nullopt;
}

constexpr double kEps = 0.01;

struct Room {
  std::vector<RgTriangle> tris;
  std::vector<uint32_t> bits;
  Room() {
    // Floor (facing up) in two quads along x; back wall (z = 1) and left wall (x = 0)
    // facing in, each one quad; no front, no ceiling.
    quad(tris, {0, 0, 0}, {0, 0, 1}, {0.5f, 0, 1}, {0.5f, 0, 0});
    quad(tris, {0.5f, 0, 0}, {0.5f, 0, 1}, {1, 0, 1}, {1, 0, 0});
    quad(tris, {0, 0, 1}, {0, 1, 1}, {1, 1, 1}, {1, 0, 1});
    quad(tris, {0, 0, 0}, {0, 1, 0}, {0, 1, 1}, {0, 0, 1});
    // A box on the floor, bottom included, faces out.
    const float x0 = 0.6f, x1 = 0.8f, y1 = 0.2f, z0 = 0.3f, z1 = 0.5f;
    quad(tris, {x0, y1, z0}, {x0, y1, z1}, {x1, y1, z1}, {x1, y1, z0});  // top
    quad(tris, {x0, 0, z0}, {x1, 0, z0}, {x1, 0, z1}, {x0, 0, z1});      // bottom
    quad(tris, {x0, 0, z0}, {x0, y1, z0}, {x1, y1, z0}, {x1, 0, z0});    // z0 side
    quad(tris, {x0, 0, z1}, {x1, 0, z1}, {x1, y1, z1}, {x0, y1, z1});    // z1 side
    quad(tris, {x0, 0, z0}, {x0, 0, z1}, {x0, y1, z1}, {x0, y1, z0});    // x0 side
    quad(tris, {x1, 0, z0}, {x1, y1, z0}, {x1, y1, z1}, {x1, 0, z1});    // x1 side
    // A ceiling over the back half (facing down) and a light 1 mm under it.
    quad(tris, {0, 1, 0.5f}, {1, 1, 0.5f}, {1, 1, 1}, {0, 1, 1});
    quad(tris, {0.4f, 0.999f, 0.6f}, {0.6f, 0.999f, 0.6f}, {0.6f, 0.999f, 0.8f},
         {0.4f, 0.999f, 0.8f});
    // Walls standing on nothing: one half eps above the floor, one two eps above it.
    quad(tris, {0.1f, 0.005f, 0.2f}, {0.1f, 0.4f, 0.2f}, {0.3f, 0.4f, 0.2f}, {0.3f, 0.005f, 0.2f});
    quad(tris, {0.1f, 0.02f, 0.8f}, {0.1f, 0.4f, 0.8f}, {0.3f, 0.4f, 0.8f}, {0.3f, 0.02f, 0.8f});
    bits = closed_edges(tris, kEps);
  }
  std::array<bool, 2> at(P p, P q, std::optional<P> n = std::nullopt) const {
    const auto c = closure(tris, bits, p, q, n);
    EXPECT_TRUE(c.has_value()) << "no such edge";
    return c.value_or(std::array<bool, 2>{});
  }
};

using Sides = std::array<bool, 2>;  // {front, back}

TEST(ClosedEdges, OpenEdgesCloseNothing) {
  const Room r;
  EXPECT_EQ(r.at({0.5f, 0, 0}, {0, 0, 0}), (Sides{false, false}));  // floor's front edge
  EXPECT_EQ(r.at({0, 1, 0.5f}, {1, 1, 0.5f}), (Sides{false, false})) << "ceiling's front edge";
  EXPECT_EQ(r.at({1, 1, 1}, {1, 0, 1}), (Sides{false, false}));  // back wall's free side
}

TEST(ClosedEdges, ConcaveCornersCloseOnTheirOwnSide) {
  const Room r;
  // The floor's back edge meets the back wall (a T-junction: one wall, two floor quads),
  // which rises in front of the floor only.
  EXPECT_EQ(r.at({0, 0, 1}, {0.5f, 0, 1}), (Sides{true, false}));
  EXPECT_EQ(r.at({1, 0, 1}, {0, 0, 1}), (Sides{true, false})) << "the wall's bottom edge";
  EXPECT_EQ(r.at({0, 0, 0}, {0, 1, 0}), (Sides{false, false})) << "left wall's front edge";
  EXPECT_EQ(r.at({0, 0, 1}, {0, 0, 0}), (Sides{true, false})) << "floor's left edge";
  EXPECT_EQ(r.at({0, 1, 1}, {1, 1, 1}), (Sides{true, false}))
      << "back wall's top, under the ceiling";
}

TEST(ClosedEdges, CoplanarContinuationClosesBothSidesAndAnOverlapNeither) {
  const Room r;
  EXPECT_EQ(r.at({0.5f, 0, 1}, {0.5f, 0, 0}), (Sides{true, true}));  // between the floor quads
  EXPECT_EQ(r.at({0, 0, 0}, {0.5f, 0, 1}), (Sides{true, true}));     // a quad's diagonal
  // The light lies within eps of the ceiling, which overlaps it: beyond the light's
  // edge the ceiling's own hit is the one to take.
  EXPECT_EQ(r.at({0.4f, 0.999f, 0.6f}, {0.6f, 0.999f, 0.6f}), (Sides{false, false}));
  EXPECT_EQ(r.at({0.4f, 0.999f, 0.6f}, {0.6f, 0.999f, 0.8f}), (Sides{true, true}));
}

TEST(ClosedEdges, ABoxIsClosedBehindItsFacesAndInFrontWhereItMeetsTheFloor) {
  const Room r;
  // The top's edges are convex: its sides go down, behind it.
  EXPECT_EQ(r.at({0.6f, 0.2f, 0.3f}, {0.6f, 0.2f, 0.5f}), (Sides{false, true}));
  // A side's bottom edge: its own bottom face behind it, and the floor in front of it too,
  // found past the exact match with the bottom face.
  EXPECT_EQ(r.at({0.6f, 0, 0.3f}, {0.8f, 0, 0.3f}, P{0, 0, -1}), (Sides{true, true}));
  // The bottom's same edge: the floor overlaps it, the side rises behind it.
  EXPECT_EQ(r.at({0.6f, 0, 0.3f}, {0.8f, 0, 0.3f}, P{0, -1, 0}), (Sides{false, true}));
}

TEST(ClosedEdges, AGapThinnerThanEpsIsACorner) {
  const Room r;
  EXPECT_EQ(r.at({0.3f, 0.005f, 0.2f}, {0.1f, 0.005f, 0.2f}), (Sides{true, true}));
  EXPECT_EQ(r.at({0.3f, 0.02f, 0.8f}, {0.1f, 0.02f, 0.8f}), (Sides{false, false}));
}

TEST(ClosedEdges, TrianglesOfNoAreaKeepEveryEdge) {
  std::vector<RgTriangle> tris(2);  // a point, and three points on a line
  tris[1].v1[0] = 1.0f;
  tris[1].v2[0] = 2.0f;
  const std::vector<uint32_t> bits = closed_edges(tris, kEps);
  EXPECT_EQ(bits[0], kAllEdgesClosed);
  EXPECT_EQ(bits[1], kAllEdgesClosed);
}

}  // namespace
}  // namespace rg
