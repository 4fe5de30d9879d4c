#include "logpsm/hw/map_report.h"

#include "logpsm/core/error.h"
#include "logpsm/hw/trace.h"

#include <nlohmann/json.hpp>

#include <string>

namespace logpsm::hw {

namespace {

using Json = nlohmann::ordered_json;

Json counters_tree(const CounterGroup& g) {
  Json j = Json::object();
  for (const Counter& c : g.counters) j[c.name] = c.value;
  for (const CounterGroup& child : g.children) j[child.name] = counters_tree(child);
  return j;
}

Json compression_tree(const CompressionReport& r) {
  Json j;
  j["tile"] = r.tile_size;
  j["tiles"] = r.tiles;
  j["tiles_cleared"] = r.tiles_cleared;
  j["raw_bits"] = r.raw_bits;
  for (const CompressionModeStats& m : r.modes) {
    j["modes"][m.mode] = {{"fraction_compressed", r.fraction_compressed(m.mode)},
                          {"ratio", r.ratio(m.mode)},
                          {"bits", m.bits}};
  }
  return j;
}

Json traffic_tree(const DepthTrafficReport& t) {
  return {{"replay", to_string(t.order)},
          {"traced_accesses", t.traced_accesses},
          {"tile_accesses", t.tile_accesses},
          {"hits", t.hits},
          {"misses", t.misses},
          {"fills_from_clear", t.fills_from_clear},
          {"write_backs", t.write_backs},
          {"clean_evictions", t.clean_evictions},
          {"clear_bytes", t.clear_bytes},
          {"read_bytes", t.read_bytes},
          {"write_bytes", t.write_bytes},
          {"total_bytes", t.total_bytes()},
          {"texels", t.texels},
          {"covered_texels", t.covered_texels},
          {"texels_covered", t.texels_covered},
          {"overdraw", t.overdraw()},
          {"depth_tests", t.depth_tests},
          {"depth_passes", t.depth_passes},
          {"hiz_culled_accesses", t.hiz_culled_accesses},
          {"hiz_culled_tests", t.hiz_culled_tests},
          {"hiz_accepted_accesses", t.hiz_accepted_accesses},
          {"hiz_saved_bytes", t.hiz_saved_bytes}};
}

}  // namespace

std::string counters_json(const CounterGroup& counters) {
  return counters_tree(counters).dump();
}
std::string compression_json(const CompressionReport& report) {
  return compression_tree(report).dump();
}
std::string depth_traffic_json(const DepthTrafficReport& traffic) {
  return traffic_tree(traffic).dump();
}
std::string storage_json(const StorageReport& storage) {
  return Json{{"raw_bytes", storage.raw_bytes},
              {"metadata_bytes", storage.metadata_bytes},
              {"compressed_bytes", storage.compressed_bytes}}
      .dump();
}

std::string map_report_json(const MapReport& report, const TimingConfig& timing) {
  Json j;
  j["rasterized_logarithmically"] = report.rasterized_log;
  j["counters"] = counters_tree(report.counters);
  if (!report.compression.empty()) {
    for (const CompressionReport& r : report.compression)
      j["compression"].push_back(compression_tree(r));
    j["depth_traffic"] = traffic_tree(report.traffic);
    j["storage"] = Json::parse(storage_json(report.storage));
  }
  if (report.pages > 0) {
    j["pages"] = {{"total", report.pages},
                  {"marked", report.pages_marked},
                  {"table_bytes", report.page_table_bytes},
                  {"marked_raw_bytes", report.marked_raw_bytes}};
  }
  j["timing"] = Json::parse(timing_json(report.timing, timing));
  j["cost"] = Json::parse(design_cost_json(report.cost));
  return j.dump();
}

MapReport report_map(const HwConfig& config, std::span<const ClipTriangle> triangles,
                     const MapTarget& target, const MapReportOptions& options) {
  validate(config);
  for (const int n : options.compression_tile_sizes) {
    if (n != 4 && n != 8 && n != 16)
      throw InputError("report_map: compression tile size " + std::to_string(n) +
                       " texels must be 4, 8 or 16");
  }
  MapReport r;
  const bool traced = options.memory_model;
  RasterOptions raster_options;
  raster_options.tracing = traced;
  raster_options.access_tile_size = config.compression.tile_size;
  raster_options.coverage_counts = options.coverage_counts;
  raster_options.pages = options.pages;
  ShadowMapRasterizer raster(config.raster, target, raster_options);
  raster.draw(triangles);
  r.rasterized_log = raster.rasterizes_logarithmically();
  r.counters = raster.counters();
  r.depth = raster.depth();
  r.row_p = raster.row_p();
  if (options.coverage_counts) r.coverage = raster.coverage_counts();
  if (traced) {
    const int own = config.compression.tile_size;
    for (const int n : options.compression_tile_sizes) {
      r.compression.push_back(compress_depth_map(raster, n, config.compression.compressor,
                                                 config.memory.burst_bytes,
                                                 n == own ? &r.tile_bytes : nullptr));
    }
    if (r.tile_bytes.empty()) {  // the memory model's tile size is not in the table
      compress_depth_map(raster, own, config.compression.compressor, config.memory.burst_bytes,
                         &r.tile_bytes);
    }
    const RasterTrace& trace = *raster.trace();
    r.traffic = simulate_depth_traffic(trace, depth_replay_inputs(raster, config.raster),
                                       config.compression, config.memory);
    r.tiles_x = trace.tiles_x;
    r.tiles_y = trace.tiles_y;
    r.tile_visits.assign(size_t(trace.tiles_x) * size_t(trace.tiles_y), 0);
    for (const uint32_t tile : trace.tile_accesses) ++r.tile_visits[tile];
    r.storage = map_storage(target.width, target.height, own, r.tile_bytes);
  }
  if (options.pages.sparse()) {
    r.pages = options.pages.pages();
    r.pages_marked = options.pages.marked_pages();
    r.page_table_bytes = options.pages.table_bytes();
    r.marked_raw_bytes = 4 * options.pages.marked_texels(target.width, target.height);
  }
  r.timing_input = timing_input(r.counters);
  if (traced) {
    r.timing_input.memory_modelled = true;
    r.timing_input.tile_cache_accesses = r.traffic.tile_accesses;
    r.timing_input.dram_bytes = r.traffic.total_bytes();
  }
  r.timing = map_timing(r.timing_input, config.timing);
  r.cost = design_cost(config.raster, target, r.counters);
  return r;
}

}  // namespace logpsm::hw
