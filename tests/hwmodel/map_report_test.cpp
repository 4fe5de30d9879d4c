// The library interface of the hardware model: report_map (one rasterization, every model) equals
// the separate calls; tracing and coverage counting as construction options or errors when
// misused; counters as owned values read by path; compression modes by enum and refused names;
// warps made by factories from k or c1 (Eq. 75).
#include "logpsm/hw/map_report.h"
#include "logpsm/core/error.h"
#include "logpsm/hw/depth_compression.h"
#include "logpsm/hw/memory_model.h"
#include "logpsm/hw/raster.h"
#include "logpsm/hw/timing.h"
#include "logpsm/hw/trace.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

namespace logpsm::hw {
namespace {

std::vector<ClipTriangle> soup(int count, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-0.1, 1.1), d(0.0, 1.0);
  std::vector<ClipTriangle> out(static_cast<size_t>(count));
  for (ClipTriangle& t : out) {
    const double cs = u(rng), cp = u(rng);
    for (ClipVertex& v : t.v) v = {cs + 0.3 * (d(rng) - 0.5), cp + 0.3 * (d(rng) - 0.5), d(rng), 1};
  }
  return out;
}

// The same numbers as the rasterizer, compressor, memory and timing models called one by one
// (the way `logpsm hw` assembled them before report_map existed).
TEST(MapReport, EqualsTheSeparateCalls) {
  HwConfig config;
  config.raster.exp.entries = 64;
  const std::vector<ClipTriangle> tris = soup(400, 3);
  for (const Warp& warp : {Warp::linear(), Warp::from_k(50.0)}) {
    const MapTarget target{160, 96, warp};
    const MapReport r = report_map(config, tris, target);

    ShadowMapRasterizer raster(config.raster, target, RasterOptions{true, 8, false});
    raster.draw(tris);
    EXPECT_EQ(r.depth.texels, raster.depth().texels);
    EXPECT_EQ(r.rasterized_log, raster.rasterizes_logarithmically());
    const CounterGroup counters = raster.counters();
    EXPECT_EQ(counters_json(r.counters), counters_json(counters));
    ASSERT_EQ(r.compression.size(), 3u);
    std::vector<uint32_t> tile_bytes;
    const CompressionReport c8 = compress_depth_map(raster, 8, config.compression.compressor,
                                                    config.memory.burst_bytes, &tile_bytes);
    EXPECT_EQ(compression_json(r.compression[1]), compression_json(c8));
    EXPECT_EQ(r.tile_bytes, tile_bytes);
    const DepthTrafficReport traffic =
        simulate_depth_traffic(*raster.trace(), depth_replay_inputs(raster, config.raster),
                               config.compression, config.memory);
    EXPECT_EQ(depth_traffic_json(r.traffic), depth_traffic_json(traffic));
    TimingInput input = timing_input(counters);
    input.memory_modelled = true;
    input.tile_cache_accesses = traffic.tile_accesses;
    input.dram_bytes = traffic.total_bytes();
    EXPECT_EQ(r.timing.total_cycles, map_timing(input, config.timing).total_cycles);
    // Tile visits sum to the accesses of the trace.
    uint64_t visits = 0;
    for (const uint32_t v : r.tile_visits) visits += v;
    EXPECT_EQ(visits, raster.trace()->tile_accesses.size());
  }
}

TEST(MapReport, WithoutTheMemoryModelTheMapAndCountersAreTheSame) {
  HwConfig config;
  const std::vector<ClipTriangle> tris = soup(200, 9);
  const MapTarget target{64, 64, Warp::from_k(10.0)};
  const MapReport traced = report_map(config, tris, target);
  MapReportOptions options;
  options.memory_model = false;
  const MapReport untraced = report_map(config, tris, target, options);
  EXPECT_EQ(untraced.depth.texels, traced.depth.texels);
  EXPECT_EQ(counters_json(untraced.counters), counters_json(traced.counters));
  EXPECT_TRUE(untraced.compression.empty());
  EXPECT_EQ(untraced.traffic.total_bytes(), 0u);
  EXPECT_FALSE(untraced.timing_input.memory_modelled);
  // The JSON object of the report has the parts that ran.
  const auto j = nlohmann::json::parse(map_report_json(untraced, config.timing));
  EXPECT_FALSE(j.contains("depth_traffic"));
  EXPECT_TRUE(j.contains("timing"));
  EXPECT_EQ(j["counters"]["traversal"]["texels_covered"].get<uint64_t>(),
            untraced.counters.value("traversal.texels_covered"));
}

TEST(MapReport, RefusesABadConfigurationAndTileSize) {
  HwConfig config;
  config.raster.tile_size = 48;
  const std::vector<ClipTriangle> tris = soup(4, 1);
  EXPECT_THROW(report_map(config, tris, MapTarget{16, 16, Warp::linear()}), InputError);
  MapReportOptions options;
  options.compression_tile_sizes = {5};
  EXPECT_THROW(report_map(HwConfig{}, tris, MapTarget{16, 16, Warp::linear()}, options),
               InputError);
}

TEST(RasterOptions, TracingAndCoverageAsOptionsEqualTheSetters) {
  const std::vector<ClipTriangle> tris = soup(100, 4);
  const MapTarget target{64, 48, Warp::linear()};
  ShadowMapRasterizer by_option(RasterConfig{}, target, RasterOptions{true, 8, true});
  by_option.draw(tris);
  // Set before any draw: takes effect at once, no clear() needed.
  ShadowMapRasterizer by_setter(RasterConfig{}, target);
  by_setter.set_tracing(true, 8);
  by_setter.set_coverage_counting(true);
  by_setter.draw(tris);
  ASSERT_NE(by_option.trace(), nullptr);
  ASSERT_NE(by_setter.trace(), nullptr);
  EXPECT_EQ(by_option.trace()->tile_accesses, by_setter.trace()->tile_accesses);
  EXPECT_EQ(by_option.trace()->writer, by_setter.trace()->writer);
  EXPECT_EQ(by_option.coverage_counts(), by_setter.coverage_counts());
  uint64_t covered = 0;
  for (const uint32_t c : by_option.coverage_counts()) covered += c;
  EXPECT_EQ(covered, by_option.counters().value("traversal.texels_covered"));
}

TEST(RasterOptions, SettersAfterADrawThrowUntilClear) {
  const std::vector<ClipTriangle> tris = soup(10, 5);
  ShadowMapRasterizer raster(RasterConfig{}, MapTarget{32, 32, Warp::linear()});
  raster.draw(tris);
  EXPECT_THROW(raster.set_tracing(true, 8), InputError);
  EXPECT_THROW(raster.set_coverage_counting(true), InputError);
  EXPECT_EQ(raster.trace(), nullptr);
  raster.clear();
  raster.set_tracing(true, 8);
  raster.draw(tris);
  ASSERT_NE(raster.trace(), nullptr);
  EXPECT_FALSE(raster.trace()->tile_accesses.empty());
  EXPECT_THROW(ShadowMapRasterizer(RasterConfig{}, MapTarget{32, 32, Warp::linear()},
                                   RasterOptions{true, 6, false}),
               InputError);
}

TEST(Counters, ValueReadsByPathAndRefusesAnUnknownOne) {
  const std::vector<ClipTriangle> tris = soup(50, 6);
  ShadowMapRasterizer raster(RasterConfig{}, MapTarget{32, 32, Warp::linear()});
  raster.draw(tris);
  const CounterGroup counters = raster.counters();
  const Counter* found = counters.find("setup.triangles_in");
  ASSERT_NE(found, nullptr);
  EXPECT_EQ(counters.value("setup.triangles_in"), found->value);
  EXPECT_EQ(found->value, 50u);  // every triangle of the soup reaches setup (none behind w = 0)
  EXPECT_EQ(counters.find("setup.no_such_counter"), nullptr);
  EXPECT_THROW(counters.value("setup.no_such_counter"), InputError);
  EXPECT_THROW(counters.value("no_such_group.triangles_in"), InputError);
}

TEST(CompressionReport, ModesByEnumEqualByNameAndTyposAreRefused) {
  HwConfig config;
  const MapReport r = report_map(config, soup(300, 7), MapTarget{64, 64, Warp::from_k(20.0)});
  const CompressionReport& c = r.compression[1];
  for (const DepthCompressorKind kind :
       {DepthCompressorKind::raw, DepthCompressorKind::plane_st, DepthCompressorKind::plane_sy,
        DepthCompressorKind::ddpcm, DepthCompressorKind::linear_gpu,
        DepthCompressorKind::warp_aware}) {
    EXPECT_EQ(c.ratio(kind), c.ratio(std::string(to_string(kind))));
    EXPECT_EQ(c.fraction_compressed(kind), c.fraction_compressed(std::string(to_string(kind))));
  }
  EXPECT_THROW(c.ratio("warp-aware"), InputError);
  EXPECT_THROW(c.fraction_compressed("planest"), InputError);
}

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Eq. 75: t = c0 log(1 + c1 p) with t(0) = 0 and t(1) = 1, c1 = -k / (1 + k), c0 = -1/log1p(k).
TEST(WarpFactories, FromKAndFromC1AreTheLogPsmWarp) {
  for (const double k : {1e-6, 0.5, 1.0, 20.0, 1e3, 1e9}) {
    const Warp w = Warp::from_k(k);
    EXPECT_TRUE(w.logarithmic);
    EXPECT_EQ(w.c1, -k / (1 + k));  // bit for bit the plans' LogWarp::c1
    EXPECT_DOUBLE_EQ(w.c0, -1.0 / std::log1p(k));
    // t(1) = c0 log1p(c1) = 1 up to the conditioning of log1p near c1 = -1: c1 carries half an
    // ulp of 1 (1.1e-16), which moves log1p(c1) by 1.1e-16 / (1 + c1) = 1.1e-16 (1 + k), i.e.
    // t(1) by 1.1e-16 (1 + k) / log1p(k) (hand derivation; 5e-9 at k = 1e9). Allowed: 4x that.
    const double conditioning = 4 * 1.1e-16 * (1 + k) / std::log1p(k) + 1e-15;
    EXPECT_NEAR(w.c0 * std::log1p(w.c1), 1.0, conditioning) << k;
    const Warp same = Warp::from_c1(w.c1);
    EXPECT_NEAR(same.c0, w.c0, conditioning * std::abs(w.c0)) << k;
    EXPECT_DOUBLE_EQ(same.c0 * std::log1p(same.c1), 1.0) << k;  // from_c1: t(1) = 1 exactly
  }
  // Continuity in k: neighbouring k give neighbouring warps.
  const Warp a = Warp::from_k(20.0), b = Warp::from_k(20.0 * (1 + 1e-9));
  EXPECT_NEAR(a.c0, b.c0, 1e-8 * std::abs(a.c0));
  EXPECT_NEAR(a.c1, b.c1, 1e-8);
  EXPECT_FALSE(Warp::linear().logarithmic);
  for (const double bad : {0.0, -1.0, kInf, kNaN}) EXPECT_THROW(Warp::from_k(bad), InputError);
  for (const double bad : {0.0, -1.0, 0.5, kNaN}) EXPECT_THROW(Warp::from_c1(bad), InputError);
}

}  // namespace
}  // namespace logpsm::hw
