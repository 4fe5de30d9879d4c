// The memory model's replay (memory_model.h): the trace's per-access triangle and coverage,
// binned and immediate order counted by hand on small maps, a submission order that thrashes a
// one-tile cache, write-backs at the tile's compressed size of the moment, the Hi-Z unit on
// identical triangles, and the replayed depths equal to the rasterizer's map bit for bit.
#include "log_warp.h"
#include "logpsm/hw/depth_compression.h"
#include "logpsm/hw/hw_config.h"
#include "logpsm/hw/memory_model.h"
#include "logpsm/hw/raster.h"
#include "logpsm/hw/trace.h"

#include <gtest/gtest.h>

#include <bit>
#include <random>
#include <vector>

namespace logpsm::hw {
namespace {

using test_warps::log_warp;

// A triangle given in texel units of a width x height linear map at constant depth z.
ClipTriangle texel_triangle(int width, int height, double x0, double y0, double x1, double y1,
                            double x2, double y2, double z) {
  const auto v = [&](double x, double y) { return ClipVertex{x / width, y / height, z, 1}; };
  return ClipTriangle{{v(x0, y0), v(x1, y1), v(x2, y2)}};
}

// Small maps: 8x8 depth tiles (the access tiles) and 8x8 bins, so that a bin is one tile.
struct SmallMap {
  RasterConfig config;
  ShadowMapRasterizer raster;
  SmallMap(int width, int height, std::span<const ClipTriangle> tris, int bin = 8)
      : config(make_config(bin)), raster(config, MapTarget{width, height, Warp{}}) {
    raster.set_tracing(true, 8);
    raster.clear();
    raster.draw(tris);
  }
  static RasterConfig make_config(int bin) {
    RasterConfig c;
    c.tile_size = bin;
    c.exp.mode = ExpMode::exact;
    return c;
  }
  DepthTrafficReport replay(const MemoryConfig& memory, const CompressionConfig& compression,
                            std::vector<uint32_t>* final_depth = nullptr) const {
    return simulate_depth_traffic(*raster.trace(), depth_replay_inputs(raster, config), compression,
                                  memory, final_depth);
  }
};

// 16 x 8 texels: tile 0 is columns 0-7, tile 1 columns 8-15.
//   A  (1,1) (6.2,1) (1,6.2) at z = 0.5, inside tile 0: texel centres (i + 1/2, j + 1/2) with
//      i, j >= 1 and i + j <= 6, i.e. 5 + 4 + 3 + 2 + 1 = 15 texels;
//   B  the same shape shifted by 8 columns, inside tile 1: 15 texels;
//   C  (8,-8) (8,16) (-16,4) at z = 0.25: its right edge is the tile boundary x = 8 and at x = 0
//      it spans y in [-4, 12], so it covers all 64 texels of tile 0 and none of tile 1.
constexpr int kW = 16, kH = 8;
const ClipTriangle kA = texel_triangle(kW, kH, 1, 1, 6.2, 1, 1, 6.2, 0.5);
const ClipTriangle kB = texel_triangle(kW, kH, 9, 1, 14.2, 1, 9, 6.2, 0.5);
const ClipTriangle kC = texel_triangle(kW, kH, 8, -8, 8, 16, -16, 4, 0.25);
// D: C mirrored about x = 8, covering all of tile 1 and none of tile 0, at z = 0.25.
const ClipTriangle kD = texel_triangle(kW, kH, 8, -8, 32, 4, 8, 16, 0.25);

MemoryConfig cache_of(int tiles, ReplayOrder order) {
  MemoryConfig m;
  m.tile_cache_bytes = uint64_t(tiles) * 8 * 8 * 4;  // uncompressed 8x8 tiles
  m.replay = order;
  return m;
}

uint64_t popcount(std::span<const uint64_t> words) {
  uint64_t n = 0;
  for (const uint64_t w : words) n += uint64_t(std::popcount(w));
  return n;
}

TEST(MemoryReplay, TraceRecordsEachAccessTriangleAndCoverage) {
  const ClipTriangle tris[] = {kA, kB, kC};
  const SmallMap map(kW, kH, tris);
  const RasterTrace& t = *map.raster.trace();
  // Bins in row-major order, a bin's triangles in submission order: bin 0 holds A then C, bin 1
  // holds B (writer ids 1, 2, 3 in submission order).
  EXPECT_EQ(t.tile_accesses, (std::vector<uint32_t>{0, 0, 1}));
  EXPECT_EQ(t.access_writers, (std::vector<uint32_t>{1, 3, 2}));
  ASSERT_EQ(t.access_coverage.size(), 3u);
  EXPECT_EQ(popcount(std::span(&t.access_coverage[0], 1)), 15u);
  EXPECT_EQ(t.access_coverage[1], ~uint64_t{0});  // C: the whole tile
  EXPECT_EQ(popcount(std::span(&t.access_coverage[2], 1)), 15u);
  // A's texel (1, 1) is bit 1 n + 1 = 9 of tile 0; (6, 1) is not covered (1 + 6 > 6).
  EXPECT_NE((t.access_coverage[0] >> 9) & 1, 0u);
  EXPECT_EQ((t.access_coverage[0] >> 14) & 1, 0u);
  // Recording changes nothing: the same map as untraced.
  ShadowMapRasterizer plain(map.config, MapTarget{kW, kH, Warp{}});
  plain.clear();
  plain.draw(tris);
  EXPECT_EQ(plain.depth().texels, map.raster.depth().texels);
}

// Binned order: A(0) C(0) B(1); immediate (submission) order: A(0) B(1) C(0). Write-back sizes
// under plane_sy with 8-byte bursts: a tile of one plane is 96 bits -> 16 bytes, of two (a
// triangle and the clear value) 2 96 + 64 = 256 bits -> 32 bytes.
TEST(MemoryReplay, BothOrdersCountedByHandWithSizesOfTheMoment) {
  const ClipTriangle tris[] = {kA, kB, kC};
  const SmallMap map(kW, kH, tris);
  CompressionConfig plane_sy;
  plane_sy.compressor = DepthCompressorKind::plane_sy;
  MemoryConfig binned = cache_of(1, ReplayOrder::binned);
  binned.burst_bytes = 8;
  MemoryConfig immediate = binned;
  immediate.replay = ReplayOrder::immediate;

  // Binned, one tile: 0 miss (clear), 0 hit, 1 miss (clear; evicts tile 0 = C alone: 16 B),
  // flush tile 1 (B and clear: 32 B).
  DepthTrafficReport r = map.replay(binned, plane_sy);
  EXPECT_EQ(r.traced_accesses, 3u);
  EXPECT_EQ(r.tile_accesses, 3u);
  EXPECT_EQ(r.misses, 2u);
  EXPECT_EQ(r.hits, 1u);
  EXPECT_EQ(r.fills_from_clear, 2u);
  EXPECT_EQ(r.write_backs, 2u);
  EXPECT_EQ(r.read_bytes, 0u);
  EXPECT_EQ(r.write_bytes, 16u + 32u);
  // Immediate, one tile: 0 miss (clear), 1 miss (clear; evicts tile 0 = A and clear: 32 B),
  // 0 miss (reads the 32 B stored then, not the final 16; evicts tile 1: 32 B), flush tile 0
  // (C alone: 16 B).
  r = map.replay(immediate, plane_sy);
  EXPECT_EQ(r.misses, 3u);
  EXPECT_EQ(r.hits, 0u);
  EXPECT_EQ(r.fills_from_clear, 2u);
  EXPECT_EQ(r.write_backs, 3u);
  EXPECT_EQ(r.read_bytes, 32u);
  EXPECT_EQ(r.write_bytes, 32u + 32u + 16u);
  // Two tiles hold both: two fills from clear and one write-back per tile in either order.
  for (const ReplayOrder order : {ReplayOrder::binned, ReplayOrder::immediate}) {
    MemoryConfig two = cache_of(2, order);
    two.burst_bytes = 8;
    r = map.replay(two, plane_sy);
    EXPECT_EQ(r.misses, 2u);
    EXPECT_EQ(r.hits, 1u);
    EXPECT_EQ(r.write_bytes, 16u + 32u);
    // Overdraw: A 15 + B 15 + C 64 covered texels over 64 + 15 distinct ones; every test
    // passes (A and B against the clear value, C at 0.25 in front of A's 0.5).
    EXPECT_EQ(r.covered_texels, 94u);
    EXPECT_EQ(r.texels_covered, 79u);
    EXPECT_EQ(r.depth_tests, 94u);
    EXPECT_EQ(r.depth_passes, 94u);
    EXPECT_DOUBLE_EQ(r.overdraw(), 94.0 / 79.0);
    EXPECT_EQ(r.texels, 128u);
  }
}

// C D C D ... (N pairs, identical copies): immediate order alternates tiles 0 1 0 1 and
// thrashes a one-tile cache; binned order visits 0 N times, then 1 N times. Each tile, once
// written, is one plane of constant depth: 12 bytes -> one 32-byte burst.
TEST(MemoryReplay, SubmissionOrderThrashesAOneTileCache) {
  constexpr int kN = 5;
  std::vector<ClipTriangle> tris;
  for (int k = 0; k < kN; ++k) {
    tris.push_back(kC);
    tris.push_back(kD);
  }
  const SmallMap map(kW, kH, tris);
  const CompressionConfig compression;  // warp_aware: plane_sy wins for one plane
  // Immediate: 2N misses, the first two from clear; the 2N - 1 evictions are dirty only for the
  // first fill of each tile (the copies fail LESS against equal depths: nothing written), so 2
  // write-backs, 2N - 3 clean evictions, no dirty tile at the flush, and 2N - 2 reads of 32 B.
  DepthTrafficReport r = map.replay(cache_of(1, ReplayOrder::immediate), compression);
  EXPECT_EQ(r.tile_accesses, uint64_t(2 * kN));
  EXPECT_EQ(r.misses, uint64_t(2 * kN));
  EXPECT_EQ(r.hits, 0u);
  EXPECT_EQ(r.fills_from_clear, 2u);
  EXPECT_EQ(r.write_backs, 2u);
  EXPECT_EQ(r.clean_evictions, uint64_t(2 * kN - 3));
  EXPECT_EQ(r.read_bytes, uint64_t(2 * kN - 2) * 32u);
  EXPECT_EQ(r.write_bytes, 2u * 32u);
  // Binned: tile 0 N times (1 miss, N - 1 hits), then tile 1 (evicting tile 0, dirty).
  r = map.replay(cache_of(1, ReplayOrder::binned), compression);
  EXPECT_EQ(r.misses, 2u);
  EXPECT_EQ(r.hits, uint64_t(2 * kN - 2));
  EXPECT_EQ(r.write_backs, 2u);
  EXPECT_EQ(r.read_bytes, 0u);
  // The depth unit's work does not depend on the order: 2 x 64 passes, 2N x 64 tests.
  EXPECT_EQ(r.depth_tests, uint64_t(2 * kN) * 64u);
  EXPECT_EQ(r.depth_passes, 2u * 64u);
}

// N identical triangles covering tile 0 at constant depth (C), with a Hi-Z tile of 8: the first
// writes the 64 texels and sets the tile's maximum to its depth; each of the other N - 1 has its
// minimum equal to that maximum, fails every test and is culled (64 tests and one tile-cache
// access each). Interleaved with D on tile 1 through a one-tile cache in immediate order, Hi-Z
// also saves the 2N - 2 refetches of 32 bytes (previous test).
TEST(MemoryReplay, HiZCullsAllButTheFirstOfIdenticalTriangles) {
  constexpr int kN = 6;
  const std::vector<ClipTriangle> same(kN, kC);
  const SmallMap map(kW, kH, same);
  const CompressionConfig compression;
  MemoryConfig memory = cache_of(4, ReplayOrder::binned);
  DepthTrafficReport off = map.replay(memory, compression);
  EXPECT_EQ(off.depth_tests, uint64_t(kN) * 64u);
  EXPECT_EQ(off.depth_passes, 64u);
  EXPECT_EQ(off.hiz_culled_tests, 0u);
  memory.hiz.enabled = true;
  memory.hiz.tile_size = 8;
  for (const ReplayOrder order : {ReplayOrder::binned, ReplayOrder::immediate}) {
    memory.replay = order;
    const DepthTrafficReport on = map.replay(memory, compression);
    EXPECT_EQ(on.traced_accesses, uint64_t(kN));
    EXPECT_EQ(on.hiz_culled_accesses, uint64_t(kN - 1));
    EXPECT_EQ(on.hiz_culled_tests, uint64_t(kN - 1) * 64u);
    EXPECT_EQ(on.tile_accesses, 1u);
    EXPECT_EQ(on.depth_tests, 64u);
    EXPECT_EQ(on.depth_passes, 64u);
    EXPECT_EQ(on.covered_texels, uint64_t(kN) * 64u);
    EXPECT_EQ(on.hiz_saved_bytes, 0);  // the cache held the tile anyway
  }
  // Hi-Z tiles of 4 inside the 8x8 access: each of the four is culled the same way.
  memory.hiz.tile_size = 4;
  EXPECT_EQ(map.replay(memory, compression).hiz_culled_accesses, uint64_t(kN - 1));

  std::vector<ClipTriangle> pairs;
  for (int k = 0; k < kN; ++k) {
    pairs.push_back(kC);
    pairs.push_back(kD);
  }
  const SmallMap thrash(kW, kH, pairs);
  MemoryConfig one = cache_of(1, ReplayOrder::immediate);
  one.hiz.enabled = true;
  const DepthTrafficReport r = thrash.replay(one, compression);
  EXPECT_EQ(r.hiz_culled_accesses, uint64_t(2 * kN - 2));
  EXPECT_EQ(r.misses, 2u);
  EXPECT_EQ(r.read_bytes, 0u);
  EXPECT_EQ(r.hiz_saved_bytes, int64_t(2 * kN - 2) * 32);
}

// A sloped triangle is not culled behind an identical one: its minimum over the tile lies below
// the tile's maximum, though every test fails (Hi-Z is conservative, never wrong).
TEST(MemoryReplay, HiZKeepsTestsItCannotDecide) {
  const ClipTriangle sloped{{{-1, -1, 0.1, 1}, {2, -1, 0.4, 1}, {-1, 2, 0.9, 1}}};
  const std::vector<ClipTriangle> same(3, sloped);
  const SmallMap map(kW, kH, same);
  MemoryConfig memory = cache_of(4, ReplayOrder::binned);
  memory.hiz.enabled = true;
  const DepthTrafficReport r = map.replay(memory, CompressionConfig{});
  EXPECT_EQ(r.depth_passes * 3, r.covered_texels);  // only the first copy writes
  EXPECT_LT(r.hiz_culled_tests, r.covered_texels - r.depth_passes);
}

// The replay's depths are the depth unit's: on soups in linear and log maps, 24- and 32-bit
// depth, with and without the slope-scaled and constant bias, with and without Hi-Z, both
// orders, the replayed map equals the rasterizer's DepthMap bit for bit, and the depth tests
// and passes without Hi-Z equal the rasterizer's own counters (depth.tests, depth.passed).
TEST(MemoryReplay, ReplayedDepthsEqualTheDepthMap) {
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<ClipTriangle> soup(600);
  for (ClipTriangle& t : soup) {
    const double cs = u(rng) * 1.2 - 0.1, cp = u(rng) * 1.2 - 0.1, size = 0.02 + 0.2 * u(rng);
    for (ClipVertex& v : t.v)
      v = {cs + size * (u(rng) - 0.5), cp + size * (u(rng) - 0.5), 1.2 * u(rng) - 0.1, 1};
  }
  for (const Warp& warp : {Warp{}, log_warp(1e3)}) {
    for (const int bits : {24, 32}) {
      for (const bool biased : {false, true}) {
        for (const int tile : {4, 8, 16}) {
          RasterConfig config;
          config.depth_bits = bits;
          config.tile_size = 8;  // 16x16 access tiles span four bins: several accesses each
          if (biased) {
            config.slope_bias = 0.75;
            config.constant_bias = 3;
          }
          ShadowMapRasterizer raster(config, MapTarget{200, 136, warp});
          raster.set_tracing(true, tile);
          raster.clear();
          raster.draw(soup);
          const RasterTrace& trace = *raster.trace();
          ASSERT_EQ(trace.access_coverage.size(),
                    trace.tile_accesses.size() * size_t(access_coverage_words(tile)));
          const DepthReplayInputs inputs = depth_replay_inputs(raster, config);
          CompressionConfig compression;
          compression.tile_size = tile;
          for (const bool hiz : {false, true}) {
            for (const ReplayOrder order : {ReplayOrder::binned, ReplayOrder::immediate}) {
              MemoryConfig memory;
              memory.replay = order;
              memory.tile_cache_bytes = 16 * uint64_t(tile) * uint64_t(tile) * 4;
              memory.hiz.enabled = hiz;
              memory.hiz.tile_size = 8;
              std::vector<uint32_t> replayed;
              const DepthTrafficReport r =
                  simulate_depth_traffic(trace, inputs, compression, memory, &replayed);
              const std::string where = std::string(warp.logarithmic ? "log" : "linear") +
                                        " bits " + std::to_string(bits) + " bias " +
                                        std::to_string(biased) + " tile " + std::to_string(tile) +
                                        " hiz " + std::to_string(hiz) + " " + to_string(order);
              ASSERT_EQ(replayed, raster.depth().texels) << where;
              const CounterGroup counters = raster.counters();
              EXPECT_EQ(r.covered_texels, counters.find("depth.tests")->value) << where;
              EXPECT_EQ(r.depth_passes, counters.find("depth.passed")->value) << where;
              EXPECT_EQ(r.depth_tests + r.hiz_culled_tests, r.covered_texels) << where;
              if (hiz) {
                EXPECT_GT(r.hiz_culled_tests, 0u) << where;
              } else {
                EXPECT_EQ(r.depth_tests, r.covered_texels) << where;
              }
            }
          }
        }
      }
    }
  }
}

// With a cache that holds a bin and bins processed one after the other, each tile is filled and
// written back once, so the write-backs are the compressed sizes of the final tiles, which
// compress_depth_map computes independently from the map.
TEST(MemoryReplay, BinnedWriteBacksWithABinSizedCacheAreTheFinalTileSizes) {
  RasterConfig config;
  ShadowMapRasterizer raster(config, MapTarget{256, 256, log_warp(1e2)});
  raster.set_tracing(true, 8);
  raster.clear();
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<ClipTriangle> soup(2000);
  for (ClipTriangle& t : soup) {
    const double cs = u(rng), cp = u(rng);
    for (ClipVertex& v : t.v)
      v = {cs + 0.05 * (u(rng) - 0.5), cp + 0.05 * (u(rng) - 0.5), u(rng), 1};
  }
  raster.draw(soup);
  std::vector<uint32_t> tile_bytes;
  compress_depth_map(raster, 8, DepthCompressorKind::warp_aware, 32, &tile_bytes);
  MemoryConfig memory;
  memory.tile_cache_bytes = 64 * 64 * 4;  // one 64x64 bin
  const DepthTrafficReport r = simulate_depth_traffic(
      *raster.trace(), depth_replay_inputs(raster, config), CompressionConfig{}, memory);
  uint64_t final_bytes = 0, written = 0;
  for (const uint32_t b : tile_bytes) {
    final_bytes += b;
    written += b > 0 ? 1 : 0;
  }
  EXPECT_EQ(r.write_backs, written);
  EXPECT_EQ(r.write_bytes, final_bytes);
  EXPECT_EQ(r.read_bytes, 0u);
  EXPECT_GT(r.hits, r.misses);
  // Immediate order through the same cache refetches tiles: more misses, DRAM reads.
  memory.replay = ReplayOrder::immediate;
  const DepthTrafficReport im = simulate_depth_traffic(
      *raster.trace(), depth_replay_inputs(raster, config), CompressionConfig{}, memory);
  EXPECT_GT(im.misses, r.misses);
  EXPECT_GT(im.read_bytes, 0u);
  EXPECT_EQ(im.depth_passes, r.depth_passes);
}

TEST(MemoryReplay, KeysHaveRangesAndUnits) {
  HwConfig c;
  set_hw_config(c, "memory.replay", "immediate");
  EXPECT_EQ(c.memory.replay, ReplayOrder::immediate);
  EXPECT_EQ(get_hw_config(c, "memory.replay"), "immediate");
  set_hw_config(c, "hiz.enabled", "true");
  set_hw_config(c, "hiz.tile_size", "16");
  EXPECT_NO_THROW(validate(c));
  EXPECT_THROW(set_hw_config(c, "memory.replay", "tiled"), InputError);
  set_hw_config(c, "hiz.tile_size", "12");
  EXPECT_THROW(validate(c), InputError);
  set_hw_config(c, "hiz.tile_size", "128");
  EXPECT_THROW(validate(c), InputError);
}

}  // namespace
}  // namespace logpsm::hw
