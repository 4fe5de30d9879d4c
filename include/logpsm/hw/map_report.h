#pragma once
// The hardware report of one shadow map, made by one traced rasterization: the map, the
// counters, depth compression at the reported tile sizes, the memory model's depth traffic,
// the stored size, the timing model's cycles and what the design's rows cost. `logpsm hw`
// prints it; a program gets the same numbers from one call:
//
//   const hw::MapReport r = hw::report_map(hw::HwConfig{}, triangles, target);
//   r.counters.value("traversal.texels_covered"), r.traffic.total_bytes(), r.timing.total_cycles
#include "logpsm/hw/depth_compression.h"
#include "logpsm/hw/hw_config.h"
#include "logpsm/hw/memory_model.h"
#include "logpsm/hw/raster.h"
#include "logpsm/hw/timing.h"

#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace logpsm::hw {

struct MapReportOptions {
  // Trace the map and run the compression, memory and storage models on it. Off: the map, the
  // counters and the timing model from counters alone (no tile-cache or DRAM term).
  bool memory_model = true;
  // Depth-tile sizes of the compression table (each a power of two in [4, 16]); the memory
  // model's own tile size (compression.tile_size) is always compressed for the traffic.
  std::vector<int> compression_tile_sizes{4, 8, 16};
  bool coverage_counts = false;  // per texel: how many triangles covered it (overdraw)
  PageTable pages;               // a sparse map (RasterOptions::pages); default dense
};

struct MapReport {
  bool rasterized_log = false;  // rows from the exp unit (false for linear maps and c1 fallback)
  DepthMap depth;
  std::vector<double> row_p;  // p of every row's centre (row_p())
  CounterGroup counters;
  std::vector<uint32_t> coverage;  // options.coverage_counts only
  // Memory model only:
  std::vector<CompressionReport> compression;  // per options.compression_tile_sizes
  std::vector<uint32_t> tile_bytes;  // stored bytes per depth tile of compression.tile_size
  DepthTrafficReport traffic;
  StorageReport storage;
  int tiles_x = 0, tiles_y = 0;       // depth tiles of compression.tile_size
  std::vector<uint32_t> tile_visits;  // (triangle, tile) accesses per depth tile, row-major
  // Sparse maps only: the table's pages, the marked ones, the table's own bytes, and the raw
  // bytes of the marked pages (4 per texel, the layout of StorageReport::raw_bytes).
  uint64_t pages = 0, pages_marked = 0, page_table_bytes = 0, marked_raw_bytes = 0;
  // Always:
  TimingInput timing_input;
  TimingReport timing;
  DesignCost cost;
};

// Rasterizes `triangles` once into a map of `target` under `config` (validated first:
// InputError naming the key) and runs every model on that one rasterization.
MapReport report_map(const HwConfig& config, std::span<const ClipTriangle> triangles,
                     const MapTarget& target, const MapReportOptions& options = {});

// JSON objects of the parts, as `logpsm hw --json` writes them (docs/hardware-model.md, "The hw
// command"): counters as a tree of groups, a compression table, the depth traffic, the storage.
std::string counters_json(const CounterGroup& counters);
std::string compression_json(const CompressionReport& report);
std::string depth_traffic_json(const DepthTrafficReport& traffic);
std::string storage_json(const StorageReport& storage);
// The whole report: rasterized_logarithmically, counters, and with the memory model
// compression, depth_traffic and storage; timing and cost always.
std::string map_report_json(const MapReport& report, const TimingConfig& timing);

}  // namespace logpsm::hw
