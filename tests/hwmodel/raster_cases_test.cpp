// Watertightness on random closed fans at every configuration, piglit's small-triangle cases,
// extreme triangles (run under UBSan in the sanitizer build), the fixed-point depth unit
// against a double-precision plane, and the table-mode coverage difference against the bound
// implied by the table's row error.
#include "log_warp.h"
#include "logpsm/hw/exp_unit.h"
#include "logpsm/hw/raster.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <string>
#include <utility>
#include <vector>

namespace logpsm::hw {
namespace {

using test_warps::log_warp;

// A vertex exactly on the fixed-point grid (S, P): s = S / s_scale and p = P / p_scale are
// exact in double (both scales are powers of two for power-of-two maps), so snapping returns
// (S, P) unchanged.
ClipVertex on_grid(const ShadowMapRasterizer& raster, int64_t S, int64_t P, double z = 0.5) {
  return ClipVertex{double(S) / raster.s_scale(), double(P) / raster.p_scale(), z, 1.0};
}

// Orientation of (a, b, x) in exact integer arithmetic (the products are below 2^62 for the
// maps used here): > 0 left of a->b.
int64_t orient(int64_t aS, int64_t aP, int64_t bS, int64_t bP, int64_t xS, int64_t xP) {
  return (bS - aS) * (xP - aP) - (bP - aP) * (xS - aS);
}

struct FanConfig {
  int bin, block, sub;
  double far_over_near;  // 0 = linear
};

std::string name(const FanConfig& c) {
  return "bin " + std::to_string(c.bin) + "/" + std::to_string(c.block) + "/" +
         std::to_string(c.sub) +
         (c.far_over_near > 0 ? " log f/n=" + std::to_string(int(c.far_over_near)) : " linear");
}

// 1,000 random closed fans (a centre and a ring of 3..24 vertices in angular order, all at
// random sub-texel positions) into the coverage-count buffer, one fan per frame, at every
// hierarchy and in linear and log mode. Every texel centre of the fan's box that is not exactly
// on the fan's outer boundary is probed: inside the star polygon exactly 1, outside 0 (the
// interior spokes are shared edges, so the top-left rule must give each centre to one fan
// triangle). The number of probed texels is computed independently and asserted.
TEST(RasterFans, ThousandRandomClosedFansCoverEachTexelOnce) {
  constexpr int kMap = 128;
  const FanConfig configs[] = {{8, 4, 2, 0},     {16, 16, 4, 0},    {64, 16, 4, 0},
                               {128, 32, 8, 0},  {32, 8, 8, 1e3},   {64, 16, 4, 10},
                               {64, 16, 4, 1e3}, {128, 32, 8, 1e4}, {8, 8, 8, 1e2}};
  std::mt19937 rng(2024);
  for (const FanConfig& fc : configs) {
    RasterConfig config;
    config.tile_size = fc.bin;
    config.block_size = fc.block;
    config.sub_block_size = fc.sub;
    config.exp = {ExpMode::table_lerp, 16, 20};  // coarse rows: watertight anyway
    const MapTarget target{kMap, kMap, fc.far_over_near > 0 ? log_warp(fc.far_over_near) : Warp{}};
    ShadowMapRasterizer raster(config, target);
    raster.set_coverage_counting(true);
    const int64_t one = int64_t(raster.s_scale()) / kMap;  // S units per texel
    const auto& rows = raster.row_positions();
    int64_t probed_total = 0, inside_total = 0, wrong = 0;
    std::string first_wrong;
    const int fans = fc.far_over_near == 1e3 && fc.bin == 64 ? 400 : 75;  // 1,000 in all
    for (int f = 0; f < fans; ++f) {
      // Centre and radius in texels; P through the row table so log fans span similar rows.
      const int ci = 14 + int(rng() % (kMap - 28)), cj = 14 + int(rng() % (kMap - 28));
      const int radius = 2 + int(rng() % 11);
      const int64_t cS = int64_t(ci) * one + int64_t(rng() % uint64_t(one));
      const int64_t cP = rows[size_t(cj)] + int64_t(rng() % 97) - 48;
      const int n = 3 + int(rng() % 22);
      std::vector<int64_t> rS(static_cast<size_t>(n)), rP(static_cast<size_t>(n));
      const double phase = 2 * std::numbers::pi * double(rng() % 1000) / 1000.0;
      for (int k = 0; k < n; ++k) {
        // Angles strictly increasing with jitter below half a step: a star-shaped ring.
        const double a =
            phase + 2 * std::numbers::pi * (k + 0.4 * double(rng() % 1000) / 1000.0) / n;
        const double r = radius * (0.5 + 0.5 * double(rng() % 1000) / 1000.0);
        const int di = int(std::lround(r * std::cos(a) * 1000)),
                  dj = int(std::lround(r * std::sin(a) * 1000));
        rS[size_t(k)] = cS + int64_t(di) * one / 1000;
        const int j = std::clamp(cj + dj / 1000, 0, kMap - 1);
        const int j2 = std::clamp(j + (dj >= 0 ? 1 : -1), 0, kMap - 1);
        const int frac = std::abs(dj % 1000);
        rP[size_t(k)] = rows[size_t(j)] + (rows[size_t(j2)] - rows[size_t(j)]) * frac / 1000;
      }
      // The ring must be counter-clockwise around the centre and every fan triangle
      // non-degenerate for the star-polygon classification below.
      bool valid = true;
      for (int k = 0; k < n; ++k) {
        valid &= orient(cS, cP, rS[size_t(k)], rP[size_t(k)], rS[size_t((k + 1) % n)],
                        rP[size_t((k + 1) % n)]) > 0;
      }
      if (!valid) {
        --f;
        continue;
      }
      std::vector<ClipTriangle> fan;
      for (int k = 0; k < n; ++k) {
        const size_t a = size_t(k), b = size_t((k + 1) % n);
        fan.push_back({{on_grid(raster, cS, cP), on_grid(raster, rS[a], rP[a]),
                        on_grid(raster, rS[b], rP[b])}});
      }
      raster.clear();
      raster.draw(fan);
      const auto& count = raster.coverage_counts();
      for (int j = 0; j < kMap; ++j) {
        for (int i = 0; i < kMap; ++i) {
          const int64_t S = int64_t(i) * one + one / 2, P = rows[size_t(j)];
          // Inside the closed star polygon: in some closed fan triangle. On the boundary: on
          // some closed outer segment. Boundary centres are not probed (either side may own
          // them by the top-left rule of the *outer* edges' neighbours, which are absent).
          bool inside = false, on_boundary = false;
          for (int k = 0; k < n; ++k) {
            const size_t a = size_t(k), b = size_t((k + 1) % n);
            const int64_t e0 = orient(cS, cP, rS[a], rP[a], S, P);
            const int64_t e1 = orient(rS[a], rP[a], rS[b], rP[b], S, P);
            const int64_t e2 = orient(rS[b], rP[b], cS, cP, S, P);
            if (e0 >= 0 && e1 >= 0 && e2 >= 0) {
              inside = true;
              on_boundary |= e1 == 0;
            }
          }
          const uint32_t c = count[size_t(j) * kMap + size_t(i)];
          if (on_boundary) {
            EXPECT_LE(c, 1u);
            continue;
          }
          ++probed_total;
          inside_total += inside;
          if (c != (inside ? 1u : 0u)) {
            if (wrong++ == 0) {
              first_wrong = "fan " + std::to_string(f) + " texel " + std::to_string(i) + "," +
                            std::to_string(j) + " count " + std::to_string(c);
            }
          }
        }
      }
    }
    EXPECT_EQ(wrong, 0) << name(fc) << ": " << first_wrong;
    // Every fan probes the whole map except its boundary centres.
    EXPECT_GE(probed_total, int64_t(fans) * (kMap * kMap - 200)) << name(fc);
    EXPECT_GT(inside_total, int64_t(fans) * 8) << name(fc);
  }
}

// piglit triangle-rasterization: triangles of 3/16 texel around a texel centre, shifted across it
// one sub-texel step at a time, in several shapes and both windings; the model must equal the
// per-texel reference exactly, linear and log, and the centre texel's coverage must follow the
// exact edge test (some shifts cover it, some do not). With the counters off the traversal
// takes the functional path (row spans instead of the classified hierarchy): the same.
TEST(RasterPiglit, SmallTrianglesAroundATexelCentre) {
  for (const auto& [warp, counted] : {std::pair{Warp{}, true}, std::pair{log_warp(1e3), true},
                                      std::pair{Warp{}, false}, std::pair{log_warp(1e3), false}}) {
    RasterConfig config;
    config.exp.mode = ExpMode::exact;
    config.count_events = counted;
    config.counter_source = RasterConfig::CounterSource::walk;  // the hierarchy itself
    const MapTarget target{16, 16, warp};
    ShadowMapRasterizer raster(config, target);
    const int64_t one = int64_t(raster.s_scale()) / 16;  // 256 sub-texel steps
    const int64_t size = one * 3 / 16;                   // 48 steps
    const auto& rows = raster.row_positions();
    // A row step of the same physical size: one sub-texel step of p is one P unit for linear
    // maps, and (row spacing / 256) for log maps.
    const int64_t row_unit = std::max<int64_t>(1, (rows[9] - rows[8]) / one);
    const int64_t shapes[4][3][2] = {{{0, 0}, {1, 0}, {0, 1}},
                                     {{0, 0}, {1, 1}, {-1, 1}},
                                     {{-1, -1}, {1, 0}, {0, 1}},
                                     {{0, 1}, {-1, -1}, {1, -1}}};
    int covered_cases = 0, empty_cases = 0;
    for (int shape = 0; shape < 4; ++shape) {
      for (int reverse = 0; reverse < 2; ++reverse) {
        for (int64_t dy = -size; dy <= size; dy += 8) {
          std::vector<ClipTriangle> batch;
          for (int64_t dx = -size; dx <= size; dx += 2) {
            ClipTriangle tri;
            for (int v = 0; v < 3; ++v) {
              const int w = reverse ? 2 - v : v;
              const int64_t S = 8 * one + one / 2 + dx + shapes[shape][w][0] * size;
              const int64_t P = rows[8] + (dy + shapes[shape][w][1] * size) * row_unit;
              tri.v[v] = on_grid(raster, S, P, 0.25 + 0.001 * double(dx + size));
            }
            raster.clear();
            raster.draw(std::span(&tri, 1));
            const DepthMap reference =
                rasterize_reference(config, target, std::span(&tri, 1), true);
            ASSERT_EQ(raster.depth().texels, reference.texels)
                << "shape " << shape << " dx " << dx << " dy " << dy;
            const bool centre = raster.depth().at(8, 8) != raster.depth().max_value();
            (centre ? covered_cases : empty_cases)++;
            batch.push_back(tri);
          }
          // The whole row of shifts in one draw equals the reference too (depth test order).
          raster.clear();
          raster.draw(batch);
          ASSERT_EQ(raster.depth().texels, rasterize_reference(config, target, batch, true).texels);
        }
      }
    }
    EXPECT_GT(covered_cases, 50);
    EXPECT_GT(empty_cases, 50);
  }
}

// Extreme input: vertices at the guard-band limit (s, p = -1 and 2), far beyond it (clipped),
// one-unit slivers, f/n = 1e5, vertex depths of +-1e6 (saturated to the unit's input range),
// w at the near epsilon, and big maps. Run in the sanitizer build with signed-overflow checks:
// no reports; the model still equals the reference, with the counters on (the classified
// hierarchy) and off (the functional row spans).
TEST(RasterExtreme, RangeLimitsSliversAndHugeDepthsMatchTheReference) {
  for (const auto& [fn, counted] :
       {std::pair{0.0, true}, std::pair{1e3, true}, std::pair{1e5, true}, std::pair{0.0, false},
        std::pair{1e3, false}, std::pair{1e5, false}}) {
    RasterConfig config;
    config.exp.mode = ExpMode::exact;
    config.count_events = counted;
    config.counter_source = RasterConfig::CounterSource::walk;  // the hierarchy itself
    config.depth_bits = fn == 1e3 ? 32 : 24;
    const MapTarget target{256, 256, fn > 0 ? log_warp(fn) : Warp{}};
    ShadowMapRasterizer raster(config, target);
    const double unit = 1.0 / raster.s_scale(), p_unit = 1.0 / raster.p_scale();
    std::vector<ClipTriangle> tris = {
        // Corners of the guard band.
        {{{-1, -1, 0.2, 1}, {2, -1, 0.4, 1}, {2, 2, 0.9, 1}}},
        {{{-1, -1, 0.3, 1}, {2, 2, 0.1, 1}, {-1, 2, 0.7, 1}}},
        // Far beyond it (clipped to it), homogeneous.
        {{{-1e9, -3e8, 0.5e9, 1e9}, {4e9, -2e9, 0.5e9, 1e9}, {1e9, 8e9, 0.5e9, 1e9}}},
        // Slivers: one fixed-point unit wide, across the map and along a row.
        {{{0.01, 0.01, 0.2, 1}, {0.99, 0.97, 0.6, 1}, {0.01 + unit, 0.01, 0.4, 1}}},
        {{{-0.5, 0.5, 0.2, 1}, {1.5, 0.5 + p_unit, 0.6, 1}, {1.5, 0.5, 0.4, 1}}},
        // Huge and tiny depths (saturated at +-2^16 per vertex, clamped per texel).
        {{{0.1, 0.1, 1e6, 1}, {0.9, 0.2, -1e6, 1}, {0.5, 0.9, 0.5, 1}}},
        {{{0.2, 0.3, 1e300, 1}, {0.8, 0.3, -1e300, 1}, {0.5, 0.6, 0.5, 1}}},
        // A vertex just in front of the near plane (w = 2 epsilon): huge s, p, z after divide.
        {{{0.3e-6, 0.4e-6, 1e-6, 2e-6}, {0.6, 0.2, 0.3, 1}, {0.4, 0.8, 0.3, 1}}},
        // Steep depth along a sliver: large plane coefficients, small shift.
        {{{0.2, 0.2, 0.0, 1}, {0.8, 0.8, 0.0, 1}, {0.2 + unit, 0.2, 60000.0, 1}}},
    };
    raster.draw(tris);
    const DepthMap reference = rasterize_reference(config, target, tris, true);
    int64_t differences = 0;
    for (size_t k = 0; k < reference.texels.size(); ++k) {
      differences += raster.depth().texels[k] != reference.texels[k];
    }
    EXPECT_EQ(differences, 0) << "f/n " << fn;
    EXPECT_GT(raster.counters().value("clipper.triangles_clipped"), 0u);
  }
  // The largest map at the largest subtexel budget that the int64 edge budget allows.
  for (const bool counted : {true, false}) {
    RasterConfig config;
    config.subtexel_bits = 16;
    config.exp.mode = ExpMode::exact;
    config.count_events = counted;
    config.counter_source = RasterConfig::CounterSource::walk;  // the hierarchy itself
    const MapTarget target{8192, 64, log_warp(1e5)};
    ShadowMapRasterizer raster(config, target);
    const std::vector<ClipTriangle> tris = {
        {{{-1, -1, 0.2, 1}, {2, -1, 0.4, 1}, {2, 2, 0.9, 1}}},
        {{{-1, 2, 0.2, 1}, {2, -1, 0.4, 1}, {0.5, 0.5, 0.9, 1}}}};
    raster.draw(tris);
    EXPECT_EQ(raster.depth().texels, rasterize_reference(config, target, tris, true).texels);
    if (!counted) continue;
    EXPECT_GT(raster.counters().value("traversal.texels_covered"), 8192u * 4u);
    // Edges spanning the map in p exceed the 32-bit stepping budget: the 64-bit lanes ran.
    EXPECT_GT(raster.counters().value("traversal.triangles_step64"), 0u);
  }
}

// The depth unit against a double-precision plane (docs/hardware-model.md, "Depth unit": within
// one step of the stored depth, 24 and 32 bits): exact rows, the plane solved in double from the
// snapped vertices and evaluated at every covered texel centre.
TEST(RasterDepth, FixedPointPlaneWithinOneStepOfDouble) {
  for (const int bits : {24, 32}) {
    for (const Warp& warp : {Warp{}, log_warp(1e3)}) {
      RasterConfig config;
      config.exp.mode = ExpMode::exact;
      config.depth_bits = bits;
      const MapTarget target{256, 256, warp};
      ShadowMapRasterizer raster(config, target);
      std::mt19937 rng(99);
      std::uniform_real_distribution<double> pos(-0.2, 1.2), depth(0.0, 1.0);
      int64_t checked = 0, max_step = 0;
      for (int n = 0; n < 60; ++n) {
        int64_t S[3], P[3];
        double z[3];
        ClipTriangle tri;
        for (int k = 0; k < 3; ++k) {
          S[k] = std::llround(pos(rng) * raster.s_scale());
          P[k] = std::llround(pos(rng) * raster.p_scale());
          z[k] = depth(rng);
          tri.v[k] = on_grid(raster, S[k], P[k], z[k]);
        }
        raster.clear();
        raster.draw(std::span(&tri, 1));
        // z = z0 + a (S - S0) + b (P - P0), Cramer's rule in long double.
        using R = long double;
        const R dS1 = S[1] - S[0], dP1 = P[1] - P[0], dS2 = S[2] - S[0], dP2 = P[2] - P[0];
        const R det = dS1 * dP2 - dS2 * dP1;
        if (det == 0) continue;
        const R a = ((z[1] - z[0]) * dP2 - (z[2] - z[0]) * dP1) / det;
        const R b = (dS1 * (z[2] - z[0]) - dS2 * (z[1] - z[0])) / det;
        const DepthMap& map = raster.depth();
        const int64_t one = int64_t(raster.s_scale()) / 256;
        for (int j = 0; j < 256; ++j) {
          for (int i = 0; i < 256; ++i) {
            const uint32_t q = map.at(i, j);
            if (q == map.max_value()) continue;
            const R Si = R(int64_t(i) * one + one / 2), Pj = R(raster.row_positions()[size_t(j)]);
            R zr = z[0] + a * (Si - S[0]) + b * (Pj - P[0]);
            zr = std::clamp<R>(zr, 0, 1);
            const int64_t expected = int64_t(std::floor(zr * R(map.max_value()) + R(0.5)));
            max_step = std::max<int64_t>(max_step, std::llabs(int64_t(q) - expected));
            ++checked;
          }
        }
      }
      EXPECT_LE(max_step, 1) << bits << " bits, " << (warp.logarithmic ? "log" : "linear");
      EXPECT_GT(checked, 50000);
    }
  }
}

// Table mode: coverage differs from exact mode only where the table's row P and the exact P
// straddle an edge. With the row error d_j = |P_table - P_exact| of row j, a texel can change
// only if some edge passes within d_j + 1 P units of its exact centre along P; the count of
// coverage differences on a soup (coverage counts, so every fragment is compared) must stay
// within the count of such candidate texels, and that bound must itself be a small fraction of
// the covered texels (the table's error is sub-row).
TEST(RasterTable, DifferenceCountWithinTheTableErrorBound) {
  const Warp warp = log_warp(1e3);
  const MapTarget target{128, 128, warp};
  RasterConfig exact_config, table_config;
  exact_config.exp.mode = ExpMode::exact;
  table_config.exp = {ExpMode::table_lerp, 8, 16};
  ShadowMapRasterizer exact(exact_config, target), table(table_config, target);
  exact.set_coverage_counting(true);
  table.set_coverage_counting(true);
  const auto& re = exact.row_positions();
  const auto& rt = table.row_positions();
  std::mt19937 rng(77);
  std::uniform_int_distribution<int64_t> S_dist(0, int64_t(exact.s_scale()));
  std::uniform_int_distribution<int64_t> P_dist(0, int64_t(exact.p_scale()));
  std::vector<ClipTriangle> soup;
  std::vector<std::array<int64_t, 6>> vertices;
  for (int n = 0; n < 150; ++n) {
    std::array<int64_t, 6> v;
    ClipTriangle tri;
    for (int k = 0; k < 3; ++k) {
      v[size_t(2 * k)] = S_dist(rng);
      v[size_t(2 * k + 1)] = P_dist(rng);
      tri.v[k] = on_grid(exact, v[size_t(2 * k)], v[size_t(2 * k + 1)]);
    }
    soup.push_back(tri);
    vertices.push_back(v);
  }
  exact.draw(soup);
  table.draw(soup);
  int64_t differences = 0, covered = 0;
  for (size_t k = 0; k < exact.coverage_counts().size(); ++k) {
    differences +=
        std::llabs(int64_t(exact.coverage_counts()[k]) - int64_t(table.coverage_counts()[k]));
    covered += exact.coverage_counts()[k];
  }
  // Candidates: (triangle, texel) pairs with an edge within d_j + 1 of the centre along P.
  const int64_t one = int64_t(exact.s_scale()) / 128;
  int64_t candidates = 0;
  for (const auto& v : vertices) {
    for (int j = 0; j < 128; ++j) {
      const double d = double(std::llabs(rt[size_t(j)] - re[size_t(j)])) + 1.0;
      for (int i = 0; i < 128; ++i) {
        const int64_t Si = int64_t(i) * one + one / 2;
        bool near = false;
        for (int e = 0; e < 3 && !near; ++e) {
          const int64_t S0 = v[size_t(2 * e)], P0 = v[size_t(2 * e + 1)];
          const int64_t S1 = v[size_t((2 * e + 2) % 6)], P1 = v[size_t((2 * e + 3) % 6)];
          if (S0 == S1 || Si < std::min(S0, S1) || Si > std::max(S0, S1)) continue;
          const double P_edge = double(P0) + double(P1 - P0) * double(Si - S0) / double(S1 - S0);
          near = std::fabs(P_edge - double(re[size_t(j)])) <= d;
        }
        candidates += near;
      }
    }
  }
  EXPECT_LE(differences, candidates);
  EXPECT_GT(differences, 0);  // the table is coarse enough to move some rows across edges
  EXPECT_LT(double(candidates), 0.05 * double(covered)) << "the bound is not sub-row";
}

}  // namespace
}  // namespace logpsm::hw

namespace logpsm::hw {
namespace {

// Slope-scaled bias in log space against acne: a tilted plane (depth rising along s and t) is
// rasterized into a log map with the unit's bias and looked up at many points, as the lookup
// pass does without receiver-plane bias: the receiver's own depth at the point against the
// stored depth of the nearest texel. Without bias about half the points self-shadow; with
// slope_bias = 0.6 and 2 LSBs none does, and the applied bias is within a stated factor of the
// bias the worst point of its row needed.
TEST(RasterBias, SlopeScaledBiasRemovesAcneOnATiltedPlaneWithinFactorTwo) {
  const Warp warp = log_warp(1e3);
  const MapTarget target{256, 256, warp};
  const auto plane_z = [](double s, double p) { return 0.2 + 0.3 * s + 0.4 * p; };
  const std::vector<ClipTriangle> quad = {{{{-0.1, -0.1, plane_z(-0.1, -0.1), 1},
                                            {1.1, -0.1, plane_z(1.1, -0.1), 1},
                                            {1.1, 1.1, plane_z(1.1, 1.1), 1}}},
                                          {{{-0.1, -0.1, plane_z(-0.1, -0.1), 1},
                                            {1.1, 1.1, plane_z(1.1, 1.1), 1},
                                            {-0.1, 1.1, plane_z(-0.1, 1.1), 1}}}};
  const auto render = [&](double slope, int constant) {
    RasterConfig config;
    config.exp.mode = ExpMode::exact;
    config.slope_bias = slope;
    config.constant_bias = constant;
    ShadowMapRasterizer raster(config, target);
    raster.draw(quad);
    // The bias reaches the reference too (the same per-row arithmetic).
    EXPECT_EQ(raster.depth().texels, rasterize_reference(config, target, quad, true).texels);
    return raster.depth();
  };
  const DepthMap plain = render(0.0, 0), biased = render(0.6, 2);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double max_value = double(plain.max_value());
  int64_t acne_plain = 0, acne_biased = 0, points = 0;
  std::vector<double> needed(256, 0.0);  // per row: the largest receiver - stored (LSB)
  for (int n = 0; n < 200000; ++n) {
    const double s = unit(rng), t = unit(rng);
    const double p = exact_inverse_warp(warp, t);
    const int i = std::min(255, int(s * 256)), j = std::min(255, int(t * 256));
    const double receiver = plane_z(s, p) * max_value;  // in LSBs, unquantized
    const double stored = double(plain.at(i, j));
    needed[size_t(j)] = std::max(needed[size_t(j)], receiver - stored);
    acne_plain += receiver > stored + 0.5;
    acne_biased += receiver > double(biased.at(i, j)) + 0.5;
    ++points;
  }
  EXPECT_GT(acne_plain, points / 4);  // the test sees acne without bias
  EXPECT_EQ(acne_biased, 0);
  // Applied bias per row against the worst point's need (+1 LSB of quantization).
  double worst_ratio = 0;
  for (int j = 0; j < 256; ++j) {
    const double applied = double(biased.at(128, j)) - double(plain.at(128, j));
    worst_ratio = std::max(worst_ratio, applied / (needed[size_t(j)] + 1.0));
  }
  RecordProperty("worst_bias_ratio", std::to_string(worst_ratio));
  RecordProperty("acne_without_bias", std::to_string(acne_plain) + " of " + std::to_string(points));
  EXPECT_LE(worst_ratio, 2.0) << "bias larger than twice what the worst point needed";
  EXPECT_GE(worst_ratio, 1.0);
}

}  // namespace
}  // namespace logpsm::hw
