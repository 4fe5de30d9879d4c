// ShadowMapRasterizer against the brute-force reference (the paper's Fig. 8), the top-left rule,
// order invariance, clipping, thread-count independence and the linear fallback of the warp.
#include "logpsm/hw/raster.h"
#include "hwmodel/binner.h"
#include "log_warp.h"
#include "logpsm/core/error.h"
#include "logpsm/hw/exp_unit.h"
#include "logpsm/hw/trace.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace logpsm::hw {
namespace {

// Eq. 75 for the single-map LogP with k = f/n - 1: c1 = -k/(1+k), c0 = -1/log1p(k).
using test_warps::log_warp;

// Random triangles in (s, t): a centre anywhere in [-0.2, 1.2]^2, vertices within `size` map
// units, mapped to p through the exact inverse warp (so log and linear cover similar texels);
// a quarter get a random homogeneous scale w in [0.5, 2].
// Depths in [z_min, z_max]; the default range exercises the depth clamp at both ends.
std::vector<ClipTriangle> random_soup(const Warp& warp, int count, double size, uint32_t seed,
                                      double z_min = -0.1, double z_max = 1.1) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> centre(-0.2, 1.2), offset(-1.0, 1.0), depth(z_min, z_max),
      scale(0.5, 2.0);
  std::vector<ClipTriangle> soup;
  for (int n = 0; n < count; ++n) {
    const double cs = centre(rng), ct = centre(rng);
    const bool homogeneous = n % 4 == 0;
    ClipTriangle tri;
    for (ClipVertex& v : tri.v) {
      const double s = cs + size * offset(rng);
      const double t = ct + size * offset(rng);
      const double p = warp.logarithmic ? exact_inverse_warp(warp, std::clamp(t, -0.5, 1.5)) : t;
      const double w = homogeneous ? scale(rng) : 1.0;
      v = {s * w, p * w, depth(rng) * w, w};
    }
    soup.push_back(tri);
  }
  return soup;
}

std::vector<bool> covered(const DepthMap& map) {
  std::vector<bool> out(map.texels.size());
  for (size_t k = 0; k < out.size(); ++k) out[k] = map.texels[k] != map.max_value();
  return out;
}

int64_t count_differences(const DepthMap& a, const DepthMap& b) {
  int64_t differences = 0;
  for (size_t k = 0; k < a.texels.size(); ++k) differences += a.texels[k] != b.texels[k];
  return differences;
}

int64_t count_covered(const DepthMap& map) {
  int64_t n = 0;
  for (uint32_t texel : map.texels) n += texel != map.max_value();
  return n;
}

struct NamedWarp {
  const char* name;
  Warp warp;
};
const NamedWarp kWarps[] = {{"linear", Warp{}},
                            {"log f/n=10", log_warp(10)},
                            {"log f/n=1e3", log_warp(1e3)},
                            {"log f/n=1e5", log_warp(1e5)}};

// Exact mode equals rasterize_reference(snapped = true) texel for texel, depth included.
TEST(RasterReference, ExactModeEqualsSnappedReferenceOnSoups) {
  RasterConfig config;
  config.exp.mode = ExpMode::exact;
  for (const NamedWarp& named : kWarps) {
    for (int width : {96, 75}) {  // 75 x 61: no power of two, tiles cut at the border
      const MapTarget target{width, width == 96 ? 80 : 61, named.warp};
      for (double size : {0.02, 0.15, 0.6}) {
        const auto soup = random_soup(named.warp, 120, size, 7u + uint32_t(width));
        ShadowMapRasterizer raster(config, target);
        raster.draw(soup);
        const DepthMap reference = rasterize_reference(config, target, soup, true);
        EXPECT_EQ(count_differences(raster.depth(), reference), 0)
            << named.name << " " << width << " size " << size;
        EXPECT_GT(count_covered(reference), size < 0.1 ? 10 : target.width * target.height / 5);
        // Per triangle, so that coverage hidden by the depth test is compared too.
        for (size_t n = 0; n < 30; ++n) {
          raster.clear();
          raster.draw(std::span(&soup[n], 1));
          const DepthMap alone = rasterize_reference(config, target, std::span(&soup[n], 1), true);
          ASSERT_EQ(count_differences(raster.depth(), alone), 0) << named.name << " triangle " << n;
        }
      }
    }
  }
}

// Against the unsnapped double reference, coverage differs only for texel centres within
// 2 fixed-point units (0.5 per snapped vertex coordinate, 0.5 for the row quantisation, rounded
// up) of the true triangle's boundary, measured in (S, P) units.
TEST(RasterReference, SnappingErrorStaysAtEdges) {
  RasterConfig config;
  config.exp.mode = ExpMode::exact;
  for (const NamedWarp& named : kWarps) {
    const MapTarget target{64, 64, named.warp};
    ShadowMapRasterizer raster(config, target);
    const double s_scale = raster.s_scale(), p_scale = raster.p_scale();
    const auto soup = random_soup(named.warp, 60, 0.2, 99u, 0.2, 0.8);  // depth never hides
    std::vector<double> rows_p(64);
    for (int j = 0; j < 64; ++j) {
      const double t = (j + 0.5) / 64;
      rows_p[size_t(j)] = named.warp.logarithmic ? exact_inverse_warp(named.warp, t) : t;
    }
    int64_t mismatches = 0, far_mismatches = 0;
    for (const ClipTriangle& tri : soup) {
      if (tri.v[0].w != 1.0 || tri.v[1].w != 1.0 || tri.v[2].w != 1.0) continue;
      raster.clear();
      raster.draw(std::span(&tri, 1));
      const auto model = covered(raster.depth());
      const auto truth = covered(rasterize_reference(config, target, std::span(&tri, 1), false));
      for (int j = 0; j < 64; ++j) {
        for (int i = 0; i < 64; ++i) {
          if (model[size_t(j) * 64 + size_t(i)] == truth[size_t(j) * 64 + size_t(i)]) continue;
          ++mismatches;
          // Distance in (S, P) units from the centre to the nearest edge segment.
          const double u = (i + 0.5) / 64 * s_scale, v = rows_p[size_t(j)] * p_scale;
          double nearest = 1e300;
          for (int e = 0; e < 3; ++e) {
            const ClipVertex& a = tri.v[e];
            const ClipVertex& b = tri.v[(e + 1) % 3];
            const double au = a.sh * s_scale, av = a.ph * p_scale;
            const double du = b.sh * s_scale - au, dv = b.ph * p_scale - av;
            const double h =
                std::clamp(((u - au) * du + (v - av) * dv) / (du * du + dv * dv), 0.0, 1.0);
            nearest = std::min(nearest, std::hypot(u - au - h * du, v - av - h * dv));
          }
          far_mismatches += nearest > 2.0;
        }
      }
    }
    EXPECT_EQ(far_mismatches, 0) << named.name << " (" << mismatches << " mismatches near edges)";
  }
}

// Table modes: a texel's coverage can differ from exact mode only if the row centre's move from
// P_j(exact) to P_j(table) crosses an edge of the (snapped) triangle, i.e. the centre lies within
// |P_j(table) - P_j(exact)| <= (exp_unit_p_error_bound + 2^-pb) p_scale of an edge along its
// column. Triangles are built on the fixed-point grid so the snapped edges are known exactly.
TEST(RasterReference, TableCoverageDiffersOnlyNearEdges) {
  const Warp warp = log_warp(1e3);
  const MapTarget target{128, 128, warp};
  for (const ExpUnitConfig exp :
       {ExpUnitConfig{ExpMode::table, 16, 16}, ExpUnitConfig{ExpMode::table_lerp, 8, 20}}) {
    RasterConfig exact_config, table_config;
    exact_config.exp.mode = ExpMode::exact;
    table_config.exp = exp;
    ShadowMapRasterizer exact(exact_config, target), table(table_config, target);
    ASSERT_EQ(exact.p_scale(), table.p_scale());
    const auto& rows_exact = exact.row_positions();
    const auto& rows_table = table.row_positions();
    int64_t max_row_error = 0;
    for (size_t j = 0; j < rows_exact.size(); ++j) {
      max_row_error = std::max<int64_t>(max_row_error, std::llabs(rows_table[j] - rows_exact[j]));
    }
    const double bound =
        (exp_unit_p_error_bound(exp, warp) + 1.0 / exact.p_scale()) * exact.p_scale();
    EXPECT_LE(double(max_row_error), bound);
    EXPECT_GT(max_row_error, 0);  // the table really is coarser than exact

    std::mt19937 rng(5);
    std::uniform_int_distribution<int64_t> S_dist(-int64_t(exact.s_scale() / 8),
                                                  int64_t(exact.s_scale() * 9 / 8));
    std::uniform_int_distribution<int64_t> P_dist(0, int64_t(exact.p_scale()));
    int64_t mismatches = 0, unexplained = 0;
    for (int n = 0; n < 80; ++n) {
      int64_t S[3], P[3];
      ClipTriangle tri;
      for (int k = 0; k < 3; ++k) {
        S[k] = S_dist(rng);
        P[k] = P_dist(rng);
        tri.v[k] = {double(S[k]) / exact.s_scale(), double(P[k]) / exact.p_scale(), 0.5, 1.0};
      }
      exact.clear();
      table.clear();
      exact.draw(std::span(&tri, 1));
      table.draw(std::span(&tri, 1));
      const auto a = covered(exact.depth()), b = covered(table.depth());
      const int64_t one = int64_t(exact.s_scale()) / target.width;
      for (int j = 0; j < target.height; ++j) {
        for (int i = 0; i < target.width; ++i) {
          if (a[size_t(j) * 128 + size_t(i)] == b[size_t(j) * 128 + size_t(i)]) continue;
          ++mismatches;
          const int64_t Si = one * i + one / 2;
          const int64_t moved = std::llabs(rows_table[size_t(j)] - rows_exact[size_t(j)]);
          bool explained = false;
          for (int e = 0; e < 3; ++e) {
            const int64_t S0 = S[e], P0 = P[e], S1 = S[(e + 1) % 3], P1 = P[(e + 1) % 3];
            if (S0 == S1 || Si < std::min(S0, S1) || Si > std::max(S0, S1)) continue;
            // P of the edge at column S_i, then the vertical distance to the exact row centre.
            const double P_edge = double(P0) + double(P1 - P0) * double(Si - S0) / double(S1 - S0);
            explained |= std::fabs(P_edge - double(rows_exact[size_t(j)])) <= double(moved) + 1.0;
          }
          unexplained += !explained;
        }
      }
    }
    EXPECT_EQ(unexplained, 0) << "of " << mismatches << " mismatches";
  }
}

// Top-left rule (raster.h): a 2 x 2 block of squares with every corner on a texel centre, each
// square split by the diagonal through the shared centre vertex (8 triangles meet there).
// The texels of the half-open block [i0, i1) x [j0, j1) are covered once; the shared horizontal
// row j_m belongs to the upper squares (larger p: the top edge is owned), the shared column
// i_m to the right squares (larger s: the left edge is owned); the centre texel to exactly one
// triangle, in the upper-right square.
TEST(RasterTopLeft, SharedEdgesAndVertexOnTexelCentres) {
  for (const NamedWarp& named : kWarps) {
    RasterConfig config;
    const MapTarget target{40, 40, named.warp};
    ShadowMapRasterizer raster(config, target);
    raster.set_coverage_counting(true);
    const auto& rows = raster.row_positions();
    const int64_t one = int64_t(raster.s_scale()) / 40;
    auto centre = [&](int i, int j) {
      return ClipVertex{double(one * i + one / 2) / raster.s_scale(),
                        double(rows[size_t(j)]) / raster.p_scale(), 0.5, 1.0};
    };
    const int i0 = 5, im = 17, i1 = 31, j0 = 4, jm = 21, j1 = 33;
    const int cols[3] = {i0, im, i1}, row_index[3] = {j0, jm, j1};
    std::vector<ClipTriangle> upper_right, others, all;
    for (int qy = 0; qy < 2; ++qy) {
      for (int qx = 0; qx < 2; ++qx) {
        // Square corners, with the block centre (im, jm) as the fan point.
        const ClipVertex c = centre(im, jm);
        const int xa = cols[qx], xb = cols[qx + 1], ya = row_index[qy], yb = row_index[qy + 1];
        const ClipVertex far = centre(qx == 0 ? xa : xb, qy == 0 ? ya : yb);
        const ClipVertex side_a = centre(qx == 0 ? xa : xb, qy == 0 ? yb : ya);
        const ClipVertex side_b = centre(qx == 0 ? xb : xa, qy == 0 ? ya : yb);
        const ClipTriangle t1{{c, side_a, far}}, t2{{c, far, side_b}};
        (qx == 1 && qy == 1 ? upper_right : others).push_back(t1);
        (qx == 1 && qy == 1 ? upper_right : others).push_back(t2);
      }
    }
    all = others;
    all.insert(all.end(), upper_right.begin(), upper_right.end());
    raster.clear();
    raster.draw(all);
    int64_t wrong = 0;
    for (int j = 0; j < 40; ++j) {
      for (int i = 0; i < 40; ++i) {
        const bool in = i >= i0 && i < i1 && j >= j0 && j < j1;
        wrong += raster.coverage_counts()[size_t(j) * 40 + size_t(i)] != (in ? 1u : 0u);
      }
    }
    EXPECT_EQ(wrong, 0) << named.name;
    // Shared row and column ownership: draw the lower-left square only.
    raster.clear();
    raster.draw(std::span(others.data(), 2));  // qx = 0, qy = 0
    const auto& counts = raster.coverage_counts();
    EXPECT_EQ(counts[size_t(jm) * 40 + 10], 0u) << named.name << ": row j_m is not the lower's";
    EXPECT_EQ(counts[size_t(jm - 1) * 40 + 10], 1u) << named.name;
    EXPECT_EQ(counts[size_t(10) * 40 + im], 0u) << named.name << ": column i_m is not the left's";
    EXPECT_EQ(counts[size_t(10) * 40 + im - 1], 1u) << named.name;
    EXPECT_EQ(counts[size_t(j0) * 40 + i0], 1u) << named.name << ": the block's own corner";
    // The centre texel: exactly one of the 8 triangles, and it is in the upper-right square.
    int owners = 0, owner_upper_right = 0;
    for (size_t n = 0; n < all.size(); ++n) {
      raster.clear();
      raster.draw(std::span(&all[n], 1));
      const bool covers = raster.coverage_counts()[size_t(jm) * 40 + im] == 1u;
      owners += covers;
      owner_upper_right += covers && n >= others.size();
    }
    EXPECT_EQ(owners, 1) << named.name;
    EXPECT_EQ(owner_upper_right, 1) << named.name;
  }
}

// Rotating or reversing a triangle's vertices (clipped ones included) changes nothing.
TEST(RasterOrder, RotationAndReversalGiveIdenticalOutput) {
  for (const NamedWarp& named : kWarps) {
    RasterConfig config;
    const MapTarget target{96, 96, named.warp};
    auto soup = random_soup(named.warp, 200, 0.5, 3u);
    soup.push_back({{{0.5, 0.5, 0.5, 1}, {3.0, -0.5, 0.2, 1}, {0.1, 0.9, 0.8, -0.5}}});  // clipped
    ShadowMapRasterizer raster(config, target);
    raster.set_coverage_counting(true);
    raster.draw(soup);
    const DepthMap first = raster.depth();
    const std::vector<uint32_t> first_counts = raster.coverage_counts();
    EXPECT_GT(count_covered(first), 0);
    const std::array<std::array<int, 3>, 5> orders = {
        {{1, 2, 0}, {2, 0, 1}, {0, 2, 1}, {2, 1, 0}, {1, 0, 2}}};
    for (const auto& order : orders) {
      std::vector<ClipTriangle> permuted = soup;
      for (size_t n = 0; n < soup.size(); ++n) {
        for (int k = 0; k < 3; ++k) permuted[n].v[k] = soup[n].v[order[size_t(k)]];
      }
      raster.clear();
      raster.draw(permuted);
      EXPECT_EQ(count_differences(raster.depth(), first), 0) << named.name;
      EXPECT_TRUE(raster.coverage_counts() == first_counts) << named.name;
    }
  }
}

// True coverage of a homogeneous triangle (before any near plane): the centre (s, p) is covered
// iff (s, p, 1) = sum mu_k (sh_k, ph_k, w_k) with all mu_k >= 0 (then X = (s,p,1) / sum mu has
// w = 1 / sum mu > 0). Returns that w, or -1 when outside.
double true_coverage_w(const ClipTriangle& tri, double s, double p) {
  const double m[3][3] = {{tri.v[0].sh, tri.v[1].sh, tri.v[2].sh},
                          {tri.v[0].ph, tri.v[1].ph, tri.v[2].ph},
                          {tri.v[0].w, tri.v[1].w, tri.v[2].w}};
  const double det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
                     m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
                     m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
  const double b[3] = {s, p, 1.0};
  double mu[3];
  for (int c = 0; c < 3; ++c) {  // Cramer's rule
    double n[3][3];
    for (int r = 0; r < 3; ++r) {
      for (int k = 0; k < 3; ++k) n[r][k] = k == c ? b[r] : m[r][k];
    }
    mu[c] = (n[0][0] * (n[1][1] * n[2][2] - n[1][2] * n[2][1]) -
             n[0][1] * (n[1][0] * n[2][2] - n[1][2] * n[2][0]) +
             n[0][2] * (n[1][0] * n[2][1] - n[1][1] * n[2][0])) /
            det;
  }
  if (mu[0] < 0 || mu[1] < 0 || mu[2] < 0) return -1;
  return 1.0 / (mu[0] + mu[1] + mu[2]);
}

// Every covered texel lies in the true coverage up to one texel (its 3 x 3 neighbourhood of
// centres touches it), and every texel whose whole neighbourhood is well inside it (w > 1e-3,
// far from the near plane) is covered. Returns the number of covered texels.
int64_t expect_true_coverage(const ClipTriangle& tri, const Warp& warp, const std::string& label) {
  RasterConfig config;
  const MapTarget target{64, 64, warp};
  ShadowMapRasterizer raster(config, target);
  raster.set_coverage_counting(true);  // depth may clamp to max_value and look uncovered
  raster.draw(std::span(&tri, 1));
  std::vector<bool> model(raster.coverage_counts().size());
  for (size_t k = 0; k < model.size(); ++k) model[k] = raster.coverage_counts()[k] > 0;
  const std::vector<double> rows = raster.row_p();
  int64_t garbage = 0, missing = 0, count = 0;
  for (int j = 0; j < 64; ++j) {
    for (int i = 0; i < 64; ++i) {
      bool any = false, all = true;
      for (int dj = -1; dj <= 1; ++dj) {
        for (int di = -1; di <= 1; ++di) {
          const int jj = std::clamp(j + dj, 0, 63);
          const double w = true_coverage_w(tri, (i + di + 0.5) / 64, rows[size_t(jj)]);
          any |= w > 0;
          all &= w > 1e-3;
        }
      }
      const bool is_covered = model[size_t(j) * 64 + size_t(i)];
      count += is_covered;
      garbage += is_covered && !any;
      missing += !is_covered && all;
    }
  }
  EXPECT_EQ(garbage, 0) << label;
  EXPECT_EQ(missing, 0) << label;
  return count;
}

TEST(RasterClipping, CrossingTheLightPlaneAndHugeCoordinates) {
  for (const NamedWarp& named : {kWarps[0], kWarps[2]}) {
    // One vertex behind the light (w < 0): the projected region is unbounded and wraps.
    EXPECT_GT(
        expect_true_coverage({{{0.5, 0.5, 0.5, 1}, {0.7, 0.2, -0.5, -1}, {0.2, 0.8, 0.5, 0.5}}},
                             named.warp, std::string(named.name) + " one behind"),
        0);
    EXPECT_GT(
        expect_true_coverage({{{0.3, 0.4, 0.5, 1}, {0.6, -0.2, -0.5, -0.3}, {-0.4, 0.3, 0.5, -2}}},
                             named.warp, std::string(named.name) + " two behind"),
        0);
    // Huge coordinates: cut by the guard band, no overflow of the fixed-point edge functions.
    EXPECT_GT(expect_true_coverage({{{1e7, 0.5, 0.5, 1}, {-1e7, 0.3, 0.5, 1}, {0.5, 1e7, 0.5, 1}}},
                                   named.warp, std::string(named.name) + " huge"),
              0);
    EXPECT_GT(expect_true_coverage({{{1e7, -1e7, 0.5, 1}, {-3e7, 2e7, 0.5, 1}, {0.4, 0.6, 0.5, 1}}},
                                   named.warp, std::string(named.name) + " huge sliver"),
              0);
  }
}

TEST(RasterClipping, EntirelyBehindAndNonFiniteDrawNothing) {
  RasterConfig config;
  ShadowMapRasterizer raster(config, MapTarget{32, 32, log_warp(1e3)});
  const ClipTriangle behind{{{0.5, 0.5, 0.5, -1}, {0.7, 0.2, 0.5, -1}, {0.2, 0.8, 0.5, -0.1}}};
  const ClipTriangle nan{{{0.5, 0.5, 0.5, 1}, {std::nan(""), 0.2, 0.5, 1}, {0.2, 0.8, 0.5, 1}}};
  const ClipTriangle outside{{{3.5, 0.5, 0.5, 1}, {3.7, 0.2, 0.5, 1}, {3.2, 0.8, 0.5, 1}}};
  const ClipTriangle list[] = {behind, nan, outside};
  raster.draw(list);
  EXPECT_EQ(count_covered(raster.depth()), 0);
  const CounterGroup c = raster.counters();
  EXPECT_EQ(c.find("clipper.triangles_in")->value, 3u);
  EXPECT_EQ(c.find("clipper.culled_behind_near")->value, 1u);
  EXPECT_EQ(c.find("clipper.rejected_non_finite")->value, 1u);
  EXPECT_EQ(c.find("clipper.culled_outside_guard_band")->value, 1u);
  EXPECT_EQ(c.find("clipper.triangles_out")->value, 0u);
}

// Depth clamp: casters in front of the near plane of the light frustum (z < 0) clamp to 0, those
// beyond z = 1 to max_value().
TEST(RasterDepth, ClampsAndQuantizes) {
  RasterConfig config;
  config.depth_bits = 24;
  ShadowMapRasterizer raster(config, MapTarget{16, 16, Warp{}});
  const ClipTriangle in_front{{{-0.5, -0.5, -0.3, 1}, {2, -0.5, -0.3, 1}, {-0.5, 2, -0.3, 1}}};
  raster.draw(std::span(&in_front, 1));
  EXPECT_EQ(raster.depth().at(3, 3), 0u);
  EXPECT_EQ(raster.depth().quantize(0.5), uint32_t(std::floor(0.5 * 16777215.0 + 0.5)));
  EXPECT_EQ(raster.depth().quantize(7.0), 16777215u);
  EXPECT_EQ(raster.depth().quantize(std::nan("")), 16777215u);
}

TEST(RasterSetup, ZeroAreaTrianglesAreDroppedAndCounted) {
  RasterConfig config;
  ShadowMapRasterizer raster(config, MapTarget{32, 32, Warp{}});
  const double tiny = 0.1 / (32 * 256);  // far below one fixed-point unit
  const ClipTriangle collinear{{{0.1, 0.1, 0.5, 1}, {0.5, 0.5, 0.5, 1}, {0.9, 0.9, 0.5, 1}}};
  const ClipTriangle snaps_flat{
      {{0.5, 0.5, 0.5, 1}, {0.5 + tiny, 0.5, 0.5, 1}, {0.5, 0.5 + tiny, 0.5, 1}}};
  const ClipTriangle list[] = {collinear, snaps_flat};
  raster.draw(list);
  EXPECT_EQ(count_covered(raster.depth()), 0);
  EXPECT_EQ(raster.counters().value("setup.zero_area_dropped"), 2u);
  EXPECT_EQ(raster.counters().value("setup.triangles_set_up"), 0u);
}

TEST(RasterThreads, OneAndTwoThreadsAreBitIdentical) {
  const MapTarget target{512, 384, log_warp(1e3)};
  const auto soup = random_soup(target.warp, 3000, 0.03, 11u);
  auto run = [&](int threads) {
    RasterConfig config;
    config.threads = threads;
    ShadowMapRasterizer raster(config, target);
    raster.draw(soup);
    raster.draw(std::span(soup.data(), 500));  // a second batch on top
    return std::make_pair(raster.depth(), raster.counters());
  };
  const auto [depth1, counters1] = run(1);
  const auto [depth2, counters2] = run(2);
  EXPECT_EQ(count_differences(depth1, depth2), 0);
  EXPECT_GT(count_covered(depth1), 512 * 384 / 4);
  for (const char* path :
       {"traversal.bins_full", "traversal.bins_partial", "traversal.blocks_empty",
        "traversal.sub_blocks_full", "traversal.direct_block", "traversal.texels_tested",
        "traversal.texels_covered", "depth.passed", "binner.tile_entries"}) {
    EXPECT_EQ(counters1.find(path)->value, counters2.find(path)->value) << path;
  }
  EXPECT_GT(counters1.find("traversal.sub_blocks_full")->value, 0u);
  EXPECT_GT(counters1.find("traversal.sub_blocks_empty")->value, 0u);
}

// The traversal kernel exists in a portable copy and, on x86-64 with GCC, an AVX2 copy whose
// rows are hand-written intrinsics (stepped edge and depth lanes, clamp skipped when the plane
// stays in range). Both must give the same map and counters bit for bit, with and without the
// slope-scaled bias (which keeps the clamp), counters on and off, on maps whose last bin is
// narrower than a chunk (the generic row) and with depths outside [0, 1] (the clamp).
// Small triangles with vertices on texel centres of a linear map: their edges run exactly through
// other texel centres (e = 0), where only the top-left rule decides, in the 4x4 sub-block kernel.
std::vector<ClipTriangle> texel_centre_triangles(int width, int height, int count, uint32_t seed,
                                                 int max_step = 3) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> col(0, width - 1), row(0, height - 1),
      step(-max_step, max_step);
  std::vector<ClipTriangle> out;
  for (int n = 0; n < count; ++n) {
    const int i = col(rng), j = row(rng);
    ClipTriangle tri;
    for (int v = 0; v < 3; ++v) {
      const int di = v == 0 ? 0 : step(rng), dj = v == 0 ? 0 : step(rng);
      // Each triangle nearer than the last: a texel one triangle misses keeps an older depth.
      const double z = 0.95 - 0.9 * n / count + 0.01 * v;
      tri.v[v] = {(i + di + 0.5) / width, (j + dj + 0.5) / height, z, 1.0};
    }
    out.push_back(tri);
  }
  return out;
}

// 32-bit depth with the given kernel copy and counters, optionally with a slope-scaled and a
// constant bias (which keep the depth clamp in the AVX2 rows).
RasterConfig kernel_config(RasterConfig::Kernel kernel, bool counted, bool biased) {
  RasterConfig config;
  config.kernel = kernel;
  config.count_events = counted;
  // A counted draw here walks the hierarchy: it is the reference the functional traversal is
  // compared with (CornerTestEventsEqualTheHierarchysWalk checks the corner-test counters).
  config.counter_source = RasterConfig::CounterSource::walk;
  config.depth_bits = 32;
  if (biased) {
    config.slope_bias = 0.6;
    config.constant_bias = 2;
  }
  return config;
}

// The copies a machine may run: the widest (automatic: AVX-512 where it runs), AVX2 and the
// portable one; kernel_instruction_set names the one each request runs here.
TEST(RasterKernels, InstructionSetsAreTheWidestAllowed) {
  using Kernel = RasterConfig::Kernel;
  EXPECT_STREQ(kernel_instruction_set(Kernel::baseline), "baseline");
  const std::string avx2 = kernel_instruction_set(Kernel::avx2);
  const std::string widest = kernel_instruction_set(Kernel::automatic);
  EXPECT_TRUE(avx2 == "avx2" || avx2 == "baseline") << avx2;
  // automatic is avx2's choice or wider.
  EXPECT_TRUE(widest == avx2 || (avx2 == "avx2" && widest == "avx512")) << widest << " " << avx2;
}

TEST(RasterKernels, BaselineAvx2AndWidestAreBitIdentical) {
  std::vector<ClipTriangle> on_centres = texel_centre_triangles(300, 200, 4000, 29u);
  for (const MapTarget& target : {MapTarget{300, 200, Warp{}}, MapTarget{70, 133, log_warp(1e3)},
                                  MapTarget{256, 256, log_warp(30.0)}}) {
    auto soup = random_soup(target.warp, 1500, 0.08, 23u);
    if (!target.warp.logarithmic) soup.insert(soup.end(), on_centres.begin(), on_centres.end());
    for (const bool biased : {false, true}) {
      for (const bool counted : {true, false}) {
        auto run = [&](RasterConfig::Kernel kernel) {
          ShadowMapRasterizer raster(kernel_config(kernel, counted, biased), target);
          raster.draw(soup);
          return std::make_pair(raster.depth(), raster.counters());
        };
        const auto [base_depth, base_counters] = run(RasterConfig::Kernel::baseline);
        EXPECT_GT(count_covered(base_depth), target.width * target.height / 4);
        for (const RasterConfig::Kernel kernel :
             {RasterConfig::Kernel::avx2, RasterConfig::Kernel::automatic}) {
          const auto [depth, counters] = run(kernel);
          const char* name = kernel_instruction_set(kernel);
          EXPECT_EQ(count_differences(base_depth, depth), 0)
              << name << " " << target.width << "x" << target.height << " biased " << biased;
          for (const char* path : {"traversal.texels_tested", "traversal.texels_covered",
                                   "depth.passed", "traversal.sub_blocks_partial"}) {
            EXPECT_EQ(base_counters.find(path)->value, counters.find(path)->value)
                << name << " " << path;
          }
        }
      }
    }
  }
}

// With the counters off the traversal skips the classified hierarchy and walks each row's exact
// span of covered columns (traversal_kernel.inc, row_spans). The map must be the hierarchy's bit
// for bit: both kernels, with and without bias, linear and log maps (one narrower than a chunk),
// edges through texel centres, depths outside [0, 1] and triangles much larger than a bin.
// Long slivers a fraction of a texel to two texels wide, at every angle (nearly horizontal ones
// have small A: their rounded bounds cross between texel centres), each nearer than the last.
std::vector<ClipTriangle> slivers(int count, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<ClipTriangle> out;
  for (int n = 0; n < count; ++n) {
    // Half of them within 2e-5 radians of a row or column: edges with |A| or |B| of a few units.
    const double angle = n % 2 ? 2.0 * std::numbers::pi * unit(rng)
                               : (n / 2 % 4) * std::numbers::pi / 2 + 2e-5 * (unit(rng) - 0.5);
    const double length = 0.05 + 0.5 * unit(rng);
    const double width = (0.1 + 2.0 * unit(rng)) / 300.0;  // in map units of a 300-texel map
    const double s0 = unit(rng), p0 = unit(rng), ds = std::cos(angle), dp = std::sin(angle);
    const double z = 0.95 - 0.9 * n / count;
    ClipTriangle tri;
    tri.v[0] = {s0, p0, z, 1.0};
    tri.v[1] = {s0 + length * ds, p0 + length * dp, z, 1.0};
    tri.v[2] = {s0 + length * ds - width * dp, p0 + length * dp + width * ds, z + 0.01, 1.0};
    out.push_back(tri);
  }
  return out;
}

TEST(RasterFunctional, RowSpansGiveTheHierarchysMap) {
  // Vertices on texel centres up to 40 texels apart: many edges run exactly through texel
  // centres (x = -e / A an integer), where a rounded span bound is one column off.
  std::vector<ClipTriangle> on_centres = texel_centre_triangles(300, 200, 6000, 31u, 40);
  const std::vector<ClipTriangle> thin = slivers(3000, 43u);
  for (const MapTarget& target : {MapTarget{300, 200, Warp{}}, MapTarget{70, 133, log_warp(1e3)},
                                  MapTarget{6, 90, Warp{}}, MapTarget{512, 512, log_warp(1e4)}}) {
    auto soup = random_soup(target.warp, 1500, 0.08, 37u);
    const auto large = random_soup(target.warp, 40, 0.7, 41u);
    soup.insert(soup.end(), large.begin(), large.end());
    if (target.width == 300) soup.insert(soup.end(), on_centres.begin(), on_centres.end());
    soup.insert(soup.end(), thin.begin(), thin.end());
    for (const bool biased : {false, true}) {
      for (const RasterConfig::Kernel kernel :
           {RasterConfig::Kernel::baseline, RasterConfig::Kernel::avx2,
            RasterConfig::Kernel::automatic}) {
        auto run = [&](bool counted) {
          ShadowMapRasterizer raster(kernel_config(kernel, counted, biased), target);
          raster.draw(soup);
          return raster.depth();
        };
        const DepthMap hierarchy = run(true);
        EXPECT_EQ(count_differences(hierarchy, run(false)), 0)
            << target.width << "x" << target.height << " biased " << biased;
        EXPECT_GT(count_covered(hierarchy), target.width * target.height / 4);
      }
    }
  }
}

// With the counters off the bins are the functional traversal's (binner.h, functional_bin_size:
// bands of whole rows, whatever the model's tile), which only the map can observe: it must be the
// counted draw's bit for bit, for small model tiles (8: the functional bins are hundreds of times
// larger), one and two threads (with 2 MiB of L2: 2048 x 128 and 2048 x 64 bins for the big map,
// 256 x 16 for two threads on the wide one), and the binner's counts must stay the model's. The
// small triangles at the far end of the log maps have edges with |A| near the 32-bit stepping
// budget of 8-texel tiles (|A| 8 <= 2^30) in rectangles up to 16 texels wide, which the functional
// walk may step in 32-bit lanes only over the model's tile width (traversal.cpp, "32-bit
// stepping").
std::vector<ClipTriangle> far_end_triangles(const Warp& warp, int width, int height, int count,
                                            uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<ClipTriangle> out;
  for (int n = 0; n < count; ++n) {
    const double s0 = unit(rng), t0 = 0.85 + 0.15 * unit(rng);
    const double z = 0.95 - 0.9 * n / count;
    ClipTriangle tri;
    for (int v = 0; v < 3; ++v) {
      const double s = s0 + (v == 0 ? 0.0 : 16.0 * unit(rng) / width);
      const double t = t0 + (v == 0 ? 0.0 : (2.0 + 6.0 * unit(rng)) * (v == 1 ? 1 : -1) / height);
      tri.v[v] = {s, exact_inverse_warp(warp, std::clamp(t, 0.0, 1.0)), z + 0.01 * v, 1.0};
    }
    out.push_back(tri);
  }
  return out;
}

TEST(RasterFunctional, LargerBinsGiveTheModelsMapAndCounts) {
  for (const MapTarget& target : {MapTarget{300, 200, Warp{}}, MapTarget{256, 256, log_warp(1e4)},
                                  MapTarget{70, 133, log_warp(1e3)}, MapTarget{1500, 90, Warp{}},
                                  MapTarget{2048, 2048, log_warp(1e4)}}) {
    const bool big = target.width == 2048;
    auto soup = random_soup(target.warp, big ? 20000 : 1500, big ? 0.005 : 0.04, 47u);
    const auto large = random_soup(target.warp, 30, 0.6, 53u);
    soup.insert(soup.end(), large.begin(), large.end());
    if (big) {
      // Long slivers in a map with many P units per texel (pb 27): the corners of their texel
      // boxes make small rectangles far from the triangle, where the edge values pass 2^31 and
      // must saturate before they narrow to 32-bit lanes.
      const auto thin = slivers(3000, 61u);
      soup.insert(soup.end(), thin.begin(), thin.end());
    }
    if (target.warp.logarithmic) {
      const auto far = far_end_triangles(target.warp, target.width, target.height, 3000, 59u);
      soup.insert(soup.end(), far.begin(), far.end());
    }
    for (const int tile : big ? std::vector<int>{64} : std::vector<int>{8, 16, 64}) {
      for (const int threads : {1, 2}) {
        auto run = [&](bool counted) {
          RasterConfig config = kernel_config(RasterConfig::Kernel::automatic, counted, false);
          config.tile_size = tile;
          config.block_size = std::min(16, tile);
          config.threads = threads;
          ShadowMapRasterizer raster(config, target);
          raster.draw(soup);
          return std::make_pair(raster.depth(), raster.counters());
        };
        const auto [counted_depth, counted_counters] = run(true);
        const auto [depth, counters] = run(false);
        EXPECT_EQ(count_differences(counted_depth, depth), 0)
            << target.width << "x" << target.height << " tile " << tile << " threads " << threads;
        EXPECT_GT(count_covered(depth), target.width * target.height / 4);
        for (const char* path : {"binner.tile_entries", "binner.triangles_binned"}) {
          EXPECT_EQ(counted_counters.find(path)->value, counters.find(path)->value) << path;
        }
      }
    }
  }
}

// Every counter of a counter tree, by path ("traversal.texels_tested"), for a whole-tree
// comparison.
void flatten_counters(const CounterGroup& group, const std::string& prefix,
                      std::vector<std::pair<std::string, uint64_t>>& out) {
  for (const Counter& c : group.counters) out.emplace_back(prefix + c.name, c.value);
  for (const CounterGroup& child : group.children) {
    flatten_counters(child, prefix + child.name + ".", out);
  }
}

// A counted draw takes the functional traversal and the hierarchy's corner tests
// (RasterConfig::CounterSource::events, traversal_events.h) unless told to walk the hierarchy.
// Both must give the same map and every counter the same, whatever the tile hierarchy (levels
// that equal their parent are skipped; direct paths below a block), the kernel copy, the bias and
// the threads: the walk is the reference, so a counter the corner tests miscount fails here.
TEST(RasterCounters, CornerTestEventsEqualTheHierarchysWalk) {
  struct Hierarchy {
    int tile, block, sub_block;
  };
  const std::vector<Hierarchy> hierarchies = {{64, 16, 4}, {8, 8, 4},    {16, 16, 16},
                                              {32, 8, 8},  {128, 32, 4}, {16, 4, 4}};
  for (const MapTarget& target : {MapTarget{300, 200, Warp{}}, MapTarget{70, 133, log_warp(1e3)},
                                  MapTarget{6, 90, Warp{}}, MapTarget{512, 512, log_warp(1e4)}}) {
    auto soup = random_soup(target.warp, 1500, 0.08, 67u);
    const auto large = random_soup(target.warp, 40, 0.7, 71u);
    soup.insert(soup.end(), large.begin(), large.end());
    const auto thin = slivers(1500, 73u);
    soup.insert(soup.end(), thin.begin(), thin.end());
    if (target.warp.logarithmic) {
      const auto far = far_end_triangles(target.warp, target.width, target.height, 1500, 79u);
      soup.insert(soup.end(), far.begin(), far.end());
    }
    for (const Hierarchy& h : hierarchies) {
      for (const bool biased : {false, true}) {
        for (const RasterConfig::Kernel kernel :
             {RasterConfig::Kernel::baseline, RasterConfig::Kernel::automatic}) {
          auto run = [&](RasterConfig::CounterSource source, int threads) {
            RasterConfig config = kernel_config(kernel, true, biased);
            config.counter_source = source;
            config.tile_size = h.tile;
            config.block_size = h.block;
            config.sub_block_size = h.sub_block;
            config.threads = threads;
            ShadowMapRasterizer raster(config, target);
            raster.draw(soup);
            std::vector<std::pair<std::string, uint64_t>> counters;
            flatten_counters(raster.counters(), "", counters);
            return std::make_pair(raster.depth(), counters);
          };
          const auto [walk_depth, walk_counters] = run(RasterConfig::CounterSource::walk, 1);
          const std::string where = std::to_string(target.width) + "x" +
                                    std::to_string(target.height) + " tile " +
                                    std::to_string(h.tile) + "/" + std::to_string(h.block) + "/" +
                                    std::to_string(h.sub_block) + " biased " +
                                    std::to_string(biased) + " " + kernel_instruction_set(kernel);
          for (const int threads : {1, 2}) {
            const auto [depth, counters] = run(RasterConfig::CounterSource::events, threads);
            EXPECT_EQ(count_differences(walk_depth, depth), 0) << where;
            ASSERT_EQ(counters.size(), walk_counters.size()) << where;
            for (size_t k = 0; k < counters.size(); ++k) {
              EXPECT_EQ(counters[k], walk_counters[k]) << where << " threads " << threads;
            }
          }
          // Not vacuous: the soup reaches every class and the texel tests of partial leaves.
          const auto value = [&](const std::string& path) {
            for (const auto& [name, v] : walk_counters) {
              if (name == path) return v;
            }
            return uint64_t{0};
          };
          EXPECT_GT(value("traversal.texels_tested"), 0u) << where;
          EXPECT_GT(value("traversal.texels_covered"), 0u) << where;
          EXPECT_GT(value("depth.passed"), 0u) << where;
        }
      }
    }
  }
}

// Setup normally writes a chunk's triangles in place (kSetupChunk slots per chunk of input); a
// chunk whose clipped fans make more triangles than that is set up again into per-chunk lists.
// Both must rasterize the same: one draw of large triangles that the guard band cuts into fans
// (several outputs each, overflowing the slots) against the same triangles in small draws.
TEST(RasterSetup, OverflowingClippedFansGiveTheSameMap) {
  const MapTarget target{256, 256, Warp{}};
  std::mt19937 rng(41u);
  std::uniform_real_distribution<double> far(-4.0, 5.0), depth(0.1, 0.9);
  std::vector<ClipTriangle> fans;
  for (int n = 0; n < 6000; ++n) {
    ClipTriangle tri;
    for (ClipVertex& v : tri.v) v = {far(rng), far(rng), depth(rng), 1.0};
    fans.push_back(tri);
  }
  auto run = [&](size_t batch) {
    RasterConfig config;
    ShadowMapRasterizer raster(config, target);
    for (size_t begin = 0; begin < fans.size(); begin += batch) {
      raster.draw(std::span(fans).subspan(begin, std::min(batch, fans.size() - begin)));
    }
    return std::make_pair(raster.depth(), raster.counters());
  };
  const auto [one_depth, one_counters] = run(fans.size());
  const auto [small_depth, small_counters] = run(50);
  // The fans do overflow: more set-up triangles than inputs per chunk.
  ASSERT_GT(one_counters.find("setup.triangles_set_up")->value, fans.size() + 500);
  EXPECT_EQ(count_differences(one_depth, small_depth), 0);
  for (const char* path :
       {"clipper.triangles_out", "setup.triangles_set_up", "binner.triangles_binned",
        "binner.tile_entries", "traversal.texels_covered", "depth.passed"}) {
    EXPECT_EQ(one_counters.find(path)->value, small_counters.find(path)->value) << path;
  }
}

// The binner sorts slices of kBinSlice triangles in parallel; every tile list must still be in
// submission order. With all depths equal, LESS keeps the first triangle in submission order at
// every texel, so the writer trace shows any reordering. Reference: the same triangles drawn in
// batches smaller than one slice (each batch is binned as a single slice), one thread.
TEST(RasterThreads, ParallelBinningKeepsSubmissionOrder) {
  const MapTarget target{256, 256, Warp{}};
  std::vector<ClipTriangle> soup = random_soup(target.warp, 20000, 0.05, 5u);
  ASSERT_GT(soup.size(), 2 * kBinSlice);
  for (ClipTriangle& tri : soup) {
    for (ClipVertex& v : tri.v) v.zh = 0.5 * v.w;  // z = 0.5 everywhere: ties at every texel
  }
  auto writers = [&](int threads, size_t batch) {
    RasterConfig config;
    config.threads = threads;
    ShadowMapRasterizer raster(config, target);
    raster.set_tracing(true, 8);
    raster.clear();
    for (size_t begin = 0; begin < soup.size(); begin += batch) {
      raster.draw(std::span(soup).subspan(begin, std::min(batch, soup.size() - begin)));
    }
    return raster.trace()->writer;
  };
  const std::vector<uint32_t> serial = writers(1, kBinSlice / 4);
  EXPECT_EQ(writers(1, soup.size()), serial);
  EXPECT_EQ(writers(2, soup.size()), serial);
  // The check has teeth: many texels are covered by more than one triangle and not written by
  // the last one.
  std::set<uint32_t> distinct(serial.begin(), serial.end());
  EXPECT_GT(distinct.size(), 1000u);
}

// Counters agree with each other: covered texels = depth tests; every bin entry is classified
// at the bin level or takes a direct path.
TEST(RasterCounters, UnitsAreConsistent) {
  RasterConfig config;
  const MapTarget target{128, 128, log_warp(1e2)};
  ShadowMapRasterizer raster(config, target);
  raster.set_coverage_counting(true);
  raster.draw(random_soup(target.warp, 400, 0.1, 17u));
  const CounterGroup c = raster.counters();
  uint64_t coverage_sum = 0;
  for (uint32_t n : raster.coverage_counts()) coverage_sum += n;
  EXPECT_EQ(c.find("traversal.texels_covered")->value, coverage_sum);
  EXPECT_EQ(c.find("depth.tests")->value, coverage_sum);
  EXPECT_EQ(c.find("traversal.bins_empty")->value + c.find("traversal.bins_full")->value +
                c.find("traversal.bins_partial")->value +
                c.find("traversal.direct_sub_block")->value +
                c.find("traversal.direct_block")->value,
            c.find("binner.tile_entries")->value);
  // Each partial bin splits into at least one block; each partial block into sub-blocks.
  EXPECT_GE(c.find("traversal.blocks_empty")->value + c.find("traversal.blocks_full")->value +
                c.find("traversal.blocks_partial")->value,
            c.find("traversal.bins_partial")->value);
  EXPECT_EQ(c.find("clipper.triangles_in")->value, 400u);
  EXPECT_LE(c.find("depth.passed")->value, c.find("depth.tests")->value);
}

// |c1| just above linear_fallback_c1 rasterizes logarithmically, just below linearly; both
// agree with the reference, and the log rows are within |c1| of the linear ones (t = p to
// within |c1|/2 for this warp).
TEST(RasterWarp, LinearFallbackThreshold) {
  RasterConfig config;
  config.exp.mode = ExpMode::exact;
  config.linear_fallback_c1 = 1e-5;
  for (double c1 : {-1.01e-5, -0.99e-5}) {
    const Warp warp{true, 1.0 / std::log1p(c1), c1};  // W(1) = 1
    const MapTarget target{64, 64, warp};
    ShadowMapRasterizer raster(config, target);
    const bool log = std::fabs(c1) >= config.linear_fallback_c1;
    EXPECT_EQ(raster.rasterizes_logarithmically(), log) << c1;
    EXPECT_EQ(raster.counters().value("exp_unit.linear_fallbacks"), log ? 0u : 1u);
    const std::vector<double> rows = raster.row_p();
    for (int j = 0; j < 64; ++j) {
      const double t = (j + 0.5) / 64;
      if (log) {
        EXPECT_NEAR(rows[size_t(j)], t, std::fabs(c1) + 1.0 / raster.p_scale()) << j;
      } else {
        EXPECT_EQ(rows[size_t(j)], t) << j;
      }
    }
    const auto soup = random_soup(Warp{}, 100, 0.2, 23u);
    raster.draw(soup);
    EXPECT_EQ(count_differences(raster.depth(), rasterize_reference(config, target, soup, true)),
              0);
  }
}

TEST(RasterValidation, InvalidParametersAreNamed) {
  RasterConfig config;
  config.tile_size = 4;
  try {
    ShadowMapRasterizer raster(config, MapTarget{32, 32, Warp{}});
    FAIL() << "tile_size 4 accepted";
  } catch (const logpsm::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("tile_size"), std::string::npos);
  }
  EXPECT_THROW(ShadowMapRasterizer(RasterConfig{}, MapTarget{0, 32, Warp{}}), logpsm::InputError);
  EXPECT_THROW(ShadowMapRasterizer(RasterConfig{}, MapTarget{32, 32, Warp{true, -1.0, 0.5}}),
               logpsm::InputError);
  RasterConfig too_many_bits;
  too_many_bits.p_fraction_bits = 60;
  EXPECT_THROW(ShadowMapRasterizer(too_many_bits, MapTarget{32, 32, log_warp(1e3)}),
               logpsm::InputError);
}

// The derived p fraction bits give every pair of adjacent rows at least 2^sb units apart.
TEST(RasterSetup, DerivedRowBitsSeparateRowsBySubtexelUnits) {
  for (double fn : {10.0, 1e3, 1e5}) {
    RasterConfig config;
    config.exp.mode = ExpMode::exact;
    ShadowMapRasterizer raster(config, MapTarget{256, 512, log_warp(fn)});
    const auto& rows = raster.row_positions();
    int64_t min_gap = INT64_MAX;
    for (size_t j = 1; j < rows.size(); ++j) min_gap = std::min(min_gap, rows[j] - rows[j - 1]);
    EXPECT_GE(min_gap, int64_t{1} << config.subtexel_bits) << fn;
    EXPECT_LT(min_gap, int64_t{4} << config.subtexel_bits) << fn << ": pb is not minimal";
  }
}

}  // namespace
}  // namespace logpsm::hw
