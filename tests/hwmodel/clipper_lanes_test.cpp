// clip_and_snap8 (hwmodel/clipper.h): eight triangles clipped and snapped at once, against the
// scalar clip_triangle followed by snap_vertex (the independent implementation it must equal bit
// for bit). A lane is taken exactly when the scalar clipper leaves its triangle whole (finite,
// inside every plane, w > 0); its three snapped vertices are then the scalar's in the scalar's
// canonical order, and the counts are the scalar's. The triangles mix the common case with every
// way out of it: vertices outside each guard-band plane or behind the near plane, NaN and
// infinite coordinates, w <= 0 with a non-positive epsilon, w below a large epsilon, vertices
// exactly on the planes, repeated coordinates (the canonical order's ties on s, p, z and w),
// negative zeros, and coordinates whose scaled values are halves (the rounding's ties).
#include "hwmodel/clipper.h"
#include "hwmodel/raster.h"
#include "hwmodel/setup.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

namespace {

using namespace logpsm::hw;

bool same_bits(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

ClipTriangle random_triangle(std::mt19937_64& rng, const MapLayout& layout) {
  std::uniform_real_distribution<double> inside(-1.0, 2.0), unit(0.0, 1.0);
  const double inf = std::numeric_limits<double>::infinity();
  const auto pick = [&](int n) { return int(rng() % uint64_t(n)); };
  ClipTriangle tri;
  for (ClipVertex& v : tri.v) {
    v = {inside(rng), inside(rng), unit(rng), pick(4) == 0 ? 0.5 + 2.0 * unit(rng) : 1.0};
    v.sh *= v.w;
    v.ph *= v.w;
    v.zh *= v.w;
  }
  switch (pick(14)) {
    case 0:  // outside one plane (or behind the near one)
      tri.v[pick(3)].sh = pick(2) ? 3.0 : -2.5;
      break;
    case 1:
      tri.v[pick(3)].ph = pick(2) ? 2.5 : -1.5;
      break;
    case 2:
      tri.v[pick(3)].w = pick(2) ? -0.5 : 0.0;
      break;
    case 9:  // w = 0 at s = p = 0: inside every plane when epsilon <= 0, but never divided by
      tri.v[pick(3)] = {0.0, 0.0, 0.5, 0.0};
      break;
    case 3: {  // not finite
      const double bad[3] = {std::nan(""), inf, -inf};
      double* field[4] = {&tri.v[0].sh, &tri.v[1].ph, &tri.v[2].zh, &tri.v[pick(3)].w};
      *field[pick(4)] = bad[pick(3)];
      break;
    }
    case 4:  // on the guard band's planes exactly
      tri.v[pick(3)].sh = kGuardBandMin * tri.v[0].w;
      tri.v[0].ph = kGuardBandMax * tri.v[0].w;
      break;
    case 5:  // ties in the canonical order: shared s, then p, then z, then w
      tri.v[1].sh = tri.v[0].sh;
      if (pick(2)) tri.v[1].ph = tri.v[0].ph;
      if (pick(2)) tri.v[1].zh = tri.v[0].zh;
      if (pick(2)) tri.v[2] = tri.v[pick(2)];
      break;
    case 6:  // negative and positive zeros compare equal
      tri.v[0].sh = 0.0;
      tri.v[1].sh = -0.0;
      tri.v[2].ph = -0.0;
      break;
    case 7: {  // scaled coordinates on halves of the fixed-point grid (w = 1)
      for (ClipVertex& v : tri.v) {
        v.w = 1.0;
        v.sh = (std::floor(v.sh * layout.s_scale) + 0.5) / layout.s_scale;
        v.ph = (std::floor(v.ph * layout.p_scale) - 0.5) / layout.p_scale;
      }
      break;
    }
    case 8:  // the largest double below 1/2 on the grid (x + 0.5 would round it up to 1)
      for (ClipVertex& v : tri.v) v.w = 1.0;
      tri.v[pick(3)].sh = 0.49999999999999994 / layout.s_scale;
      tri.v[pick(3)].ph = -0.49999999999999994 / layout.p_scale;
      break;
    default:  // the common case: left as drawn
      break;
  }
  return tri;
}

TEST(ClipperLanes, EightAtOnceEqualTheScalarClipAndSnap) {
  if (!clip_lanes_available()) GTEST_SKIP() << "the CPU lacks AVX-512 F and DQ";
  std::mt19937_64 rng(20261216u);
  int taken = 0, left = 0;
  // The rasterizer's epsilon is positive (RasterConfig validation); the functions take any, and
  // 0 and -1 let w = 0 and negative w reach the final w > 0 test.
  for (const double epsilon : {1e-5, 0.75, 0.0, -1.0}) {
    for (const MapTarget& target : {MapTarget{2048, 2048, Warp{}}, MapTarget{300, 77, Warp{}}}) {
      const MapLayout layout = make_map_layout(RasterConfig{}, target);
      for (int group = 0; group < 4000; ++group) {
        ClipTriangle tris[kClipLanes];
        for (ClipTriangle& t : tris) t = random_triangle(rng, layout);
        SnappedVertex lanes[3 * kClipLanes];
        ClipperCounts lane_counts;
        const unsigned mask = clip_and_snap8(tris, epsilon, layout, lanes, lane_counts);
        ClipperCounts scalar_taken;  // the scalar counts of the lanes taken
        for (int lane = 0; lane < kClipLanes; ++lane) {
          ScreenVertex out[kMaxClippedVertices];
          ClipperCounts counts;
          const int n = clip_triangle(tris[lane], epsilon, out, counts);
          const bool whole = n == 3 && counts.triangles_clipped == 0;
          ASSERT_EQ(bool(mask >> lane & 1u), whole) << "group " << group << " lane " << lane;
          if (!whole) {
            ++left;
            continue;
          }
          ++taken;
          scalar_taken.add(counts);
          for (int k = 0; k < 3; ++k) {
            const SnappedVertex want = snap_vertex(layout, out[k]);
            const SnappedVertex& got = lanes[3 * lane + k];
            ASSERT_EQ(got.S, want.S) << "group " << group << " lane " << lane << " vertex " << k;
            ASSERT_EQ(got.P, want.P) << "group " << group << " lane " << lane << " vertex " << k;
            ASSERT_TRUE(same_bits(got.z, want.z))
                << "group " << group << " lane " << lane << " vertex " << k;
          }
        }
        ASSERT_EQ(lane_counts.triangles_in, scalar_taken.triangles_in);
        ASSERT_EQ(lane_counts.triangles_out, scalar_taken.triangles_out);
        ASSERT_EQ(lane_counts.triangles_clipped, 0u);
        ASSERT_EQ(lane_counts.culled_behind_near + lane_counts.culled_outside_guard +
                      lane_counts.rejected_non_finite,
                  0u);
      }
    }
  }
  // Both outcomes occur often (the draw of cases above: about half the triangles are whole).
  EXPECT_GT(taken, 20000);
  EXPECT_GT(left, 20000);
}

}  // namespace
