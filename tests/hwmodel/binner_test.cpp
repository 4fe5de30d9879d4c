// The binner (hwmodel/binner.h). The texel box of a log map (compute_texel_box): its rows are
// found by searching the row table from the warp's guess of each end. The guess only shortens the
// search, so the rows must be those of a plain scan of the table, whatever the guess: for the real
// row tables of several warps and for arbitrary non-decreasing tables the warp does not describe.
// The bins (bin_triangles): at the model's tiles or in the functional traversal's shapes, each
// list holds exactly the boxes that overlap its bin, in submission order, and the counts
// are the model's.
#include "hwmodel/binner.h"
#include "hwmodel/setup.h"
#include "log_warp.h"
#include "logpsm/core/error.h"
#include "logpsm/hw/raster.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <stdexcept>
#include <vector>

namespace {

using namespace logpsm::hw;

using test_warps::log_warp;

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

// functional_bin_size: bands as wide as the map (the next power of two) holding `bytes` of
// texels, at least kMinFunctionalBin and at most kMaxBinRows rows; with more threads the height
// and then the width halve until each thread has kFunctionalBinsPerThread (16) bins. Expected
// shapes worked out by hand from those rules (1 MiB = 2^20 bytes = 2^18 texels):
TEST(BinnerFunctionalBins, BandsOfTheMapsRowsThatFitTheBudgetAndFeedTheThreads) {
  constexpr size_t kMiB = size_t{1} << 20;
  const auto shape = [](int width, int height, int threads, size_t bytes) {
    RasterConfig config;
    return functional_bin_size(make_map_layout(config, MapTarget{width, height, Warp{}}), threads,
                               bytes);
  };
  // 2^18 texels / 2048 = 128 rows; 2 threads want 32 bins: 2048 / 64.
  EXPECT_EQ(shape(2048, 2048, 1, kMiB), (BinSize{2048, 128}));
  EXPECT_EQ(shape(2048, 2048, 2, kMiB), (BinSize{2048, 64}));
  // 8 threads want 128 bins: 16 rows (128 bins); 9 want 144: 16 rows is the least, so the width
  // halves (2 x 128 = 256 bins).
  EXPECT_EQ(shape(2048, 2048, 8, kMiB), (BinSize{2048, 16}));
  EXPECT_EQ(shape(2048, 2048, 9, kMiB), (BinSize{1024, 16}));
  EXPECT_EQ(shape(2048, 2048, 1, kMiB / 4), (BinSize{2048, 32}));
  EXPECT_EQ(shape(4096, 4096, 1, kMiB), (BinSize{4096, 64}));
  // 300 x 200: 512 wide, 512 rows fit but at most 256; 2 threads want 32 bins: 16 rows give 13,
  // 256 wide 26, 128 wide 3 x 13 = 39.
  EXPECT_EQ(shape(300, 200, 1, kMiB), (BinSize{512, 256}));
  EXPECT_EQ(shape(300, 200, 2, kMiB), (BinSize{128, 16}));
  // 1000 x 1000, 2 threads: 1024 wide, 256 rows (4 bins), 128 (8), 64 (16), 32 (32).
  EXPECT_EQ(shape(1000, 1000, 2, kMiB), (BinSize{1024, 32}));
  // 32768 wide: 8 rows fit, at least 16 are taken, and 16 rows of 32768 (2 MiB) are too many
  // bytes: 16384 wide.
  EXPECT_EQ(shape(32768, 64, 1, kMiB), (BinSize{16384, 16}));
  EXPECT_EQ(shape(1, 1, 1, kMiB), (BinSize{1, 256}));
  // Half this machine's L2, clamped.
  EXPECT_GE(functional_bin_bytes(), 256u * 1024u);
  EXPECT_LE(functional_bin_bytes(), 2048u * 1024u);
}

// Random boxes (some empty, some on bin edges, some covering the map) binned at the model's tile
// and in square, wide, tall and one-row bins smaller and larger than it: against a brute-force
// overlap test per bin, with the model's entry count computed independently; shapes that are not
// powers of two, or taller than the traversal's rows, are refused.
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
    for (const BinSize bin :
         {BinSize{tile, tile}, BinSize{16, 16}, BinSize{256, 256}, BinSize{1024, 16},
          BinSize{1024, 256}, BinSize{32, 128}, BinSize{8, 64}, BinSize{512, 1}}) {
      TileBins bins;
      BinnerCounts counts;
      bin_triangles(layout, bin, boxes, bins, counts);
      const int w = bin.width, h = bin.height;
      EXPECT_EQ(counts.tile_entries, model_entries) << "tile " << tile << " bin " << w << "x" << h;
      EXPECT_EQ(counts.triangles_binned, binned);
      ASSERT_EQ(bins.tiles_x, (700 + w - 1) / w);
      ASSERT_EQ(bins.tiles_y, (333 + h - 1) / h);
      for (int t = 0; t < bins.tiles_x * bins.tiles_y; ++t) {
        const int x0 = (t % bins.tiles_x) * w, y0 = (t / bins.tiles_x) * h;
        std::vector<uint32_t> expected;
        for (uint32_t i = 0; i < boxes.size(); ++i) {
          const TexelBox& b = boxes[i];
          if (b.col0 <= b.col1 && b.col0 < x0 + w && b.col1 >= x0 && b.row0 < y0 + h &&
              b.row1 >= y0) {
            expected.push_back(i);
          }
        }
        const std::vector<uint32_t> got(bins.entries.begin() + bins.offsets[size_t(t)],
                                        bins.entries.begin() + bins.offsets[size_t(t) + 1]);
        ASSERT_EQ(got, expected) << "tile " << tile << " bin " << w << "x" << h << " at " << t;
      }
    }
    TileBins bins;
    BinnerCounts counts;
    for (const BinSize bad :
         {BinSize{tile * 3, tile}, BinSize{tile, 2 * kMaxBinRows}, BinSize{0, tile},
          BinSize{tile, 0}, BinSize{1 << 17, 16}, BinSize{-64, 64}}) {
      EXPECT_THROW(bin_triangles(layout, bad, boxes, bins, counts), logpsm::InputError)
          << bad.width << "x" << bad.height;
    }
  }
}

}  // namespace
