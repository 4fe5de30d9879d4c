// The binner's texel box of a log map (hwmodel/binner.h, compute_texel_box): its rows are found by
// searching the row table from the warp's guess of each end. The guess only shortens the search,
// so the rows must be those of a plain scan of the table, whatever the guess: for the real row
// tables of several warps and for arbitrary non-decreasing tables the warp does not describe.
#include "hwmodel/binner.h"
#include "hwmodel/raster.h"
#include "hwmodel/setup.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

namespace {

using namespace logpsm::hw;

Warp log_warp(double far_over_near) {  // Eq. 75 with k = f/n - 1
  const double k = far_over_near - 1.0;
  return Warp{true, -1.0 / std::log1p(k), -k / (1.0 + k)};
}

// Rows j with P_min <= rows[j] <= P_max, by a scan: [row0, row1], empty when row0 > row1.
void scan_rows(const std::vector<int64_t>& rows, int64_t P_min, int64_t P_max, int64_t& row0,
               int64_t& row1) {
  row0 = int64_t(rows.size());
  row1 = -1;
  for (size_t j = 0; j < rows.size(); ++j) {
    if (rows[j] >= P_min && rows[j] <= P_max) {
      row0 = std::min(row0, int64_t(j));
      row1 = std::max(row1, int64_t(j));
    }
  }
}

// compute_texel_box's rows for [P_min, P_max] against the scan, with a column range that always
// holds a texel centre (so that an empty box means no row).
int check_rows(const MapLayout& layout, const std::vector<int64_t>& rows, std::mt19937_64& rng,
               int trials) {
  const auto pick = [&](int64_t lo, int64_t hi) {
    return lo + int64_t(rng() % uint64_t(hi - lo + 1));
  };
  const int64_t top = rows.back();
  int nonempty = 0;
  for (int t = 0; t < trials; ++t) {
    // Ends on table entries (exactly, or one unit off: where an off-by-one search goes wrong),
    // random within and beyond the table, or below zero.
    const auto end = [&] {
      switch (rng() % 4) {
        case 0:
          return rows[size_t(pick(0, int64_t(rows.size()) - 1))] + pick(-1, 1);
        case 1:
          return pick(-top / 4 - 2, top + top / 4 + 2);
        case 2:
          return pick(0, top);
        default:
          return pick(-top - 2, 0);
      }
    };
    int64_t a = end(), b = end();
    if (a > b) std::swap(a, b);
    if (rng() % 4 == 0) b = a + pick(0, 3);  // thin boxes: often no row at all
    SetupTriangle tri;
    tri.S_min = 0;
    tri.S_max = layout.s_one * 2;
    tri.P_min = a;
    tri.P_max = b;
    int64_t row0 = 0, row1 = 0;
    scan_rows(rows, a, b, row0, row1);
    const bool found = compute_texel_box(layout, rows, tri);
    EXPECT_EQ(found, row0 <= row1) << "P [" << a << ", " << b << "]";
    if (found && row0 <= row1) {
      EXPECT_EQ(tri.row0, row0) << "P [" << a << ", " << b << "]";
      EXPECT_EQ(tri.row1, row1) << "P [" << a << ", " << b << "]";
      ++nonempty;
    }
    if (testing::Test::HasFailure()) return nonempty;
  }
  return nonempty;
}

TEST(BinnerTexelBox, LogRowsMatchAScanOfTheRowTable) {
  std::mt19937_64 rng(5u);
  for (const double far_over_near : {1.5, 1e3, 1e5}) {
    for (const int height : {1, 7, 300, 4096}) {
      const MapTarget target{64, height, log_warp(far_over_near)};
      RasterConfig config;
      const MapLayout layout = make_map_layout(config, target);
      ASSERT_TRUE(layout.logarithmic);
      const ShadowMapRasterizer raster(config, target);
      const std::vector<int64_t>& rows = raster.row_positions();
      const int nonempty = check_rows(layout, rows, rng, 4000);
      EXPECT_GT(nonempty, 1000) << "f/n " << far_over_near << " height " << height;
    }
  }
}

// Tables the warp does not describe (its guess may be anywhere): random non-decreasing rows with
// repeats, runs of large and small steps, all of them near one end of the p range, or spread
// over it.
TEST(BinnerTexelBox, RowsOfAnyNonDecreasingTableMatchAScan) {
  std::mt19937_64 rng(7u);
  const MapTarget target{64, 2048, log_warp(1e3)};
  const RasterConfig config;
  const MapLayout layout = make_map_layout(config, target);
  const int64_t p_one = int64_t(layout.p_scale);
  for (int table = 0; table < 40; ++table) {
    std::vector<int64_t> rows(size_t(1 + rng() % 2048));
    int64_t P = int64_t(rng() % uint64_t(p_one)) * (table % 2);  // half start at 0
    const int64_t scale = 1 + int64_t(rng() % 4096);
    for (int64_t& r : rows) {
      r = P;
      P += rng() % 3 == 0 ? 0 : int64_t(rng() % uint64_t(scale));  // repeats: equal rows
    }
    const int nonempty = check_rows(layout, rows, rng, 1000);
    EXPECT_GT(nonempty, 100) << "table " << table;
  }
}

}  // namespace
