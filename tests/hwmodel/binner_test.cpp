// The binner (hwmodel/binner.h). The texel box of a log map (compute_texel_box): its rows are
// found by searching the row table from the warp's guess of each end. The guess only shortens the
// search, so the rows must be those of a plain scan of the table, whatever the guess: for the real
// row tables of several warps and for arbitrary non-decreasing tables the warp does not describe.
// The bins (bin_triangles): at the model's tile size or the functional traversal's larger one,
// each list holds exactly the boxes that overlap its bin, in submission order, and the counts
// are the model's.
#include "hwmodel/binner.h"
#include "hwmodel/raster.h"
#include "hwmodel/setup.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <stdexcept>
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
    const VertexBox box{0, layout.s_one * 2, a, b};
    int64_t row0 = 0, row1 = 0;
    scan_rows(rows, a, b, row0, row1);
    const TexelBox texels = compute_texel_box(layout, rows, box);
    const bool found = !texels.empty();
    EXPECT_EQ(found, row0 <= row1) << "P [" << a << ", " << b << "]";
    if (found && row0 <= row1) {
      EXPECT_EQ(texels.row0, row0) << "P [" << a << ", " << b << "]";
      EXPECT_EQ(texels.row1, row1) << "P [" << a << ", " << b << "]";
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

// functional_bin_size: the largest bins (256) unless more than one thread would share fewer
// than 8 bins each, never below the model's tile. Expected sizes counted by hand: a 2048^2 map
// has 8 x 8 bins of 256 (64 >= 8 threads x 8), 16 x 16 of 128; a 300 x 200 map has 2 x 1 bins of
// 256, 3 x 2 of 128 and 5 x 4 = 20 of 64.
TEST(BinnerFunctionalBins, LargestSizeThatKeepsEightBinsPerThread) {
  const auto size = [](int width, int height, int tile, int threads) {
    RasterConfig config;
    config.tile_size = tile;
    config.block_size = std::min(16, tile);
    config.sub_block_size = std::min(4, tile);
    return functional_bin_size(make_map_layout(config, MapTarget{width, height, Warp{}}), threads);
  };
  EXPECT_EQ(size(2048, 2048, 64, 1), 256);
  EXPECT_EQ(size(2048, 2048, 64, 2), 256);
  EXPECT_EQ(size(2048, 2048, 64, 8), 256);
  EXPECT_EQ(size(2048, 2048, 64, 9), 128);  // 64 bins of 256 < 72
  EXPECT_EQ(size(300, 200, 64, 1), 256);    // one thread: any number of bins
  EXPECT_EQ(size(300, 200, 64, 2), 64);     // 6 bins of 128 < 16 <= 20 of 64
  EXPECT_EQ(size(300, 200, 128, 2), 128);   // never below the model's tile
  EXPECT_EQ(size(300, 200, 8, 2), 64);
  EXPECT_EQ(size(1, 1, 8, 1), 256);
}

// Random boxes (some empty, some on bin edges, some covering the map) binned at the model's tile
// and at every larger power of two up to 256: against a brute-force overlap test per bin, with
// the model's entry count computed independently.
TEST(BinnerFunctionalBins, ListsHoldTheOverlappingBoxesInOrderWithTheModelsCounts) {
  std::mt19937_64 rng(11u);
  for (const int tile : {8, 64}) {
    RasterConfig config;
    config.tile_size = tile;
    config.block_size = std::min(16, tile);
    config.sub_block_size = std::min(4, tile);
    const MapTarget target{700, 333, Warp{}};
    const MapLayout layout = make_map_layout(config, target);
    std::vector<TexelBox> boxes(20000);
    uint64_t model_entries = 0, binned = 0;
    for (TexelBox& box : boxes) {
      if (rng() % 10 == 0) continue;  // an empty slot
      const int w = rng() % 8 == 0 ? int(rng() % 700) : int(rng() % 40);
      const int h = rng() % 8 == 0 ? int(rng() % 333) : int(rng() % 40);
      box.col0 = int(rng() % uint64_t(700 - w));
      box.row0 = int(rng() % uint64_t(333 - h));
      box.col1 = box.col0 + w;
      box.row1 = box.row0 + h;
      ++binned;
      for (int ty = 0; ty * tile < 333; ++ty) {
        for (int tx = 0; tx * tile < 700; ++tx) {
          model_entries += box.col0 < (tx + 1) * tile && box.col1 >= tx * tile &&
                           box.row0 < (ty + 1) * tile && box.row1 >= ty * tile;
        }
      }
    }
    for (int bin = tile; bin <= kMaxFunctionalBin; bin *= 2) {
      TileBins bins;
      BinnerCounts counts;
      bin_triangles(layout, bin, boxes, bins, counts);
      EXPECT_EQ(counts.tile_entries, model_entries) << "tile " << tile << " bin " << bin;
      EXPECT_EQ(counts.triangles_binned, binned);
      ASSERT_EQ(bins.tiles_x, (700 + bin - 1) / bin);
      ASSERT_EQ(bins.tiles_y, (333 + bin - 1) / bin);
      for (int t = 0; t < bins.tiles_x * bins.tiles_y; ++t) {
        const int x0 = (t % bins.tiles_x) * bin, y0 = (t / bins.tiles_x) * bin;
        std::vector<uint32_t> expected;
        for (uint32_t i = 0; i < boxes.size(); ++i) {
          const TexelBox& b = boxes[i];
          if (b.col0 <= b.col1 && b.col0 < x0 + bin && b.col1 >= x0 && b.row0 < y0 + bin &&
              b.row1 >= y0) {
            expected.push_back(i);
          }
        }
        const std::vector<uint32_t> got(bins.entries.begin() + bins.offsets[size_t(t)],
                                        bins.entries.begin() + bins.offsets[size_t(t) + 1]);
        ASSERT_EQ(got, expected) << "tile " << tile << " bin " << bin << " at " << t;
      }
    }
    TileBins bins;
    BinnerCounts counts;
    EXPECT_THROW(bin_triangles(layout, tile / 2, boxes, bins, counts), std::invalid_argument);
    EXPECT_THROW(bin_triangles(layout, 2 * kMaxFunctionalBin, boxes, bins, counts),
                 std::invalid_argument);
    EXPECT_THROW(bin_triangles(layout, tile * 3, boxes, bins, counts), std::invalid_argument);
  }
}

}  // namespace
