#pragma once
// The timing model (docs/hardware-model.md, "Timing model"): an analytic throughput model of
// the simulated units, kept apart from the functional model. It turns the counters a
// rasterization produced (counters.h) and, when a memory model ran, its tile-cache accesses and
// DRAM bytes into cycles per unit, the bottleneck unit, total cycles and maps per second at a
// clock. It is a pure function of its inputs and a TimingConfig: any memory model (the
// trace-replay one of memory_model.h or another) can feed it through TimingInput.
//
// Also here: what going logarithmic costs (DesignCost), counted per map: exp-unit evaluations
// under each schedule, forward logarithms in setup, per-row edge products against per-texel
// additions, and an area proxy (bits of state and datapath widths) for the log and the linear
// design side by side.
#include "logpsm/hw/counters.h"
#include "logpsm/hw/raster.h"

#include <array>
#include <cstdint>
#include <span>
#include <string>

namespace logpsm::hw {

// When the exp unit evaluates rows: once per map at clear() (the row table the model builds), or
// on the fly, the rows of each non-empty bin as the bin enters traversal (a small precomputed
// table of g(f) in both cases, exp_unit.h).
enum class ExpSchedule { per_map, per_bin };

// Throughputs per clock of each unit (timing.* keys, hw_config.cpp; the defaults and where they
// come from are in docs/hardware-model.md, "Timing model").
struct TimingConfig {
  double clock_mhz = 1000.0;
  int raster_engines = 4;             // traversal engines, bins shared evenly among them
  int texels_per_clock = 16;          // per engine: texels edge-tested or emitted per clock
  int clip_triangles_per_clock = 4;   // clipper (and vertex fetch)
  int setup_triangles_per_clock = 4;  // edge and depth set-up
  int log_evaluations_per_clock = 8;  // forward logarithms of setup's texel boxes (log maps)
  int bin_entries_per_clock = 4;      // binner: (triangle, bin) list entries written
  int exp_evaluations_per_clock = 1;  // exp unit, pipelined
  int exp_latency = 8;                // cycles from a row's t to its p_j
  ExpSchedule exp_schedule = ExpSchedule::per_map;
  int depth_tests_per_clock = 128;        // depth unit
  int tile_cache_accesses_per_clock = 4;  // (triangle, depth tile) accesses
  int dram_bytes_per_clock = 128;         // DRAM bandwidth at clock_mhz
};

// The units of the timing model, in pipeline order (the order also breaks ties for the
// bottleneck).
enum class TimingUnit { clipper, setup, binner, traversal, exp_unit, depth, tile_cache, dram };
inline constexpr int kTimingUnits = 8;
const char* to_string(TimingUnit unit);
const char* to_string(ExpSchedule schedule);

// The work of one map, in events. timing_input() reads it from a map's counters; the memory
// fields come from a memory model when one ran (memory_modelled), else stay 0.
struct TimingInput {
  bool logarithmic = false;          // rows from the exp unit (exp_unit.row_lookups > 0)
  uint64_t map_rows = 0;             // exp_unit.row_lookups: the per_map schedule's evaluations
  uint64_t clip_triangles = 0;       // clipper.triangles_in
  uint64_t setup_triangles = 0;      // setup.triangles_in
  uint64_t forward_logs = 0;         // setup.forward_log_evaluations
  uint64_t bin_entries = 0;          // binner.tile_entries
  uint64_t nonempty_bin_rows = 0;    // binner.nonempty_bin_rows: the per_bin schedule's
  uint64_t classifications = 0;      // (triangle, block) corner tests at every level + direct
  uint64_t texels_tested = 0;        // traversal.texels_tested
  uint64_t texels_covered = 0;       // traversal.texels_covered
  uint64_t depth_tests = 0;          // depth.tests
  bool memory_modelled = false;      // tile_cache_accesses and dram_bytes are given
  uint64_t tile_cache_accesses = 0;  // (triangle, depth tile) touches
  uint64_t dram_bytes = 0;           // depth traffic of the map (clear, fills, write-backs)
};
TimingInput timing_input(const CounterGroup& map_counters);

struct TimingReport {
  std::array<uint64_t, kTimingUnits> cycles{};  // per unit (0 for a unit without work)
  // The per_map row table is built before the first texel box (setup's box search reads it):
  // its cycles (exp latency included) run before the streaming units. 0 under per_bin.
  uint64_t serial_cycles = 0;
  uint64_t fill_cycles = 0;   // pipeline fill counted: the exp latency under per_bin
  uint64_t total_cycles = 0;  // serial + max over the streaming units + fill
  TimingUnit bottleneck = TimingUnit::clipper;  // the unit with the most cycles
  double maps_per_second = 0;                   // clock / total (0 for a map without work)
  bool memory_modelled = false;
  uint64_t exp_evaluations = 0;  // under the configured schedule
  uint64_t unit(TimingUnit u) const { return cycles[size_t(u)]; }
};

// One map: per unit ceil(work / throughput) (traversal: the slowest of its three stages,
// shared by the engines), total = serial + max + fill.
TimingReport map_timing(const TimingInput& input, const TimingConfig& config);
// A frame's maps, rasterized one after the other: cycles per unit and totals summed, the
// bottleneck the unit with the most summed cycles, maps_per_second the frame's rate (all its
// maps) at the clock.
TimingReport frame_timing(std::span<const TimingReport> maps, const TimingConfig& config);

// What one design (log or linear rows) of one map costs beyond what both share: counted events
// and an area proxy in bits (docs/hardware-model.md, "What going logarithmic costs").
struct DesignCost {
  bool logarithmic = false;
  // State.
  uint64_t exp_table_entries = 0, exp_table_entry_bits = 0;  // N + 1 entries of F bits
  uint64_t row_table_entries = 0, row_table_entry_bits = 0;  // rows x (pb + 1) bits
  uint64_t exp_table_bits() const { return exp_table_entries * exp_table_entry_bits; }
  uint64_t row_table_bits() const { return row_table_entries * row_table_entry_bits; }
  // Datapath widths (the bit budget of setup.h and docs/hardware-model.md).
  int p_fraction_bits = 0;        // P grid: pb (log, in map units) or sb (linear, row units)
  int edge_function_bits = 0;     // ceil(log2 width) + sb + log2(Pw) + 5: E = A S + B P + C
  int row_operand_bits = 0;       // P_j operand of a row's products (log) or step (linear)
  int edge_coefficient_bits = 0;  // B = dS, |B| <= 3 width 2^sb, signed
  int depth_stored_bits = 0;      // depth.bits
  int depth_datapath_bits = 64;   // Z with 46 - depth_bits guard bits, modulo 2^64
  // Events (from the map's counters).
  uint64_t exp_evaluations_per_map = 0;  // rows (log maps)
  uint64_t exp_evaluations_per_bin = 0;  // rows of the non-empty bins (log maps)
  uint64_t forward_logs = 0;             // setup.forward_log_evaluations
  uint64_t row_evaluations = 0;          // binner.entry_rows: rows of the bin entries' rectangles
  // Per row evaluation: log rows are arbitrary, so 3 edge products B_k P_j and one 128-bit
  // depth product QP P_j; linear rows are evenly spaced, so 4 additions step from the last row.
  uint64_t row_multiplications = 0, row_additions = 0;
  // Per texel, the same in both designs: 3 edge additions per tested texel, 1 depth addition per
  // covered texel.
  uint64_t texel_additions = 0;
};
DesignCost design_cost(const RasterConfig& raster, const MapTarget& target,
                       const CounterGroup& map_counters);
// Two maps of a frame, rasterized one after the other: events add up; state and widths are the
// larger of the two (one exp table, one row-table buffer rebuilt per map).
void accumulate(DesignCost& total, const DesignCost& map);

// JSON object texts (for report.json and `logpsm hw --json`): the timing report (cycles per
// unit, bottleneck, total_cycles, maps_per_second, the schedule and clock) and a design's cost.
std::string timing_json(const TimingReport& report, const TimingConfig& config);
std::string design_cost_json(const DesignCost& cost);

}  // namespace logpsm::hw
