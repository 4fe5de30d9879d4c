// Sparse maps (page_table.h): with every page marked the map, counters and trace are the dense
// ones; with some marked, the marked pages hold exactly the dense texels and the rest the clear
// value; the binner's and traversal's counts add up over the pages; an empty table draws
// nothing; bad tables are refused.
#include "logpsm/core/error.h"
#include "logpsm/hw/map_report.h"
#include "logpsm/hw/page_table.h"
#include "logpsm/hw/raster.h"
#include "logpsm/hw/trace.h"

#include <gtest/gtest.h>

#include <random>
#include <string>
#include <vector>

namespace logpsm::hw {
namespace {

std::vector<ClipTriangle> soup(int count, unsigned seed, double size) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-0.1, 1.1), d(0.0, 1.0);
  std::vector<ClipTriangle> out(static_cast<size_t>(count));
  for (ClipTriangle& t : out) {
    const double cs = u(rng), cp = u(rng);
    for (ClipVertex& v : t.v)
      v = {cs + size * (d(rng) - 0.5), cp + size * (d(rng) - 0.5), d(rng), 1};
  }
  return out;
}

// Every counter as (path, value), in the tree's order.
void flatten(const CounterGroup& g, const std::string& prefix,
             std::vector<std::pair<std::string, uint64_t>>& out) {
  for (const Counter& c : g.counters) out.emplace_back(prefix + g.name + "." + c.name, c.value);
  for (const CounterGroup& child : g.children) flatten(child, prefix + g.name + ".", out);
}

struct Drawn {
  DepthMap depth;
  CounterGroup counters;
  std::vector<uint32_t> accesses;
};

Drawn draw(const MapTarget& target, const std::vector<ClipTriangle>& tris, const PageTable& pages,
           bool traced = false) {
  RasterConfig config;
  config.tile_size = 32;
  RasterOptions options;
  options.tracing = traced;
  options.pages = pages;
  ShadowMapRasterizer raster(config, target, options);
  raster.draw(tris);
  return {raster.depth(), raster.counters(),
          traced ? raster.trace()->tile_accesses : std::vector<uint32_t>{}};
}

const std::vector<MapTarget>& targets() {
  static const std::vector<MapTarget> t = {MapTarget{200, 136, Warp::linear()},
                                           MapTarget{256, 256, Warp::from_k(200.0)}};
  return t;
}

TEST(SparsePages, EveryPageMarkedIsTheDenseMap) {
  const std::vector<ClipTriangle> tris = soup(600, 3, 0.2);
  for (const MapTarget& target : targets()) {
    for (const int page : {32, 64, 128}) {
      PageTable all = PageTable::for_map(target.width, target.height, page);
      all.mark_all();
      const Drawn dense = draw(target, tris, PageTable{}, true);
      const Drawn sparse = draw(target, tris, all, true);
      EXPECT_EQ(sparse.depth.texels, dense.depth.texels) << page;
      std::vector<std::pair<std::string, uint64_t>> a, b;
      flatten(dense.counters, "", a);
      flatten(sparse.counters, "", b);
      EXPECT_EQ(a, b) << page;
      EXPECT_EQ(sparse.accesses, dense.accesses) << page;
    }
  }
}

TEST(SparsePages, MarkedPagesHoldTheDenseTexelsAndTheRestTheClearValue) {
  const std::vector<ClipTriangle> tris = soup(600, 5, 0.3);
  for (const MapTarget& target : targets()) {
    PageTable pages = PageTable::for_map(target.width, target.height, 64);
    std::mt19937 rng(11);
    for (uint8_t& m : pages.marked) m = uint8_t(rng() % 2);
    const Drawn dense = draw(target, tris, PageTable{});
    const Drawn sparse = draw(target, tris, pages);
    int marked_written = 0;
    for (int j = 0; j < target.height; ++j)
      for (int i = 0; i < target.width; ++i) {
        const bool marked = pages.page_marked(i / 64, j / 64);
        if (marked) {
          ASSERT_EQ(sparse.depth.at(i, j), dense.depth.at(i, j)) << i << "," << j;
          marked_written += dense.depth.at(i, j) != dense.depth.max_value();
        } else {
          ASSERT_EQ(sparse.depth.at(i, j), sparse.depth.max_value()) << i << "," << j;
        }
      }
    EXPECT_GT(marked_written, 0);  // not vacuous
    EXPECT_LT(sparse.counters.value("traversal.texels_covered"),
              dense.counters.value("traversal.texels_covered"));
  }
}

// The binner's and traversal's work is a sum over bins, so over pages: drawing with each page
// alone marked adds up to drawing with all marked (triangles_binned aside: a triangle over two
// pages is binned in both).
TEST(SparsePages, CountsAddUpOverThePages) {
  const std::vector<ClipTriangle> tris = soup(300, 7, 0.4);
  const MapTarget target{192, 160, Warp::from_k(50.0)};
  PageTable all = PageTable::for_map(target.width, target.height, 64);
  all.mark_all();
  std::vector<std::pair<std::string, uint64_t>> whole;
  flatten(draw(target, tris, all).counters, "", whole);
  std::vector<std::pair<std::string, uint64_t>> summed;
  for (size_t p = 0; p < all.marked.size(); ++p) {
    PageTable one = PageTable::for_map(target.width, target.height, 64);
    one.marked[p] = 1;
    std::vector<std::pair<std::string, uint64_t>> counts;
    flatten(draw(target, tris, one).counters, "", counts);
    if (summed.empty()) {
      summed = counts;
    } else {
      for (size_t k = 0; k < counts.size(); ++k) summed[k].second += counts[k].second;
    }
  }
  ASSERT_EQ(summed.size(), whole.size());
  const std::vector<std::string> per_bin = {
      ".binner.tile_entries",          ".binner.entry_rows",
      ".binner.nonempty_bins",         ".traversal.texels_covered",
      ".traversal.texels_tested",      ".traversal.bins_partial",
      ".traversal.sub_blocks_partial", ".depth.passed"};
  int checked = 0;
  for (size_t k = 0; k < whole.size(); ++k) {
    for (const std::string& suffix : per_bin) {
      const std::string& name = whole[k].first;
      if (name.size() < suffix.size() ||
          name.compare(name.size() - suffix.size(), suffix.size(), suffix) != 0)
        continue;
      EXPECT_EQ(summed[k].second, whole[k].second) << name;
      EXPECT_GT(whole[k].second, 0u) << name;
      ++checked;
    }
  }
  EXPECT_GE(checked, 6);
}

TEST(SparsePages, AnEmptyTableDrawsNothing) {
  const std::vector<ClipTriangle> tris = soup(200, 9, 0.3);
  const MapTarget target{128, 128, Warp::from_k(20.0)};
  const Drawn none = draw(target, tris, PageTable::for_map(128, 128, 32), true);
  for (const uint32_t z : none.depth.texels) ASSERT_EQ(z, none.depth.max_value());
  EXPECT_EQ(none.counters.value("traversal.texels_covered"), 0u);
  EXPECT_EQ(none.counters.value("binner.tile_entries"), 0u);
  EXPECT_EQ(none.counters.value("binner.triangles_binned"), 0u);
  EXPECT_TRUE(none.accesses.empty());
  // Setup still ran: the marking is the binner's, after setup.
  EXPECT_EQ(none.counters.value("setup.triangles_in"), 200u);
}

TEST(SparsePages, TheReportCountsPagesAndTheMemoryOfMarkedPagesOnly) {
  const std::vector<ClipTriangle> tris = soup(500, 13, 0.25);
  const MapTarget target{256, 192, Warp::from_k(100.0)};
  HwConfig config;
  const MapReport dense = report_map(config, tris, target);
  MapReportOptions options;
  options.pages = PageTable::for_map(target.width, target.height, 64);
  for (int j = 0; j < 64; ++j)
    for (int i = 0; i < 128; ++i) options.pages.mark_texel(i, j);  // pages (0,0) and (1,0)
  const MapReport sparse = report_map(config, tris, target, options);
  EXPECT_EQ(sparse.pages, 4u * 3u);
  EXPECT_EQ(sparse.pages_marked, 2u);
  EXPECT_EQ(sparse.page_table_bytes, 2u);                // 12 bits
  EXPECT_EQ(sparse.marked_raw_bytes, 2u * 64 * 64 * 4);  // two whole pages, 4 bytes a texel
  EXPECT_LT(sparse.traffic.total_bytes(), dense.traffic.total_bytes());
  EXPECT_GT(sparse.traffic.total_bytes(), 0u);
  EXPECT_LT(sparse.timing.total_cycles, dense.timing.total_cycles);
  EXPECT_EQ(dense.pages, 0u);
}

TEST(SparsePages, BadTablesAreRefused) {
  EXPECT_THROW(PageTable::for_map(64, 64, 48), InputError);
  EXPECT_THROW(PageTable::for_map(64, 64, 4), InputError);
  EXPECT_THROW(PageTable::for_map(0, 64, 32), InputError);
  const std::vector<ClipTriangle> tris = soup(10, 1, 0.3);
  RasterConfig config;  // 64-texel bins
  RasterOptions options;
  options.pages = PageTable::for_map(128, 128, 32);  // pages smaller than a bin
  EXPECT_THROW(ShadowMapRasterizer(config, MapTarget{128, 128, Warp::linear()}, options),
               InputError);
  options.pages = PageTable::for_map(256, 128, 64);  // another map's table
  EXPECT_THROW(ShadowMapRasterizer(config, MapTarget{128, 128, Warp::linear()}, options),
               InputError);
}

}  // namespace
}  // namespace logpsm::hw
