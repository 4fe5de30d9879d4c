// Setup in AVX-512 lanes, eight triangles at once, against the scalar code it must equal bit for
// bit (an independent implementation of the same arithmetic).
//
// clip_and_snap8 (hwmodel/clipper.h) against clip_triangle followed by snap_vertex. A lane is taken
// exactly when the scalar clipper leaves its triangle whole (finite, inside every plane, w > 0);
// its three snapped vertices are then the scalar's in the scalar's canonical order, and the counts
// are the scalar's. The triangles mix the common case with every way out of it: vertices outside
// each guard-band plane or behind the near plane, NaN and infinite coordinates, w <= 0 with a
// non-positive epsilon, w below a large epsilon, vertices exactly on the planes, repeated
// coordinates (the canonical order's ties on s, p, z and w), negative zeros, and coordinates whose
// scaled values are halves (the rounding's ties).
//
// setup_lanes8 with finish_setup_lane (hwmodel/setup_lanes.h) against orient_counter_clockwise,
// setup_triangle and compute_texel_box (setup.h, binner.h): edges, every word of the depth plane,
// the vertex box and the texel box, for linear and log maps and 32-, 24- and 16-bit depth, over
// triangles of both windings, zero area (collinear and repeated vertices), edges along rows and
// columns (the ownership rule), flat and steep depth (normalisation shifts from 62 down), depths
// beyond the depth unit's +-2^16 and infinite ones, boxes partly or wholly off the map and boxes
// between texel centres. (These caught GCC contracting the lanes' a * b - c into one rounding:
// the build now passes -ffp-contract=off.)
#include "hwmodel/setup_lanes.h"
#include "hwmodel/clipper.h"
#include "hwmodel/setup.h"
#include "log_warp.h"
#include "logpsm/hw/raster.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <string>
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
        SnappedLanes lanes;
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
            ASSERT_EQ(lanes.S[k][lane], want.S)
                << "group " << group << " lane " << lane << " vertex " << k;
            ASSERT_EQ(lanes.P[k][lane], want.P)
                << "group " << group << " lane " << lane << " vertex " << k;
            ASSERT_TRUE(same_bits(lanes.z[k][lane], want.z))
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

using test_warps::log_warp;

// Eight snapped triangles drawn from the cases of the file comment.
SnappedLanes random_snapped(std::mt19937_64& rng, const MapLayout& layout) {
  const auto pick = [&](int64_t n) { return int64_t(rng() % uint64_t(n)); };
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const int64_t Sw = int64_t(layout.s_scale), Pw = int64_t(layout.p_scale);
  SnappedLanes lanes;
  for (int l = 0; l < kClipLanes; ++l) {
    // Mostly small triangles inside the map, some spanning the guard band [-1, 2].
    const bool big = pick(6) == 0;
    const int64_t S0 = big ? pick(3 * Sw) - Sw : pick(Sw), P0 = big ? pick(3 * Pw) - Pw : pick(Pw);
    const int64_t reach_s = big ? Sw : 1 + pick(40 << layout.subtexel_bits);
    const int64_t reach_p = big ? Pw : 1 + pick(std::max<int64_t>(2, Pw / 50));
    int64_t S[3], P[3];
    double z[3];
    for (int k = 0; k < 3; ++k) {
      S[k] = S0 + (k ? pick(2 * reach_s) - reach_s : 0);
      P[k] = P0 + (k ? pick(2 * reach_p) - reach_p : 0);
      z[k] = unit(rng);
    }
    switch (pick(12)) {
      case 0:  // collinear, or a repeated vertex: zero area
        S[2] = 2 * S[1] - S[0];
        P[2] = 2 * P[1] - P[0];
        if (pick(2)) S[2] = S[0], P[2] = P[0];
        break;
      case 1:  // an edge along a row (dP = 0) and one along a column (dS = 0)
        P[1] = P[0];
        S[2] = S[1];
        break;
      case 2:  // flat depth: a = b = 0, shift 62
        z[1] = z[2] = z[0];
        break;
      case 3:  // steep depth over a tiny triangle: small shifts
        S[1] = S[0] + 1;
        P[2] = P[0] + 1;
        S[2] = S[0];
        P[1] = P[0];
        z[1] = z[0] + 1e4 * unit(rng);
        break;
      case 4:  // depths beyond the unit's +-2^16, and infinite ones
        z[pick(3)] = pick(2) ? 1e6 : -std::numeric_limits<double>::infinity();
        break;
      case 5:  // between texel centres: often no texel
        for (int k = 0; k < 3; ++k) {
          S[k] = (S0 >> layout.subtexel_bits << layout.subtexel_bits) + pick(layout.s_half);
          P[k] = P0 + pick(3);
        }
        break;
      default:
        break;
    }
    for (int k = 0; k < 3; ++k) {
      lanes.S[k][l] = S[k];
      lanes.P[k][l] = P[k];
      lanes.z[k][l] = z[k];
    }
  }
  return lanes;
}

TEST(SetupLanes, EightAtOnceEqualTheScalarSetup) {
  if (!clip_lanes_available()) GTEST_SKIP() << "the CPU lacks AVX-512 F and DQ";
  std::mt19937_64 rng(7u);
  int oriented = 0, dropped = 0, with_texels = 0, without = 0, searched = 0, log_found = 0;
  for (const MapTarget& target :
       {MapTarget{2048, 2048, Warp{}}, MapTarget{300, 77, Warp{}},
        MapTarget{1024, 1024, log_warp(1e3)}, MapTarget{64, 333, log_warp(1e5)}}) {
    for (const int depth_bits : {32, 24, 16}) {
      RasterConfig config;
      config.depth_bits = depth_bits;
      const MapLayout layout = make_map_layout(config, target);
      const ShadowMapRasterizer raster(config, target);
      const std::vector<int64_t>& rows = raster.row_positions();
      for (int group = 0; group < 1500; ++group) {
        const SnappedLanes in = random_snapped(rng, layout);
        SetupLanes lanes;
        setup_lanes8(layout, rows, in, lanes);
        for (int l = 0; l < kClipLanes; ++l) {
          SnappedVertex v[3];
          for (int k = 0; k < 3; ++k) v[k] = {in.S[k][l], in.P[k][l], in.z[k][l]};
          const bool ok = orient_counter_clockwise(v);
          ASSERT_EQ(bool(lanes.oriented >> l & 1u), ok) << "group " << group << " lane " << l;
          if (!ok) {
            ++dropped;
            continue;
          }
          ++oriented;
          SetupTriangle want, got;
          setup_triangle(layout, v, want);
          finish_setup_lane(layout, lanes, l, got);
          const std::string where = "group " + std::to_string(group) + " lane " +
                                    std::to_string(l) + " bits " + std::to_string(depth_bits);
          for (int k = 0; k < 3; ++k) {
            ASSERT_EQ(got.A[k], want.A[k]) << where;
            ASSERT_EQ(got.B[k], want.B[k]) << where;
            ASSERT_EQ(got.C[k], want.C[k]) << where;
          }
          ASSERT_EQ(got.depth.shift, want.depth.shift) << where;
          ASSERT_EQ(got.depth.QP, want.depth.QP) << where;
          ASSERT_EQ(got.depth.dZi, want.depth.dZi) << where;
          ASSERT_EQ(got.depth.R_lo, want.depth.R_lo) << where;
          ASSERT_EQ(got.depth.R_hi, want.depth.R_hi) << where;
          ASSERT_EQ(got.depth.col_ref, want.depth.col_ref) << where;
          const VertexBox vb = vertex_box(v), lane_vb = lane_vertex_box(lanes, l);
          ASSERT_EQ(lane_vb.S_min, vb.S_min) << where;
          ASSERT_EQ(lane_vb.S_max, vb.S_max) << where;
          ASSERT_EQ(lane_vb.P_min, vb.P_min) << where;
          ASSERT_EQ(lane_vb.P_max, vb.P_max) << where;
          const TexelBox box = compute_texel_box(layout, rows, vb);
          (box.empty() ? without : with_texels) += 1;
          if (!(lanes.box_found >> l & 1u)) {  // left to the search (log maps only)
            ASSERT_TRUE(layout.logarithmic) << where;
            ++searched;
            continue;
          }
          const TexelBox lane_box = lane_texel_box(lanes, l);
          ASSERT_EQ(lane_box.col0, box.col0) << where;
          ASSERT_EQ(lane_box.col1, box.col1) << where;
          ASSERT_EQ(lane_box.row0, box.row0) << where;
          ASSERT_EQ(lane_box.row1, box.row1) << where;
          log_found += layout.logarithmic;
        }
      }
    }
  }
  EXPECT_GT(dropped, 5000);
  EXPECT_GT(oriented, 50000);
  EXPECT_GT(with_texels, 20000);
  EXPECT_GT(without, 5000);
  // The warp's guess is confirmed for nearly every log-map box; the rest are searched.
  EXPECT_GT(log_found, 20 * searched);
}

}  // namespace
