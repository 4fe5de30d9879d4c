// Watertightness: every texel centre inside the union of a tessellated region is covered exactly
// once, every centre outside not at all (coverage counts from the rasterizer's debug hook), on
// regular grids, jittered grids with random diagonals and windings, and fans of slivers, in
// linear mode and in log mode at f/n in {10, 1e2, 1e3, 1e4}, for several tile sizes, with regions
// crossing tile edges, the map border and the guard band.
//
// Geometry is built on the rasterizer's fixed-point grid (S, P integers, converted to s, p with
// s_scale/p_scale, which snap back exactly), so "inside" is decided exactly: the union is an
// axis-aligned rectangle [S_a, S_b) x [P_a, P_b) in fixed point; with the top-left rule its left
// (min S) and top (min P) sides are owned, its right and bottom sides are not (raster.h).
#include "log_warp.h"
#include "logpsm/hw/exp_unit.h"
#include "logpsm/hw/raster.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <tuple>
#include <vector>

namespace logpsm::hw {
namespace {

// Eq. 75 for the single-map LogP with k = f/n - 1: c1 = -k/(1+k), c0 = -1/log1p(k).
using test_warps::log_warp;

constexpr int kWidth = 200;  // not a multiple of any tile size: partial tiles at the border
constexpr int kHeight = 136;

struct Region {
  int64_t S_a, S_b, P_a, P_b;
};

class Tessellator {
 public:
  Tessellator(const ShadowMapRasterizer& raster, uint32_t seed)
      : s_scale_(raster.s_scale()), p_scale_(raster.p_scale()), rng_(seed) {}

  ClipVertex vertex(int64_t S, int64_t P, double z) const {
    return ClipVertex{double(S) / s_scale_, double(P) / p_scale_, z, 1.0};
  }

  // Lattice lines S_lines x P_lines; interior points jittered by up to `jitter` of the adjacent
  // cell sizes (boundary points slide along the boundary), each cell split by a random diagonal
  // (or always the same one), each triangle with a random winding.
  std::vector<ClipTriangle> grid(const std::vector<int64_t>& S_lines,
                                 const std::vector<int64_t>& P_lines, double jitter,
                                 bool random_diagonals) {
    const size_t nx = S_lines.size() - 1, ny = P_lines.size() - 1;
    std::vector<int64_t> S((nx + 1) * (ny + 1)), P((nx + 1) * (ny + 1));
    std::vector<double> z((nx + 1) * (ny + 1));
    std::uniform_real_distribution<double> unit(-1.0, 1.0), depth(0.1, 0.9);
    for (size_t iy = 0; iy <= ny; ++iy) {
      for (size_t ix = 0; ix <= nx; ++ix) {
        const size_t k = iy * (nx + 1) + ix;
        S[k] = S_lines[ix];
        P[k] = P_lines[iy];
        if (ix > 0 && ix < nx) {
          const int64_t room =
              std::min(S_lines[ix] - S_lines[ix - 1], S_lines[ix + 1] - S_lines[ix]);
          S[k] += int64_t(std::llround(unit(rng_) * jitter * double(room)));
        }
        if (iy > 0 && iy < ny) {
          const int64_t room =
              std::min(P_lines[iy] - P_lines[iy - 1], P_lines[iy + 1] - P_lines[iy]);
          P[k] += int64_t(std::llround(unit(rng_) * jitter * double(room)));
        }
        z[k] = depth(rng_);
      }
    }
    std::vector<ClipTriangle> triangles;
    std::bernoulli_distribution coin(0.5);
    for (size_t iy = 0; iy < ny; ++iy) {
      for (size_t ix = 0; ix < nx; ++ix) {
        const size_t a = iy * (nx + 1) + ix, b = a + 1, c = a + nx + 2, d = a + nx + 1;
        const bool diagonal_ac = random_diagonals ? coin(rng_) : true;
        auto emit = [&](size_t u, size_t v, size_t w) {
          ClipTriangle t{
              {vertex(S[u], P[u], z[u]), vertex(S[v], P[v], z[v]), vertex(S[w], P[w], z[w])}};
          if (coin(rng_)) std::swap(t.v[1], t.v[2]);  // both windings
          triangles.push_back(t);
        };
        if (diagonal_ac) {
          emit(a, b, c);
          emit(a, c, d);
        } else {
          emit(a, b, d);
          emit(b, c, d);
        }
      }
    }
    return triangles;
  }

  // A fan of `per_side` x 4 slivers from `centre` to points along the boundary of the rectangle.
  std::vector<ClipTriangle> fan(int64_t centre_S, int64_t centre_P, const Region& r, int per_side) {
    std::vector<std::pair<int64_t, int64_t>> ring;
    for (int k = 0; k < per_side; ++k)
      ring.push_back({r.S_a + (r.S_b - r.S_a) * k / per_side, r.P_a});
    for (int k = 0; k < per_side; ++k)
      ring.push_back({r.S_b, r.P_a + (r.P_b - r.P_a) * k / per_side});
    for (int k = 0; k < per_side; ++k)
      ring.push_back({r.S_b - (r.S_b - r.S_a) * k / per_side, r.P_b});
    for (int k = 0; k < per_side; ++k)
      ring.push_back({r.S_a, r.P_b - (r.P_b - r.P_a) * k / per_side});
    std::vector<ClipTriangle> triangles;
    std::bernoulli_distribution coin(0.5);
    for (size_t k = 0; k < ring.size(); ++k) {
      const auto& u = ring[k];
      const auto& v = ring[(k + 1) % ring.size()];
      ClipTriangle t{{vertex(centre_S, centre_P, 0.5), vertex(u.first, u.second, 0.3),
                      vertex(v.first, v.second, 0.7)}};
      if (coin(rng_)) std::swap(t.v[1], t.v[2]);
      triangles.push_back(t);
    }
    return triangles;
  }

 private:
  double s_scale_, p_scale_;
  std::mt19937 rng_;
};

// Counts coverage and checks the half-open rectangle; returns the number of inside texels.
int64_t expect_covered_once(ShadowMapRasterizer& raster, const std::vector<ClipTriangle>& mesh,
                            const Region& region, const std::string& label) {
  raster.clear();
  raster.draw(mesh);
  const std::vector<uint32_t>& counts = raster.coverage_counts();
  const std::vector<int64_t>& rows = raster.row_positions();
  const int64_t one = int64_t(std::llround(raster.s_scale())) / kWidth;
  int64_t inside = 0, probed = 0, wrong = 0;
  std::string first_wrong;
  for (int j = 0; j < kHeight; ++j) {
    for (int i = 0; i < kWidth; ++i) {
      const int64_t S = one * i + one / 2, P = rows[size_t(j)];
      const bool in = region.S_a <= S && S < region.S_b && region.P_a <= P && P < region.P_b;
      const uint32_t count = counts[size_t(j) * kWidth + size_t(i)];
      ++probed;
      inside += in;
      if (count != (in ? 1u : 0u)) {
        if (wrong++ == 0) {
          first_wrong = "texel (" + std::to_string(i) + ", " + std::to_string(j) + ") count " +
                        std::to_string(count) + (in ? " inside" : " outside");
        }
      }
    }
  }
  EXPECT_EQ(wrong, 0) << label << ": first " << first_wrong;
  EXPECT_EQ(probed, int64_t(kWidth) * kHeight) << label;
  return inside;
}

// Lattice lines between a and b, uniform in t (so log cells hold similar numbers of rows).
std::vector<int64_t> lines(int64_t a, int64_t b, int n) {
  std::vector<int64_t> out;
  for (int k = 0; k <= n; ++k) out.push_back(a + (b - a) * k / n);
  return out;
}

using WatertightParam = std::tuple<double /*f/n, 0 = linear*/, int /*tile*/>;

class Watertight : public ::testing::TestWithParam<WatertightParam> {
 protected:
  void SetUp() override {
    const auto [far_over_near, tile] = GetParam();
    config_.tile_size = tile;
    // Hierarchies per bin size: every level present (8, 64, 128) or the block level collapsed
    // into the bin (16).
    config_.block_size = tile == 8 ? 4 : tile == 128 ? 32 : 16;
    config_.sub_block_size = tile == 8 ? 2 : tile == 128 ? 8 : 4;
    config_.exp = {ExpMode::table_lerp, 16, 20};  // deliberately coarse: watertight anyway
    target_ = {kWidth, kHeight, far_over_near > 0 ? log_warp(far_over_near) : Warp{}};
  }
  // P of the row boundary t (between rows), and the fixed point of a p in map units.
  int64_t P_between_rows(const ShadowMapRasterizer& raster, int j) const {
    const auto& rows = raster.row_positions();
    if (j <= 0) return rows[0] - 1;
    if (j >= kHeight) return rows[size_t(kHeight) - 1] + 1;
    return (rows[size_t(j) - 1] + rows[size_t(j)]) / 2 + 1;  // strictly between rows
  }
  RasterConfig config_;
  MapTarget target_;
};

TEST_P(Watertight, RegularAndJitteredGridsAndFans) {
  ShadowMapRasterizer raster(config_, target_);
  raster.set_coverage_counting(true);
  ASSERT_EQ(raster.rasterizes_logarithmically(), target_.warp.logarithmic);
  const int64_t one = int64_t(std::llround(raster.s_scale())) / kWidth;
  const auto& rows = raster.row_positions();
  Tessellator tessellator(raster, 1234u + uint32_t(config_.tile_size));

  // P lines uniform in row index (t), through row positions or between rows.
  auto P_lines_between = [&](int j0, int j1, int n) {
    std::vector<int64_t> out;
    for (int k = 0; k <= n; ++k) out.push_back(P_between_rows(raster, j0 + (j1 - j0) * k / n));
    return out;
  };
  auto P_lines_on_rows = [&](int j0, int j1, int n) {
    std::vector<int64_t> out;
    for (int k = 0; k <= n; ++k) out.push_back(rows[size_t(j0 + (j1 - j0) * k / n)]);
    return out;
  };

  {  // Regular grid with every lattice line through texel centres (top-left rule everywhere).
    const auto S = lines(one * 3 + one / 2, one * 183 + one / 2, 20);
    const auto P = P_lines_on_rows(5, 125, 15);
    const Region r{S.front(), S.back(), P.front(), P.back()};
    const int64_t inside =
        expect_covered_once(raster, tessellator.grid(S, P, 0.0, false), r, "grid through centres");
    EXPECT_EQ(inside, 180 * 120);
  }
  for (uint32_t seed = 0; seed < 3; ++seed) {  // Jittered grids with random diagonals.
    const auto S = lines(one * 7 + 37, one * 150 + 11, 13 + int(seed));
    const auto P = P_lines_between(9, 100 + int(seed), 11);
    const Region r{S.front(), S.back(), P.front(), P.back()};
    const int64_t inside = expect_covered_once(raster, tessellator.grid(S, P, 0.2, true), r,
                                               "jittered grid " + std::to_string(seed));
    EXPECT_EQ(inside, 143 * (91 + int64_t(seed)));
  }
  {  // Crossing the map border (inside the guard band): s in [-0.3, 1.2], p in [-0.2, 1.3].
    const int64_t S_a = std::llround(-0.3 * raster.s_scale()) + 5;
    const int64_t S_b = std::llround(1.2 * raster.s_scale()) + 3;
    const int64_t P_a = std::llround(-0.2 * raster.p_scale()) + 7;
    const int64_t P_b = std::llround(1.3 * raster.p_scale()) + 9;
    std::vector<int64_t> P = lines(P_a, P_b, 9);
    const Region r{S_a, S_b, P_a, P_b};
    const int64_t inside = expect_covered_once(
        raster, tessellator.grid(lines(S_a, S_b, 12), P, 0.2, true), r, "across the border");
    EXPECT_EQ(inside, int64_t(kWidth) * kHeight);
  }
  {  // Beyond the guard band (clipped; shared edges are cut identically): s, p in [-1.4, 2.3].
    const int64_t S_a = std::llround(-1.4 * raster.s_scale()) + 1;
    const int64_t S_b = std::llround(2.3 * raster.s_scale()) + 1;
    const int64_t P_a = std::llround(-1.4 * raster.p_scale()) + 1;
    const int64_t P_b = std::llround(2.3 * raster.p_scale()) + 1;
    const Region r{S_a, S_b, P_a, P_b};
    // A lattice line inside the map keeps interior shared edges through the map.
    std::vector<int64_t> S = {S_a, one * 61 + one / 2, one * 62 + one / 2 + 3, S_b};
    std::vector<int64_t> P = {P_a, rows[40], P_between_rows(raster, 90), P_b};
    const int64_t inside =
        expect_covered_once(raster, tessellator.grid(S, P, 0.0, true), r, "beyond the guard band");
    EXPECT_EQ(inside, int64_t(kWidth) * kHeight);
    EXPECT_GT(raster.counters().value("clipper.triangles_clipped"), 0u);
  }
  {  // Fan of 4 x 48 slivers around a texel centre, boundary through centres.
    const Region r{one * 20 + one / 2, one * 170 + one / 2, rows[10], rows[120]};
    const int64_t inside = expect_covered_once(
        raster, tessellator.fan(one * 95 + one / 2, rows[70], r, 48), r, "sliver fan");
    EXPECT_EQ(inside, 150 * 110);
  }
  {  // Fan around a centre off the grid, boundary between centres.
    const Region r{one * 2 + 77, one * 199 + 3, P_between_rows(raster, 1),
                   P_between_rows(raster, 133)};
    const int64_t inside = expect_covered_once(
        raster, tessellator.fan(one * 40 + 5, rows[100] + 3, r, 64), r, "off-centre sliver fan");
    EXPECT_EQ(inside, 197 * 132);
  }
}

INSTANTIATE_TEST_SUITE_P(LinearAndLog, Watertight,
                         ::testing::Combine(::testing::Values(0.0, 10.0, 1e2, 1e3, 1e4),
                                            ::testing::Values(8, 16, 64, 128)));

}  // namespace
}  // namespace logpsm::hw
