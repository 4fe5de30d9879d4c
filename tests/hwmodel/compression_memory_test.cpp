// Depth compression (one interface, four models) and the memory model's texture cache and
// storage: planar tiles compress in plane mode, log-rasterized planes compress in (s, Y) mode but
// mostly not in (s, t) mode, every encoding round-trips, and the texture cache arithmetic on a
// hand-computed sequence. The depth tile cache's replay is tested in memory_replay_test.cpp.
#include "log_warp.h"
#include "logpsm/hw/depth_compression.h"
#include "logpsm/hw/exp_unit.h"
#include "logpsm/hw/memory_model.h"
#include "logpsm/hw/raster.h"
#include "logpsm/hw/trace.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace logpsm::hw {
namespace {

using test_warps::log_warp;

// One large triangle with depth rising steeply along p: every written tile holds the triangle
// alone or the triangle and the clear value.
ShadowMapRasterizer draw_one_plane(const Warp& warp) {
  RasterConfig config;
  config.exp.mode = ExpMode::exact;
  ShadowMapRasterizer raster(config, MapTarget{128, 128, warp});
  raster.set_tracing(true, 8);
  raster.clear();
  const ClipTriangle tri{{{-0.3, -0.2, 0.05, 1}, {1.6, 0.1, 0.4, 1}, {0.2, 1.7, 0.95, 1}}};
  raster.draw(std::span(&tri, 1));
  return raster;
}

TEST(DepthCompression, OnePlaneCompressesInPlaneModesLinear) {
  const ShadowMapRasterizer raster = draw_one_plane(Warp{});
  for (int n : {4, 8, 16}) {
    const CompressionReport r = compress_depth_map(raster, n);
    ASSERT_GT(r.tiles - r.tiles_cleared, 20u) << n;
    EXPECT_EQ(r.fraction_compressed("plane_st"), 1.0) << n;
    EXPECT_EQ(r.fraction_compressed("plane_sy"), 1.0) << n;
    EXPECT_EQ(r.fraction_compressed("raw"), 0.0) << n;
    EXPECT_GT(r.ratio("plane_sy"), 3.0) << n;
  }
}

TEST(DepthCompression, LogPlanesNeedTheWarpAwareMode) {
  const ShadowMapRasterizer raster = draw_one_plane(log_warp(1e3));
  ASSERT_TRUE(raster.rasterizes_logarithmically());
  const CompressionReport r = compress_depth_map(raster, 8);
  EXPECT_EQ(r.fraction_compressed("plane_sy"), 1.0);
  // The (s, t) secant misses the curved depth by more than half an LSB in most tiles.
  EXPECT_LT(r.fraction_compressed("plane_st"), 0.5);
  EXPECT_GT(r.ratio("warp_aware"), r.ratio("linear_gpu"));
}

// decode(encode(tile)) == tile for every mode and every tile of a random soup, linear and log.
TEST(DepthCompression, EveryModeRoundTripsLosslessly) {
  for (const Warp& warp : {Warp{}, log_warp(1e2)}) {
    RasterConfig config;
    ShadowMapRasterizer raster(config, MapTarget{96, 80, warp});
    raster.set_tracing(true, 8);
    raster.clear();
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> u(-0.1, 1.1), d(0.0, 1.0);
    std::vector<ClipTriangle> soup(300);
    for (ClipTriangle& t : soup) {
      const double cs = u(rng), cp = u(rng);
      for (ClipVertex& v : t.v)
        v = {cs + 0.2 * (d(rng) - 0.5), cp + 0.2 * (d(rng) - 0.5), d(rng), 1};
    }
    raster.draw(soup);
    const DepthMap& map = raster.depth();
    DepthTile tile;
    tile.depth = map.texels.data();
    tile.writer = raster.trace()->writer.data();
    tile.stride = map.width;
    tile.planes = raster.trace()->planes;
    tile.rows = raster.row_positions().data();
    tile.clear_value = map.max_value();
    tile.depth_max = double(map.max_value());
    tile.depth_bits = map.depth_bits;
    for (DepthCompressionMode mode : kDepthCompressionModes) {
      const auto compressor = make_depth_compressor(mode);
      int compressed = 0;
      for (int y = 0; y < map.height; y += 8) {
        for (int x = 0; x < map.width; x += 8) {
          tile.x0 = x;
          tile.y0 = y;
          tile.width = std::min(8, map.width - x);
          tile.height = std::min(8, map.height - y);
          const EncodedTile e = compressor->encode(tile);
          if (!e.compressed && mode != DepthCompressionMode::raw) continue;
          compressed += e.compressed;
          std::vector<uint32_t> out(size_t(tile.width * tile.height));
          compressor->decode(tile, e, out.data());
          for (int j = 0; j < tile.height; ++j) {
            for (int i = 0; i < tile.width; ++i) {
              ASSERT_EQ(out[size_t(j * tile.width + i)], tile.at(i, j))
                  << compressor->name() << " tile " << x << "," << y;
            }
          }
        }
      }
      if (mode != DepthCompressionMode::raw) {
        EXPECT_GT(compressed, 0) << compressor->name();
      }
    }
  }
}

// DDPCM bit counts by hand: an exact ramp leaves zero residuals, 8x8 at 24 bits:
// anchor 24 + slopes 2 * 25 + header 5 = 79 bits; one residual of +1 adds 61 * 2 bits.
TEST(DepthCompression, DdpcmBitsByHand) {
  std::vector<uint32_t> z(64);
  for (int j = 0; j < 8; ++j) {
    for (int i = 0; i < 8; ++i) z[size_t(j * 8 + i)] = uint32_t(100000 + 37 * i + 501 * j);
  }
  DepthTile tile;
  tile.depth = z.data();
  tile.stride = 8;
  tile.width = tile.height = 8;
  tile.depth_bits = 24;
  const auto ddpcm = make_ddpcm_compressor();
  EncodedTile e = ddpcm->encode(tile);
  EXPECT_TRUE(e.compressed);
  EXPECT_EQ(e.bits, 79u);
  z[size_t(5 * 8 + 5)] += 1;  // second differences around it become +-1, +-2, +4: width 4
  e = ddpcm->encode(tile);
  EXPECT_EQ(e.bits, 79u + 61u * 4u);
  std::mt19937 rng(1);
  for (uint32_t& v : z) v = rng() & 0xFFFFFF;
  e = ddpcm->encode(tile);
  EXPECT_FALSE(e.compressed);
  EXPECT_EQ(e.bits, 64u * 24u);
}

// One set of two 64-byte lines (4x4 texels each): LRU by hand.
TEST(MemoryModel, TextureCacheArithmetic) {
  MemoryConfig config;
  config.texture_cache_bytes = 128;
  config.texture_cache_ways = 2;
  config.texture_line_bytes = 64;
  const int widths[] = {64};
  TextureCacheModel cache(config, widths);
  // A miss, A hit, B miss, A hit, C miss (evicts B), B miss (evicts A).
  for (const TexelFetch f : {TexelFetch{0, 0, 0}, TexelFetch{0, 1, 1}, TexelFetch{0, 4, 0},
                             TexelFetch{0, 2, 2}, TexelFetch{0, 8, 0}, TexelFetch{0, 5, 0}}) {
    cache.fetch(f);
  }
  EXPECT_EQ(cache.report().fetches, 6u);
  EXPECT_EQ(cache.report().hits, 2u);
  EXPECT_EQ(cache.report().misses, 4u);
  EXPECT_EQ(cache.report().dram_bytes, 256u);
  const std::vector<uint32_t> tile_bytes = {32, 256, 0};
  const StorageReport s = map_storage(24, 8, 8, tile_bytes);
  EXPECT_EQ(s.raw_bytes, 24u * 8u * 4u);
  EXPECT_EQ(s.metadata_bytes, 2u);  // 3 tiles x 4 bits, rounded up
  EXPECT_EQ(s.compressed_bytes, 288u);
}

}  // namespace
}  // namespace logpsm::hw
