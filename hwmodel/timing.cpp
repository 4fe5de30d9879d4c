// The timing model and the cost of going logarithmic (timing.h; docs/hardware-model.md,
// "Timing model" and "What going logarithmic costs").
#include "logpsm/hw/timing.h"

#include "hwmodel/setup.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <bit>
#include <string>

namespace logpsm::hw {
namespace {

uint64_t value(const CounterGroup& g, const char* path) {
  const Counter* c = g.find(path);
  return c != nullptr ? c->value : 0;
}

// ceil(work / per_clock) for a positive integer throughput.
uint64_t cycles_for(uint64_t work, int per_clock) {
  const uint64_t rate = uint64_t(std::max(per_clock, 1));
  return work / rate + (work % rate != 0 ? 1 : 0);
}

// Bits of a non-negative integer up to `bound` (0 -> 0).
int bits_for(uint64_t bound) {
  return bound == 0 ? 0 : int(std::bit_width(bound));
}

}  // namespace

const char* to_string(TimingUnit unit) {
  switch (unit) {
    case TimingUnit::clipper:
      return "clipper";
    case TimingUnit::setup:
      return "setup";
    case TimingUnit::binner:
      return "binner";
    case TimingUnit::traversal:
      return "traversal";
    case TimingUnit::exp_unit:
      return "exp_unit";
    case TimingUnit::depth:
      return "depth";
    case TimingUnit::tile_cache:
      return "tile_cache";
    case TimingUnit::dram:
      return "dram";
  }
  return "?";
}

const char* to_string(ExpSchedule schedule) {
  return schedule == ExpSchedule::per_map ? "per_map" : "per_bin";
}

TimingInput timing_input(const CounterGroup& c) {
  TimingInput in;
  in.map_rows = value(c, "exp_unit.row_lookups");
  in.logarithmic = in.map_rows > 0;
  in.clip_triangles = value(c, "clipper.triangles_in");
  in.setup_triangles = value(c, "setup.triangles_in");
  in.forward_logs = value(c, "setup.forward_log_evaluations");
  in.bin_entries = value(c, "binner.tile_entries");
  in.nonempty_bin_rows = value(c, "binner.nonempty_bin_rows");
  for (const char* level : {"bins", "blocks", "sub_blocks"}) {
    for (const char* kind : {"_empty", "_full", "_partial"}) {
      const std::string path = std::string("traversal.") + level + kind;
      in.classifications += value(c, path.c_str());
    }
  }
  in.classifications += value(c, "traversal.direct_sub_block") + value(c, "traversal.direct_block");
  in.texels_tested = value(c, "traversal.texels_tested");
  in.texels_covered = value(c, "traversal.texels_covered");
  in.depth_tests = value(c, "depth.tests");
  return in;
}

TimingReport map_timing(const TimingInput& in, const TimingConfig& config) {
  TimingReport r;
  r.memory_modelled = in.memory_modelled;
  const auto set = [&](TimingUnit u, uint64_t cycles) { r.cycles[size_t(u)] = cycles; };
  set(TimingUnit::clipper, cycles_for(in.clip_triangles, config.clip_triangles_per_clock));
  // Setup's triangle path and its forward-log unit (two logarithms per log triangle) run side by
  // side: the slower one sets the pace.
  set(TimingUnit::setup, std::max(cycles_for(in.setup_triangles, config.setup_triangles_per_clock),
                                  cycles_for(in.forward_logs, config.log_evaluations_per_clock)));
  set(TimingUnit::binner, cycles_for(in.bin_entries, config.bin_entries_per_clock));
  // Traversal: three pipelined stages per engine (corner tests of (triangle, block) pairs, one
  // per clock; edge tests of partial leaves and emission of covered texels, texels_per_clock
  // each); the bins are shared evenly among the engines.
  {
    const uint64_t stage =
        std::max({in.classifications, cycles_for(in.texels_tested, config.texels_per_clock),
                  cycles_for(in.texels_covered, config.texels_per_clock)});
    set(TimingUnit::traversal, cycles_for(stage, config.raster_engines));
  }
  set(TimingUnit::depth, cycles_for(in.depth_tests, config.depth_tests_per_clock));
  if (in.memory_modelled) {
    set(TimingUnit::tile_cache,
        cycles_for(in.tile_cache_accesses, config.tile_cache_accesses_per_clock));
    set(TimingUnit::dram, cycles_for(in.dram_bytes, config.dram_bytes_per_clock));
  }
  uint64_t streaming = 0;
  for (int u = 0; u < kTimingUnits; ++u) {
    if (TimingUnit(u) != TimingUnit::exp_unit) streaming = std::max(streaming, r.cycles[size_t(u)]);
  }
  if (in.logarithmic) {
    const uint64_t latency = uint64_t(std::max(config.exp_latency, 0));
    if (config.exp_schedule == ExpSchedule::per_map) {
      r.exp_evaluations = in.map_rows;
      r.serial_cycles = latency + cycles_for(in.map_rows, config.exp_evaluations_per_clock);
      set(TimingUnit::exp_unit, r.serial_cycles);
    } else {
      // The rows of the next non-empty bin are evaluated while the current one is traversed:
      // a streaming unit, whose latency fills the pipeline once.
      r.exp_evaluations = in.nonempty_bin_rows;
      const uint64_t exp = cycles_for(in.nonempty_bin_rows, config.exp_evaluations_per_clock);
      set(TimingUnit::exp_unit, exp);
      streaming = std::max(streaming, exp);
      if (in.nonempty_bin_rows > 0) r.fill_cycles = latency;
    }
  }
  r.total_cycles = r.serial_cycles + streaming + r.fill_cycles;
  for (int u = 1; u < kTimingUnits; ++u) {
    if (r.cycles[size_t(u)] > r.cycles[size_t(r.bottleneck)]) r.bottleneck = TimingUnit(u);
  }
  r.maps_per_second = r.total_cycles > 0 ? config.clock_mhz * 1e6 / double(r.total_cycles) : 0.0;
  return r;
}

TimingReport frame_timing(std::span<const TimingReport> maps, const TimingConfig& config) {
  TimingReport r;
  r.memory_modelled = !maps.empty();
  for (const TimingReport& m : maps) {
    for (int u = 0; u < kTimingUnits; ++u) r.cycles[size_t(u)] += m.cycles[size_t(u)];
    r.serial_cycles += m.serial_cycles;
    r.fill_cycles += m.fill_cycles;
    r.total_cycles += m.total_cycles;
    r.exp_evaluations += m.exp_evaluations;
    r.memory_modelled = r.memory_modelled && m.memory_modelled;
  }
  for (int u = 1; u < kTimingUnits; ++u) {
    if (r.cycles[size_t(u)] > r.cycles[size_t(r.bottleneck)]) r.bottleneck = TimingUnit(u);
  }
  r.maps_per_second = r.total_cycles > 0 ? config.clock_mhz * 1e6 / double(r.total_cycles) : 0.0;
  return r;
}

DesignCost design_cost(const RasterConfig& raster, const MapTarget& target, const CounterGroup& c) {
  DesignCost d;
  const MapLayout layout = make_map_layout(raster, target);
  d.logarithmic = layout.logarithmic;
  const int sb = layout.subtexel_bits;
  // Pw = 2^pb (log) or height 2^sb (linear): the P range of the map (setup.h, bit budget).
  const int log2_width = bits_for(uint64_t(std::max(layout.width - 1, 0)));
  const int log2_pw = layout.logarithmic ? layout.p_fraction_bits
                                         : bits_for(uint64_t(std::max(layout.height - 1, 0))) + sb;
  d.p_fraction_bits = layout.p_fraction_bits;
  d.edge_function_bits = log2_width + sb + log2_pw + 5;
  // |B| <= 3 width 2^sb, plus a sign bit; P_j in [0, Pw], unsigned.
  d.edge_coefficient_bits = bits_for(3 * (uint64_t(layout.width) << sb)) + 1;
  d.row_operand_bits = log2_pw + 1;
  d.depth_stored_bits = layout.depth_bits;
  if (d.logarithmic) {
    d.exp_table_entries = uint64_t(raster.exp.entries) + 1;
    d.exp_table_entry_bits = uint64_t(raster.exp.output_bits);
    d.row_table_entries = uint64_t(layout.height);
    d.row_table_entry_bits = uint64_t(layout.p_fraction_bits) + 1;  // p_j in [0, 1], pb bits
    d.exp_evaluations_per_map = value(c, "exp_unit.row_lookups");
    d.exp_evaluations_per_bin = value(c, "binner.nonempty_bin_rows");
  }
  d.forward_logs = value(c, "setup.forward_log_evaluations");
  d.row_evaluations = value(c, "binner.entry_rows");
  (d.logarithmic ? d.row_multiplications : d.row_additions) = 4 * d.row_evaluations;
  d.texel_additions = 3 * value(c, "traversal.texels_tested") + value(c, "depth.tests");
  return d;
}

void accumulate(DesignCost& t, const DesignCost& m) {
  t.logarithmic = t.logarithmic || m.logarithmic;
  t.exp_table_entries = std::max(t.exp_table_entries, m.exp_table_entries);
  t.exp_table_entry_bits = std::max(t.exp_table_entry_bits, m.exp_table_entry_bits);
  t.row_table_entries = std::max(t.row_table_entries, m.row_table_entries);
  t.row_table_entry_bits = std::max(t.row_table_entry_bits, m.row_table_entry_bits);
  t.p_fraction_bits = std::max(t.p_fraction_bits, m.p_fraction_bits);
  t.edge_function_bits = std::max(t.edge_function_bits, m.edge_function_bits);
  t.row_operand_bits = std::max(t.row_operand_bits, m.row_operand_bits);
  t.edge_coefficient_bits = std::max(t.edge_coefficient_bits, m.edge_coefficient_bits);
  t.depth_stored_bits = std::max(t.depth_stored_bits, m.depth_stored_bits);
  t.depth_datapath_bits = std::max(t.depth_datapath_bits, m.depth_datapath_bits);
  t.exp_evaluations_per_map += m.exp_evaluations_per_map;
  t.exp_evaluations_per_bin += m.exp_evaluations_per_bin;
  t.forward_logs += m.forward_logs;
  t.row_evaluations += m.row_evaluations;
  t.row_multiplications += m.row_multiplications;
  t.row_additions += m.row_additions;
  t.texel_additions += m.texel_additions;
}

std::string timing_json(const TimingReport& r, const TimingConfig& config) {
  nlohmann::ordered_json j;
  nlohmann::ordered_json units = nlohmann::ordered_json::object();
  for (int u = 0; u < kTimingUnits; ++u) units[to_string(TimingUnit(u))] = r.cycles[size_t(u)];
  j["cycles"] = units;
  j["bottleneck"] = to_string(r.bottleneck);
  j["serial_cycles"] = r.serial_cycles;
  j["fill_cycles"] = r.fill_cycles;
  j["total_cycles"] = r.total_cycles;
  j["maps_per_second"] = r.maps_per_second;
  j["clock_mhz"] = config.clock_mhz;
  j["exp_schedule"] = to_string(config.exp_schedule);
  j["exp_evaluations"] = r.exp_evaluations;
  j["memory_modelled"] = r.memory_modelled;
  return j.dump();
}

std::string design_cost_json(const DesignCost& d) {
  nlohmann::ordered_json j;
  j["logarithmic"] = d.logarithmic;
  j["state_bits"] = {{"exp_table",
                      {{"entries", d.exp_table_entries},
                       {"entry_bits", d.exp_table_entry_bits},
                       {"bits", d.exp_table_bits()}}},
                     {"row_table",
                      {{"entries", d.row_table_entries},
                       {"entry_bits", d.row_table_entry_bits},
                       {"bits", d.row_table_bits()}}}};
  j["datapath_bits"] = {{"p_fraction", d.p_fraction_bits},
                        {"edge_function", d.edge_function_bits},
                        {"edge_coefficient", d.edge_coefficient_bits},
                        {"row_operand", d.row_operand_bits},
                        {"depth_stored", d.depth_stored_bits},
                        {"depth_datapath", d.depth_datapath_bits}};
  j["events"] = {{"exp_evaluations_per_map", d.exp_evaluations_per_map},
                 {"exp_evaluations_per_bin", d.exp_evaluations_per_bin},
                 {"forward_log_evaluations", d.forward_logs},
                 {"row_evaluations", d.row_evaluations},
                 {"row_multiplications", d.row_multiplications},
                 {"row_additions", d.row_additions},
                 {"texel_additions", d.texel_additions}};
  return j.dump();
}

}  // namespace logpsm::hw
