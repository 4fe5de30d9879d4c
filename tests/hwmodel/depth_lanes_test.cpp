// row_bases8 (hwmodel/depth_lanes.h): the depth row bases of eight rows in AVX-512 lanes, built
// from 32-bit halves of the 128-bit product, against the scalar DepthPlane::row_base (the
// Int128 arithmetic of setup.h): planes set up from real triangles of linear and log layouts,
// and synthetic planes at the edges of the bit budget (|QP| up to 2^61 - 1, P anywhere in the
// guard band [-2^57, 2^58] of the largest Pw, every shift 0..62, |R| up to 2^125).
#include "hwmodel/depth_lanes.h"
#include "hwmodel/setup.h"
#include "logpsm/hw/raster.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>

namespace {

using namespace logpsm::hw;

#ifdef LOGPSM_HW_DEPTH_LANES8
bool runs_avx512() {
  return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq");
}

// Compares the eight lanes with the scalar; false (after a failure) on the first mismatch.
bool same_bases(const DepthPlane& plane, const int64_t P[8], const char* what, int trial) {
  alignas(64) int64_t lanes[8];
  row_bases8(plane, P, lanes);
  for (int k = 0; k < 8; ++k) {
    EXPECT_EQ(lanes[k], plane.row_base(P[k]))
        << what << " trial " << trial << " lane " << k << " P " << P[k] << " R " << plane.R_hi
        << ":" << plane.R_lo << " QP " << plane.QP << " shift " << plane.shift;
    if (lanes[k] != plane.row_base(P[k])) return false;
  }
  return true;
}
#endif

TEST(DepthLanes, RowBasesOfSetUpPlanesMatchTheScalar) {
#ifdef LOGPSM_HW_DEPTH_LANES8
  if (!runs_avx512()) GTEST_SKIP() << "this machine does not run AVX-512 F and DQ";
  std::mt19937_64 rng(17u);
  std::uniform_real_distribution<double> unit(0.0, 1.0), guard(-1.0, 2.0), depth(-2.0, 3.0);
  const Warp log_warp = Warp::from_k(999.0);
  int checked = 0;
  for (const MapTarget& target : {MapTarget{2048, 2048, Warp{}}, MapTarget{2048, 2048, log_warp},
                                  MapTarget{3, 5, log_warp}}) {
    RasterConfig config;
    config.depth_bits = 32;
    const MapLayout layout = make_map_layout(config, target);
    for (int trial = 0; trial < 3000; ++trial) {
      // Vertices anywhere in the guard band (large triangles: large |P - P0|) or within a few
      // texels of each other (steep planes: large |QP|).
      const bool small = trial % 2 == 0;
      const double s0 = guard(rng), p0 = guard(rng);
      SnappedVertex v[3];
      for (int n = 0; n < 3; ++n) {
        const double s = small ? s0 + 4.0 * unit(rng) / target.width : guard(rng);
        const double p = small ? p0 + 4.0 * unit(rng) / target.height : guard(rng);
        v[n] = snap_vertex(layout, ScreenVertex{s, p, depth(rng)});
      }
      if (!orient_counter_clockwise(v)) continue;
      const DepthPlane plane = make_depth_plane(layout, v);
      alignas(64) int64_t P[8];
      for (int64_t& row : P) row = snap_vertex(layout, ScreenVertex{0.0, guard(rng), 0.0}).P;
      if (!same_bases(plane, P, "set-up", trial)) return;
      checked += 8;
    }
  }
  EXPECT_GT(checked, 3 * 2900 * 8);
#else
  GTEST_SKIP() << "no AVX-512 lanes in this build";
#endif
}

TEST(DepthLanes, RowBasesAtTheEdgesOfTheBudgetMatchTheScalar) {
#ifdef LOGPSM_HW_DEPTH_LANES8
  if (!runs_avx512()) GTEST_SKIP() << "this machine does not run AVX-512 F and DQ";
  std::mt19937_64 rng(19u);
  constexpr int64_t kQpMax = (int64_t{1} << 61) - 1;
  constexpr int64_t kPw = int64_t{1} << 57;  // the largest Pw of the int64 budget: P in [-Pw, 2Pw]
  const auto pick = [&](int64_t lo, int64_t hi) {
    return lo + int64_t(rng() % uint64_t(hi - lo + 1));
  };
  for (int trial = 0; trial < 20000; ++trial) {
    DepthPlane plane;
    plane.shift = trial % 63;  // every shift
    // |QP|: the largest, a power of two, small or random; either sign.
    int64_t qp = 0;
    switch (rng() % 4) {
      case 0:
        qp = kQpMax;
        break;
      case 1:
        qp = int64_t{1} << pick(0, 60);
        break;
      case 2:
        qp = pick(0, 1000);
        break;
      default:
        qp = pick(0, kQpMax);
    }
    plane.QP = rng() % 2 ? qp : -qp;
    // R = QS (S_ref - S0) + 2^(shift-1) + Z0 2^shift - QP P0: |R| < 2^125 (setup.h).
    const int64_t r_hi = pick(-(int64_t{1} << 61) + 1, (int64_t{1} << 61) - 1);
    plane.set_R((Int128(rng() % 4 == 0 ? r_hi >> pick(0, 61) : r_hi) << 64) + Int128(rng()));
    const int64_t P0 = pick(-kPw, 2 * kPw);  // rows near a vertex
    alignas(64) int64_t P[8];
    for (int64_t& row : P) {  // anywhere in the band, at its ends, or near P0
      switch (rng() % 3) {
        case 0:
          row = pick(-kPw, 2 * kPw);
          break;
        case 1:
          row = rng() % 2 ? -kPw : 2 * kPw;
          break;
        default:
          row = std::clamp<int64_t>(P0 + pick(-1000, 1000), -kPw, 2 * kPw);
      }
    }
    if (!same_bases(plane, P, "budget", trial)) return;
  }
#else
  GTEST_SKIP() << "no AVX-512 lanes in this build";
#endif
}

}  // namespace
