// The timing model and the cost of going logarithmic (include/logpsm/hw/timing.h). Expected cycles
// are derived by hand in the comments from the scene's geometry and the model's formulas
// (docs/hardware-model.md, "Timing model"): per unit ceil(work / throughput), traversal the
// slowest of its three stages shared by the engines, total = serial + max + fill.
#include "logpsm/hw/timing.h"

#include "log_warp.h"
#include "logpsm/hw/exp_unit.h"
#include "logpsm/hw/hw_config.h"
#include "logpsm/hw/raster.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

namespace logpsm::hw {
namespace {

using test_warps::log_warp;

// The quad [0, 1]^2 in (s, p) as two triangles sharing the diagonal: it covers every texel of
// the map exactly once (the top-left rule gives each texel centre on the diagonal to one side),
// linear or log, since p in [0, 1] is t in [0, 1].
std::vector<ClipTriangle> full_map_quad(int copies = 1) {
  std::vector<ClipTriangle> out;
  for (int n = 0; n < copies; ++n) {
    out.push_back({{{0, 0, 0.5, 1}, {1, 0, 0.5, 1}, {1, 1, 0.5, 1}}});
    out.push_back({{{0, 0, 0.5, 1}, {1, 1, 0.5, 1}, {0, 1, 0.5, 1}}});
  }
  return out;
}

struct Drawn {
  CounterGroup counters;
  DepthMap depth;
};
Drawn draw(const MapTarget& target, const std::vector<ClipTriangle>& tris,
           const RasterConfig& config = RasterConfig{}) {
  ShadowMapRasterizer raster(config, target);
  raster.draw(tris);
  return {raster.counters(), raster.depth()};
}

uint64_t at(const CounterGroup& g, const char* path) {
  const Counter* c = g.find(path);
  EXPECT_NE(c, nullptr) << path;
  return c != nullptr ? c->value : 0;
}

TEST(TimingModel, FullMapQuadOnALinearMapByHand) {
  // 128 x 128 linear map, bins of 64, blocks 16, sub-blocks 4.
  const MapTarget target{128, 128, Warp{}};
  const Drawn d = draw(target, full_map_quad());
  const TimingInput in = timing_input(d.counters);
  // Hand counts: 2 triangles; each box is the whole map, 2 x 2 bins: 8 entries, and 128 rows in
  // each of 2 bin columns: 512 entry rows; every texel covered once: 16384.
  EXPECT_FALSE(in.logarithmic);
  EXPECT_EQ(in.clip_triangles, 2u);
  EXPECT_EQ(in.setup_triangles, 2u);
  EXPECT_EQ(in.bin_entries, 8u);
  EXPECT_EQ(at(d.counters, "binner.entry_rows"), 512u);
  EXPECT_EQ(at(d.counters, "binner.nonempty_bins"), 4u);
  EXPECT_EQ(at(d.counters, "binner.nonempty_bin_rows"), 256u);
  EXPECT_EQ(in.texels_covered, 16384u);
  EXPECT_EQ(in.depth_tests, 16384u);
  EXPECT_EQ(in.forward_logs, 0u);
  // Per triangle: its 4 bin entries are classified (2 partial on the diagonal, 1 full, 1
  // empty); a partial bin's 16 blocks (4 partial on the diagonal), a partial block's 16
  // sub-blocks (4 partial), whose 16 texels are tested: 4 + 2 * 16 + 2 * 4 * 16 = 164
  // classifications and 2 * 4 * 4 * 16 = 512 tested texels.
  EXPECT_EQ(in.classifications, 2u * 164u);
  EXPECT_EQ(in.texels_tested, 2u * 512u);

  const TimingConfig config;  // defaults: 4 engines of 16 texels, depth 128 per clock
  const TimingReport r = map_timing(in, config);
  EXPECT_EQ(r.unit(TimingUnit::clipper), 1u);  // ceil(2 / 4)
  EXPECT_EQ(r.unit(TimingUnit::setup), 1u);    // ceil(2 / 4)
  EXPECT_EQ(r.unit(TimingUnit::binner), 2u);   // 8 / 4
  // max(328 corner tests, 1024 / 16 tested, 16384 / 16 covered) / 4 engines = 1024 / 4.
  EXPECT_EQ(r.unit(TimingUnit::traversal), 256u);
  EXPECT_EQ(r.unit(TimingUnit::depth), 128u);   // 16384 / 128
  EXPECT_EQ(r.unit(TimingUnit::exp_unit), 0u);  // linear rows: no exp unit
  EXPECT_EQ(r.unit(TimingUnit::tile_cache), 0u);
  EXPECT_EQ(r.unit(TimingUnit::dram), 0u);
  EXPECT_FALSE(r.memory_modelled);
  EXPECT_EQ(r.total_cycles, 256u);
  EXPECT_EQ(r.bottleneck, TimingUnit::traversal);
  EXPECT_DOUBLE_EQ(r.maps_per_second, 1e9 / 256.0);  // 1000 MHz

  // Halving the depth unit's rate to 8 per clock makes it the bottleneck: 16384 / 8 = 2048.
  TimingConfig slow_depth;
  slow_depth.depth_tests_per_clock = 8;
  const TimingReport s = map_timing(in, slow_depth);
  EXPECT_EQ(s.bottleneck, TimingUnit::depth);
  EXPECT_EQ(s.total_cycles, 2048u);

  // With the memory model's numbers: 1000 accesses at 4 per clock, 64000 bytes at 128 per clock.
  TimingInput with_memory = in;
  with_memory.memory_modelled = true;
  with_memory.tile_cache_accesses = 1000;
  with_memory.dram_bytes = 64000;
  const TimingReport m = map_timing(with_memory, config);
  EXPECT_EQ(m.unit(TimingUnit::tile_cache), 250u);
  EXPECT_EQ(m.unit(TimingUnit::dram), 500u);
  EXPECT_EQ(m.bottleneck, TimingUnit::dram);
  EXPECT_EQ(m.total_cycles, 500u);
}

TEST(TimingModel, OneTriangleCoveringKBlocks) {
  // A right triangle with legs along a 64 x 16 block row of a 128 x 128 linear map (s in
  // [0, 64/128], p in [0, 16/128]): its box is 64 columns x 16 rows, one bin, k = 4 blocks of
  // 16 x 16. Hand counts: 1 bin entry (partial), 4 blocks classified; the hypotenuse crosses all
  // four blocks (p = 16/128 (1 - 2 s)... from (0, 16) to (64, 0) in texels: 4 texels of p per 16
  // of s), so each block is partial and refined into its 16 sub-blocks.
  const MapTarget target{128, 128, Warp{}};
  const std::vector<ClipTriangle> tri = {
      {{{0, 0, 0.5, 1}, {64.0 / 128, 0, 0.5, 1}, {0, 16.0 / 128, 0.5, 1}}}};
  const Drawn d = draw(target, tri);
  const TimingInput in = timing_input(d.counters);
  EXPECT_EQ(in.bin_entries, 1u);
  EXPECT_EQ(at(d.counters, "traversal.bins_partial"), 1u);
  const uint64_t blocks = at(d.counters, "traversal.blocks_empty") +
                          at(d.counters, "traversal.blocks_full") +
                          at(d.counters, "traversal.blocks_partial");
  EXPECT_EQ(blocks, 4u);  // k = 4
  EXPECT_EQ(at(d.counters, "traversal.blocks_partial"), 4u);
  const uint64_t sub_blocks = at(d.counters, "traversal.sub_blocks_empty") +
                              at(d.counters, "traversal.sub_blocks_full") +
                              at(d.counters, "traversal.sub_blocks_partial");
  EXPECT_EQ(sub_blocks, 4u * 16u);
  // 1 + 4 + 64 corner tests; the covered texels are half the box, about 512: the corner tests
  // (69) outweigh covered / 16 (32) and tested / 16; with one engine traversal takes 69 cycles.
  EXPECT_EQ(in.classifications, 69u);
  TimingConfig one_engine;
  one_engine.raster_engines = 1;
  const TimingReport r = map_timing(in, one_engine);
  ASSERT_LT(in.texels_covered, 16u * 69u);
  ASSERT_LT(in.texels_tested, 16u * 69u);
  EXPECT_EQ(r.unit(TimingUnit::traversal), 69u);
  EXPECT_EQ(r.bottleneck, TimingUnit::traversal);
  EXPECT_EQ(r.total_cycles, 69u);
  // Four engines: ceil(69 / 4) = 18.
  EXPECT_EQ(map_timing(in, TimingConfig{}).unit(TimingUnit::traversal), 18u);
}

TEST(TimingModel, NIdenticalTrianglesScaleEveryStreamingUnit) {
  const MapTarget target{128, 128, log_warp(100)};
  const std::vector<ClipTriangle> one = {
      {{{0.1, 0.05, 0.3, 1}, {0.9, 0.2, 0.6, 1}, {0.4, 0.8, 0.5, 1}}}};
  std::vector<ClipTriangle> many;
  constexpr uint64_t kN = 12;
  for (uint64_t n = 0; n < kN; ++n) many.push_back(one.front());
  const TimingInput a = timing_input(draw(target, one).counters);
  const TimingInput b = timing_input(draw(target, many).counters);
  ASSERT_TRUE(a.logarithmic);
  // Each copy repeats every event; the map's rows and its non-empty bins stay the same.
  EXPECT_EQ(b.clip_triangles, kN * a.clip_triangles);
  EXPECT_EQ(b.setup_triangles, kN * a.setup_triangles);
  EXPECT_EQ(b.forward_logs, kN * a.forward_logs);
  EXPECT_EQ(a.forward_logs, 2u);  // two ends of one P box
  EXPECT_EQ(b.bin_entries, kN * a.bin_entries);
  EXPECT_EQ(b.classifications, kN * a.classifications);
  EXPECT_EQ(b.texels_tested, kN * a.texels_tested);
  EXPECT_EQ(b.texels_covered, kN * a.texels_covered);
  EXPECT_EQ(b.depth_tests, kN * a.depth_tests);
  EXPECT_EQ(b.map_rows, a.map_rows);
  EXPECT_EQ(a.map_rows, 128u);
  EXPECT_EQ(b.nonempty_bin_rows, a.nonempty_bin_rows);
  // One engine, a rate of 1 everywhere: each streaming unit's cycles are its work, so the N
  // copies take N times the cycles of one; the per_map row table (8 + 128 cycles) does not grow.
  TimingConfig unit_rates;
  unit_rates.raster_engines = 1;
  unit_rates.texels_per_clock = 1;
  unit_rates.clip_triangles_per_clock = 1;
  unit_rates.setup_triangles_per_clock = 1;
  unit_rates.log_evaluations_per_clock = 1;
  unit_rates.bin_entries_per_clock = 1;
  unit_rates.depth_tests_per_clock = 1;
  const TimingReport ra = map_timing(a, unit_rates), rb = map_timing(b, unit_rates);
  for (const TimingUnit u : {TimingUnit::clipper, TimingUnit::setup, TimingUnit::binner,
                             TimingUnit::traversal, TimingUnit::depth}) {
    EXPECT_EQ(rb.unit(u), kN * ra.unit(u)) << to_string(u);
  }
  EXPECT_EQ(ra.serial_cycles, 8u + 128u);
  EXPECT_EQ(rb.serial_cycles, ra.serial_cycles);
  EXPECT_EQ(rb.unit(TimingUnit::exp_unit), ra.unit(TimingUnit::exp_unit));
  EXPECT_EQ(rb.total_cycles - rb.serial_cycles, kN * (ra.total_cycles - ra.serial_cycles));
}

TEST(TimingModel, BottleneckSwitchesFromThePerBinExpUnitToTraversal) {
  // A 128 x 128 log map, the full-map quad drawn N times, 8 engines, exp_schedule = per_bin.
  // Hand derivation: every bin is non-empty, 2 bin columns x 128 rows = 256 exp evaluations at 1
  // per clock: 256 cycles whatever N. Traversal: each copy covers 16384 texels, 16384 / 16 =
  // 1024 stage cycles (more than its corner tests and tested texels / 16, checked below), / 8
  // engines = 128 N cycles. So the exp unit is the bottleneck at N = 1 (256 > 128), the two tie
  // at N = 2 (the tie goes to traversal, first in pipeline order), traversal leads from N = 3.
  const MapTarget target{128, 128, log_warp(100)};
  TimingConfig config;
  config.raster_engines = 8;
  config.exp_schedule = ExpSchedule::per_bin;
  for (int n = 1; n <= 4; ++n) {
    const Drawn d = draw(target, full_map_quad(n));
    const TimingInput in = timing_input(d.counters);
    const uint64_t copies = uint64_t(n);
    ASSERT_TRUE(in.logarithmic);
    ASSERT_EQ(in.texels_covered, 16384u * copies);
    ASSERT_LT(in.classifications, 1024u * copies);
    ASSERT_LT(in.texels_tested, 16384u * copies);
    EXPECT_EQ(in.nonempty_bin_rows, 256u);
    const TimingReport r = map_timing(in, config);
    EXPECT_EQ(r.unit(TimingUnit::exp_unit), 256u);
    EXPECT_EQ(r.exp_evaluations, 256u);
    EXPECT_EQ(r.unit(TimingUnit::traversal), 128u * copies);
    // The depth unit: 16384 N / 128 = 128 N, behind traversal on the tie by pipeline order.
    EXPECT_EQ(r.unit(TimingUnit::depth), 128u * copies);
    EXPECT_EQ(r.bottleneck, n == 1 ? TimingUnit::exp_unit : TimingUnit::traversal) << n;
    // total = max(256, 128 N) + the exp latency (8) filling the pipeline once.
    EXPECT_EQ(r.total_cycles, std::max<uint64_t>(256, 128 * copies) + 8) << n;
    EXPECT_EQ(r.serial_cycles, 0u);
    // per_map: 8 + 128 rows before the streaming units, exp never overlapped.
    TimingConfig per_map = config;
    per_map.exp_schedule = ExpSchedule::per_map;
    const TimingReport p = map_timing(in, per_map);
    EXPECT_EQ(p.unit(TimingUnit::exp_unit), 136u);
    EXPECT_EQ(p.total_cycles, 136u + 128u * copies) << n;
  }
}

TEST(TimingModel, ManySmallTrianglesMakeThePerBinExpUnitTheBottleneck) {
  // One small triangle in each of the 4 bins of a 128 x 128 log map: per_bin evaluates 4 bins x
  // 64 rows = 256 rows; traversal has 4 bin entries of a few texels (a handful of cycles).
  const MapTarget target{128, 128, log_warp(100)};
  std::vector<ClipTriangle> tris;
  for (const double s0 : {0.2, 0.7})
    for (const double t0 : {0.2, 0.7}) {
      // A triangle of a few texels in each bin: 4 columns (0.03 of s) by 4 rows (0.03 of t, the
      // P extent W^-1(t0 + 0.03) - W^-1(t0)), so it holds texel centres.
      const double p0 = exact_inverse_warp(target.warp, t0);
      const double p1 = exact_inverse_warp(target.warp, t0 + 0.03);
      tris.push_back({{{s0, p0, 0.5, 1}, {s0 + 0.03, p0, 0.5, 1}, {s0, p1, 0.5, 1}}});
    }
  const Drawn d = draw(target, tris);
  const TimingInput in = timing_input(d.counters);
  EXPECT_EQ(at(d.counters, "binner.nonempty_bins"), 4u);
  EXPECT_EQ(in.nonempty_bin_rows, 256u);
  TimingConfig config;
  config.exp_schedule = ExpSchedule::per_bin;
  const TimingReport r = map_timing(in, config);
  EXPECT_EQ(r.unit(TimingUnit::exp_unit), 256u);
  EXPECT_LT(r.unit(TimingUnit::traversal), 256u);
  EXPECT_EQ(r.bottleneck, TimingUnit::exp_unit);
  // The same triangles on the linear map: no exp unit; the slowest streaming unit sets the pace.
  const TimingReport lin =
      map_timing(timing_input(draw(MapTarget{128, 128, Warp{}}, tris).counters), config);
  EXPECT_EQ(lin.unit(TimingUnit::exp_unit), 0u);
  EXPECT_NE(lin.bottleneck, TimingUnit::exp_unit);
}

TEST(TimingModel, FrameSumsItsMapsAndNamesTheLargestUnit) {
  TimingReport a, b;
  a.cycles[size_t(TimingUnit::traversal)] = 100;
  a.cycles[size_t(TimingUnit::depth)] = 60;
  a.total_cycles = 100;
  b.cycles[size_t(TimingUnit::traversal)] = 10;
  b.cycles[size_t(TimingUnit::depth)] = 70;
  b.total_cycles = 70;
  const TimingReport maps[] = {a, b};
  TimingConfig config;
  config.clock_mhz = 500;
  const TimingReport f = frame_timing(maps, config);
  EXPECT_EQ(f.total_cycles, 170u);
  EXPECT_EQ(f.unit(TimingUnit::traversal), 110u);
  EXPECT_EQ(f.unit(TimingUnit::depth), 130u);
  EXPECT_EQ(f.bottleneck, TimingUnit::depth);  // 130 > 110 summed, though a's was traversal
  EXPECT_DOUBLE_EQ(f.maps_per_second, 500e6 / 170.0);
  // No work: 0 maps per second, never a division by zero.
  EXPECT_EQ(map_timing(TimingInput{}, config).maps_per_second, 0.0);
}

TEST(TimingModel, CountersForTimingNeverChangeTheMap) {
  // The binner's new counters are kept on the counted path; the functional path (counters off)
  // must give the same map, and the timing model reads counters only.
  const MapTarget target{256, 192, log_warp(300)};
  std::vector<ClipTriangle> tris = full_map_quad();
  tris.push_back({{{0.1, 0.05, 0.3, 1}, {0.9, 0.2, 0.2, 1}, {0.4, 0.8, 0.1, 1}}});
  RasterConfig off;
  off.count_events = false;
  const Drawn counted = draw(target, tris), functional = draw(target, tris, off);
  EXPECT_EQ(counted.depth.texels, functional.depth.texels);
  EXPECT_GT(at(counted.counters, "binner.nonempty_bins"), 0u);
  EXPECT_EQ(at(functional.counters, "binner.nonempty_bins"), 0u);  // model bins only
  EXPECT_EQ(at(functional.counters, "binner.entry_rows"),
            at(counted.counters, "binner.entry_rows"));
  EXPECT_EQ(at(functional.counters, "setup.forward_log_evaluations"),
            at(counted.counters, "setup.forward_log_evaluations"));
}

TEST(DesignCost, StateAndWidthsOfALogAndALinearMapByHand) {
  const MapTarget log_target{128, 128, log_warp(100)};
  const MapTarget lin_target{128, 128, Warp{}};
  const RasterConfig config;  // table_lerp, N = 256, F = 24, sb = 8, depth 24
  const DesignCost log =
      design_cost(config, log_target, draw(log_target, full_map_quad()).counters);
  const DesignCost lin =
      design_cost(config, lin_target, draw(lin_target, full_map_quad()).counters);
  ShadowMapRasterizer probe(config, log_target);
  const int pb = probe.p_fraction_bits();
  EXPECT_TRUE(log.logarithmic);
  EXPECT_EQ(log.exp_table_bits(), 257u * 24u);  // N + 1 entries of F bits
  EXPECT_EQ(log.row_table_bits(), 128u * uint64_t(pb + 1));
  EXPECT_EQ(log.p_fraction_bits, pb);
  // ceil(log2 128) + sb + log2(Pw) + 5: log Pw = 2^pb, linear Pw = 128 2^8.
  EXPECT_EQ(log.edge_function_bits, 7 + 8 + pb + 5);
  EXPECT_EQ(lin.edge_function_bits, 7 + 8 + (7 + 8) + 5);
  // |B| <= 3 * 128 * 2^8 = 98304 < 2^17, plus the sign.
  EXPECT_EQ(log.edge_coefficient_bits, 18);
  EXPECT_EQ(log.row_operand_bits, pb + 1);
  EXPECT_EQ(log.depth_stored_bits, 24);
  EXPECT_FALSE(lin.logarithmic);
  EXPECT_EQ(lin.exp_table_bits(), 0u);
  EXPECT_EQ(lin.row_table_bits(), 0u);
  // Events: 128 rows once per map, 256 rows of the 4 non-empty bins, two logs per triangle;
  // 512 entry rows (FullMapQuad...), 4 products per log row against 4 additions per linear row.
  EXPECT_EQ(log.exp_evaluations_per_map, 128u);
  EXPECT_EQ(log.exp_evaluations_per_bin, 256u);
  EXPECT_EQ(log.forward_logs, 4u);
  EXPECT_EQ(log.row_evaluations, 512u);
  EXPECT_EQ(log.row_multiplications, 4u * 512u);
  EXPECT_EQ(log.row_additions, 0u);
  EXPECT_EQ(lin.row_multiplications, 0u);
  EXPECT_EQ(lin.row_additions, 4u * 512u);
  EXPECT_EQ(lin.exp_evaluations_per_map, 0u);
  EXPECT_EQ(lin.forward_logs, 0u);
}

TEST(TimingConfigKeys, OutOfRangeValuesNameTheKeyAndUnit) {
  const auto refused = [](const std::string& key, const std::string& value) {
    HwConfig c;
    try {
      set_hw_config(c, key, value);
      validate(c);
    } catch (const HwConfigError& e) {
      return std::string(e.what());
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(refused("timing.raster_engines", "0"),
            "hw config: timing.raster_engines = 0 engines: must be in [1, 256]");
  EXPECT_EQ(refused("timing.clock_mhz", "0"),
            "hw config: timing.clock_mhz = 0 MHz: must be in (0, 10^5]");
  EXPECT_EQ(refused("timing.texels_per_clock", "70000"),
            "hw config: timing.texels_per_clock = 70000 texels/clock: must be in [1, 2^16]");
  EXPECT_NE(refused("timing.exp_schedule", "per_row").find("expected per_map or per_bin"),
            std::string::npos);
  EXPECT_EQ(refused("timing.exp_schedule", "per_bin"), "");
  HwConfig c;
  set_hw_config(c, "timing.exp_schedule", "per_bin");
  EXPECT_EQ(c.timing.exp_schedule, ExpSchedule::per_bin);
  EXPECT_EQ(get_hw_config(c, "timing.exp_schedule"), "per_bin");
  EXPECT_EQ(get_hw_config(HwConfig{}, "timing.clock_mhz"), "1000");
}

}  // namespace
}  // namespace logpsm::hw
