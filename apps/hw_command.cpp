// `logpsm hw` and `logpsm hw sweep` (hw_command.h).
//
// The linear comparison runs the same plan (the same M_s and resolutions per partition) with the
// warp disabled: for a LogP plan that is exactly the P plan's map, so the two columns differ
// only in how rows are placed, which is what the hardware is asked to absorb.
#include "hw_command.h"
#include "memory_limit.h"

#include "logpsm/core/error.h"
#include "logpsm/core/schema.h"
#include "logpsm/hw/depth_compression.h"
#include "logpsm/hw/map_report.h"
#include "logpsm/hw/memory_model.h"
#include "logpsm/hw/raster.h"
#include "logpsm/hw/timing.h"
#include "logpsm/hw/trace.h"
#include "logpsm/io/atomic_file.h"
#include "logpsm/io/exr.h"
#include "logpsm/param/plan.h"
#include "logpsm/render/frame.h"
#include "logpsm/render/report.h"
#include "logpsm/truth/ray_caster.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace logpsm::app {
namespace {

using Json = nlohmann::ordered_json;
constexpr int kReportedTiles[] = {4, 8, 16};

struct MapRun {
  bool rasterized_log = false;
  hw::CounterGroup counters;
  std::vector<hw::CompressionReport> compression;  // per kReportedTiles
  std::vector<uint32_t> tile_bytes;                // at config.compression.tile_size
  hw::DepthTrafficReport traffic;
  hw::StorageReport storage;
  double raster_seconds = 0;
  hw::DepthMap depth;
  std::vector<uint32_t> coverage;
  std::vector<double> row_p;
  // Per depth tile (depth.tile texels, row-major, tiles_x x tiles_y): (triangle, tile) visits
  // of the depth unit, from the trace's access stream (memory model runs only).
  std::vector<uint32_t> tile_visits;
  int tiles_x = 0, tiles_y = 0;
  // The timing model (include/logpsm/hw/timing.h) on this map's counters and, with the memory
  // model, its tile-cache accesses and DRAM bytes; and what this design's rows cost.
  hw::TimingInput timing_input;
  hw::TimingReport timing;
  hw::DesignCost cost;
};

// The raster time of an untraced draw (host seconds), then the hardware report of one traced
// rasterization (hw::report_map); the two maps are identical by construction.
MapRun run_map(const hw::HwConfig& config, std::span<const hw::ClipTriangle> tris,
               const hw::MapTarget& target, bool memory_model) {
  MapRun run;
  {
    hw::ShadowMapRasterizer raster(config.raster, target);
    const auto start = std::chrono::steady_clock::now();
    raster.draw(tris);
    run.raster_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  hw::MapReportOptions options;
  options.memory_model = memory_model;
  options.compression_tile_sizes.assign(std::begin(kReportedTiles), std::end(kReportedTiles));
  options.coverage_counts = true;
  hw::MapReport report = hw::report_map(config, tris, target, options);
  run.rasterized_log = report.rasterized_log;
  run.counters = std::move(report.counters);
  run.depth = std::move(report.depth);
  run.coverage = std::move(report.coverage);
  run.row_p = std::move(report.row_p);
  run.compression = std::move(report.compression);
  run.tile_bytes = std::move(report.tile_bytes);
  run.traffic = report.traffic;
  run.storage = report.storage;
  run.tile_visits = std::move(report.tile_visits);
  run.tiles_x = report.tiles_x;
  run.tiles_y = report.tiles_y;
  run.timing_input = report.timing_input;
  run.timing = report.timing;
  run.cost = report.cost;
  return run;
}

Json counters_object(const hw::CounterGroup& g) {
  return Json::parse(hw::counters_json(g));
}
Json compression_object(const hw::CompressionReport& r) {
  return Json::parse(hw::compression_json(r));
}
Json traffic_object(const hw::DepthTrafficReport& t) {
  return Json::parse(hw::depth_traffic_json(t));
}

Json map_json(const MapRun& run, const hw::TimingConfig& timing_config) {
  Json j;
  j["rasterized_logarithmically"] = run.rasterized_log;
  j["raster_seconds"] = run.raster_seconds;
  j["counters"] = counters_object(run.counters);
  for (const hw::CompressionReport& r : run.compression)
    j["compression"].push_back(compression_object(r));
  j["depth_traffic"] = traffic_object(run.traffic);
  j["storage"] = Json::parse(hw::storage_json(run.storage));
  j["timing"] = Json::parse(hw::timing_json(run.timing, timing_config));
  j["cost"] = Json::parse(hw::design_cost_json(run.cost));
  return j;
}

uint64_t counter(const hw::CounterGroup& g, const char* path) {
  const hw::Counter* c = g.find(path);
  return c != nullptr ? c->value : 0;
}

struct Side {  // one column of the report: linear or log, summed over partitions
  hw::CounterGroup counters;
  std::vector<hw::CompressionReport> compression;
  hw::DepthTrafficReport traffic;
  hw::StorageReport storage;
  hw::TextureCacheReport texture;
  double raster_seconds = 0;
  std::vector<hw::TimingInput> timing_inputs;  // per partition, in order
  std::vector<hw::TimingReport> map_timings;
  hw::DesignCost cost;
  void add(const MapRun& run) {
    counters.accumulate(run.counters);
    timing_inputs.push_back(run.timing_input);
    map_timings.push_back(run.timing);
    hw::accumulate(cost, run.cost);
    if (compression.empty()) {
      compression = run.compression;
    } else {
      for (size_t k = 0; k < compression.size(); ++k) {
        hw::CompressionReport& a = compression[k];
        const hw::CompressionReport& b = run.compression[k];
        a.tiles += b.tiles;
        a.tiles_cleared += b.tiles_cleared;
        a.raw_bits += b.raw_bits;
        for (size_t m = 0; m < a.modes.size(); ++m) {
          a.modes[m].bits += b.modes[m].bits;
          a.modes[m].tiles_compressed += b.modes[m].tiles_compressed;
        }
      }
    }
    traffic.order = run.traffic.order;
    traffic.add(run.traffic);
    storage.raw_bytes += run.storage.raw_bytes;
    storage.metadata_bytes += run.storage.metadata_bytes;
    storage.compressed_bytes += run.storage.compressed_bytes;
    raster_seconds += run.raster_seconds;
  }
};

void print_timing_rows(const hw::TimingReport& tl, const hw::TimingReport& tg) {
  for (int u = 0; u < hw::kTimingUnits; ++u) {
    const std::string label = std::string("cycles ") + hw::to_string(hw::TimingUnit(u));
    std::printf("  %-48s %16llu %16llu\n", label.c_str(), (unsigned long long)tl.cycles[size_t(u)],
                (unsigned long long)tg.cycles[size_t(u)]);
  }
  std::printf("  %-48s %16llu %16llu\n", "cycles total", (unsigned long long)tl.total_cycles,
              (unsigned long long)tg.total_cycles);
  std::printf("  %-48s %16s %16s\n", "bottleneck", hw::to_string(tl.bottleneck),
              hw::to_string(tg.bottleneck));
  std::printf("  %-48s %16.1f %16.1f\n", "maps per second (at timing.clock_mhz)",
              tl.maps_per_second, tg.maps_per_second);
}

void print_rows(const char* title, const MapRun* lin, const MapRun* log, const Side* slin,
                const Side* slog, const hw::TimingConfig& timing) {
  std::printf("%s\n", title);
  std::printf("  %-48s %16s %16s\n", "", "linear", "log");
  const hw::CounterGroup& cl = lin ? lin->counters : slin->counters;
  const hw::CounterGroup& cg = log ? log->counters : slog->counters;
  for (const char* path :
       {"setup.triangles_set_up", "binner.tile_entries", "traversal.bins_empty",
        "traversal.bins_full", "traversal.bins_partial", "traversal.blocks_empty",
        "traversal.blocks_full", "traversal.blocks_partial", "traversal.sub_blocks_empty",
        "traversal.sub_blocks_full", "traversal.sub_blocks_partial", "traversal.direct_block",
        "traversal.direct_sub_block", "traversal.texels_tested", "traversal.texels_covered",
        "depth.passed", "exp_unit.row_lookups"}) {
    std::printf("  %-48s %16llu %16llu\n", path, (unsigned long long)counter(cl, path),
                (unsigned long long)counter(cg, path));
  }
  const auto& ccl = lin ? lin->compression : slin->compression;
  const auto& ccg = log ? log->compression : slog->compression;
  for (size_t k = 0; k < ccl.size(); ++k) {
    for (const hw::CompressionModeStats& m : ccl[k].modes) {
      char label[96];
      std::snprintf(label, sizeof label, "compression %dx%d %s (compressed, ratio)",
                    ccl[k].tile_size, ccl[k].tile_size, m.mode.c_str());
      char a[32], b[32];
      std::snprintf(a, sizeof a, "%5.1f%% %6.2f:1", 100 * ccl[k].fraction_compressed(m.mode),
                    ccl[k].ratio(m.mode));
      std::snprintf(b, sizeof b, "%5.1f%% %6.2f:1", 100 * ccg[k].fraction_compressed(m.mode),
                    ccg[k].ratio(m.mode));
      std::printf("  %-48s %16s %16s\n", label, a, b);
    }
  }
  const hw::DepthTrafficReport& tl = lin ? lin->traffic : slin->traffic;
  const hw::DepthTrafficReport& tg = log ? log->traffic : slog->traffic;
  const auto bytes_row = [](const char* name, uint64_t a, uint64_t b) {
    std::printf("  %-48s %16llu %16llu\n", name, (unsigned long long)a, (unsigned long long)b);
  };
  bytes_row("DRAM depth clear bytes", tl.clear_bytes, tg.clear_bytes);
  bytes_row("DRAM depth read bytes (tile fills)", tl.read_bytes, tg.read_bytes);
  bytes_row("DRAM depth write bytes (compressed)", tl.write_bytes, tg.write_bytes);
  bytes_row("tile cache hits", tl.hits, tg.hits);
  bytes_row("tile cache misses", tl.misses, tg.misses);
  bytes_row("tile cache write-backs", tl.write_backs, tg.write_backs);
  bytes_row("depth tests (after Hi-Z)", tl.depth_tests, tg.depth_tests);
  bytes_row("depth test passes (writes)", tl.depth_passes, tg.depth_passes);
  bytes_row("Hi-Z culled depth tests", tl.hiz_culled_tests, tg.hiz_culled_tests);
  bytes_row("Hi-Z culled tile accesses", tl.hiz_culled_accesses, tg.hiz_culled_accesses);
  std::printf("  %-48s %16.3f %16.3f\n", "overdraw (covered per texel covered)", tl.overdraw(),
              tg.overdraw());
  const hw::StorageReport& sl = lin ? lin->storage : slin->storage;
  const hw::StorageReport& sg = log ? log->storage : slog->storage;
  bytes_row("storage raw bytes", sl.raw_bytes, sg.raw_bytes);
  bytes_row("storage metadata bytes", sl.metadata_bytes, sg.metadata_bytes);
  bytes_row("storage compressed footprint bytes", sl.compressed_bytes, sg.compressed_bytes);
  std::printf("  %-48s %16.2f %16.2f\n", "raster ms (untraced)",
              1e3 * (lin ? lin->raster_seconds : slin->raster_seconds),
              1e3 * (log ? log->raster_seconds : slog->raster_seconds));
  print_timing_rows(lin ? lin->timing : hw::frame_timing(slin->map_timings, timing),
                    log ? log->timing : hw::frame_timing(slog->map_timings, timing));
}

// The frame's maps under one exp schedule, whatever timing.exp_schedule says.
hw::TimingReport side_timing(const Side& side, hw::TimingConfig timing, hw::ExpSchedule schedule) {
  timing.exp_schedule = schedule;
  std::vector<hw::TimingReport> maps;
  for (const hw::TimingInput& in : side.timing_inputs) maps.push_back(hw::map_timing(in, timing));
  return hw::frame_timing(maps, timing);
}

// What going logarithmic costs, the frame's maps (docs/hardware-model.md, "What going
// logarithmic costs"): state, datapath widths, events and cycles under both exp schedules.
void print_cost(const Side& lin, const Side& log, const hw::TimingConfig& timing) {
  std::printf("cost of going logarithmic (all partitions)\n");
  std::printf("  %-48s %16s %16s\n", "", "linear", "log");
  const auto row = [](const char* name, uint64_t a, uint64_t b) {
    std::printf("  %-48s %16llu %16llu\n", name, (unsigned long long)a, (unsigned long long)b);
  };
  const hw::DesignCost& a = lin.cost;
  const hw::DesignCost& b = log.cost;
  row("exp table entries (N + 1)", a.exp_table_entries, b.exp_table_entries);
  row("exp table entry bits (F)", a.exp_table_entry_bits, b.exp_table_entry_bits);
  row("exp table bits", a.exp_table_bits(), b.exp_table_bits());
  row("row table entries (rows of the largest map)", a.row_table_entries, b.row_table_entries);
  row("row table entry bits (pb + 1)", a.row_table_entry_bits, b.row_table_entry_bits);
  row("row table bits", a.row_table_bits(), b.row_table_bits());
  row("P fraction bits (log: pb; linear: sb)", uint64_t(a.p_fraction_bits),
      uint64_t(b.p_fraction_bits));
  row("edge function bits (E = A S + B P + C)", uint64_t(a.edge_function_bits),
      uint64_t(b.edge_function_bits));
  row("edge coefficient bits (B, signed)", uint64_t(a.edge_coefficient_bits),
      uint64_t(b.edge_coefficient_bits));
  row("row operand bits (P_j)", uint64_t(a.row_operand_bits), uint64_t(b.row_operand_bits));
  row("depth stored bits", uint64_t(a.depth_stored_bits), uint64_t(b.depth_stored_bits));
  row("depth datapath bits", uint64_t(a.depth_datapath_bits), uint64_t(b.depth_datapath_bits));
  row("exp evaluations, per_map schedule", a.exp_evaluations_per_map, b.exp_evaluations_per_map);
  row("exp evaluations, per_bin schedule", a.exp_evaluations_per_bin, b.exp_evaluations_per_bin);
  row("forward log evaluations (setup)", a.forward_logs, b.forward_logs);
  row("row evaluations (rows of bin entries)", a.row_evaluations, b.row_evaluations);
  row("row multiplications (log: 3 edge + 1 depth)", a.row_multiplications, b.row_multiplications);
  row("row additions (linear: 3 edge + 1 depth)", a.row_additions, b.row_additions);
  row("texel additions (3 per tested, 1 per covered)", a.texel_additions, b.texel_additions);
  for (const hw::ExpSchedule schedule : {hw::ExpSchedule::per_map, hw::ExpSchedule::per_bin}) {
    const hw::TimingReport tl = side_timing(lin, timing, schedule);
    const hw::TimingReport tg = side_timing(log, timing, schedule);
    const std::string name = std::string("cycles total, exp ") + hw::to_string(schedule);
    row(name.c_str(), tl.total_cycles, tg.total_cycles);
    const std::string exp_name = std::string("cycles exp_unit, exp ") + hw::to_string(schedule);
    row(exp_name.c_str(), tl.unit(hw::TimingUnit::exp_unit), tg.unit(hw::TimingUnit::exp_unit));
    const std::string bottleneck = std::string("bottleneck, exp ") + hw::to_string(schedule);
    std::printf("  %-48s %16s %16s\n", bottleneck.c_str(), hw::to_string(tl.bottleneck),
                hw::to_string(tg.bottleneck));
  }
}

struct PlanRun {
  ResolvedScene rs;
  ShadowPlan plan;
  std::vector<std::vector<hw::ClipTriangle>> triangles;  // per partition
};

PlanRun prepare(const HwOptions& o) {
  if (!is_algorithm_name(o.algorithm)) {
    std::string names;
    for (const auto& k : implemented_algorithms()) names += (names.empty() ? "" : ", ") + k;
    throw InputError("unknown algorithm '" + o.algorithm + "' (implemented: " + names + ")");
  }
  hw::validate(o.config);
  PlanRun r;
  r.rs = resolve_scene_checked(o.scene);
  // Before the light-space triangles, the maps and (for the lookup) the BVH.
  const double pixels = o.lookup ? double(r.rs.view.width) * double(r.rs.view.height) : 0.0;
  require_memory(
      scene_bytes(double(r.rs.scene.triangle_count()), double(r.rs.scene.positions.size())) +
          frame_bytes(pixels, 0, 0) + hw_map_bytes(double(o.texels)),
      "this run", "lower --texels or --image, or raise the limit");
  PlanInputs in;
  in.view = r.rs.view;
  in.light = r.rs.light;
  in.scene_bounds = r.rs.scene.bounds;
  in.texels_total = o.texels;
  in.alpha = o.alpha;
  r.plan = build_plan(o.algorithm, in);
  for (const Partition& part : r.plan.partitions)
    r.triangles.push_back(transform_to_light(r.rs.scene, part));
  return r;
}

hw::MapTarget linear_target(const Partition& part) {
  hw::MapTarget t = map_target(part);
  t.warp = hw::Warp{};
  return t;
}

// The lookup pass: the eye's nearest-texel fetches in pixel order through the texture cache, of
// the linear and the log maps.
void model_texture_cache(const HwOptions& o, const PlanRun& pr, Side& side_linear, Side& side_log) {
  const ShadowPlan& plan = pr.plan;
  std::vector<int> widths;
  for (const Partition& part : plan.partitions) widths.push_back(part.res_s);
  hw::TextureCacheModel cache_linear(o.config.memory, widths), cache_log(o.config.memory, widths);
  const RayCaster caster(pr.rs.scene, o.config.raster.threads);
  const EyeHits hits = caster.trace_primary(pr.rs.view);
  for (size_t i = 0; i < hits.pixel_count(); ++i) {
    if (!hits.hit[i]) continue;
    const int pi = plan.select_partition(hits.position[i], hits.depth[i]);
    const Partition& part = plan.partitions[size_t(pi)];
    const MapPoint m = part.map(hits.position[i]);
    if (!m.in_front) continue;
    const auto texel = [](double u, int n) {
      return int32_t(std::clamp(std::floor(u * double(n)), 0.0, double(n - 1)));
    };
    const int32_t ti = texel(m.s, part.res_s);
    cache_linear.fetch({uint32_t(pi), ti, texel(m.p, part.res_t)});
    cache_log.fetch({uint32_t(pi), ti, texel(part.logarithmic() ? m.t : m.p, part.res_t)});
  }
  side_linear.texture = cache_linear.report();
  side_log.texture = cache_log.report();
}

// The EXR dumps of the first partition's log map (--dump-coverage, --dump-overdraw,
// --dump-tile-visits).
void write_dumps(const HwOptions& o, const ShadowPlan& plan, const std::vector<MapRun>& log) {
  if (o.dump_coverage && !log.empty()) {
    const Partition& part = plan.partitions.front();
    ExrChannel channel{"coverage", {}};
    channel.data.assign(log.front().coverage.begin(), log.front().coverage.end());
    write_exr(*o.dump_coverage, part.res_s, part.res_t, std::span(&channel, 1));
  }
  if (o.dump_overdraw && !log.empty()) {
    // Overdraw heatmap of the first partition (log side): fragments per texel (coverage-test
    // passes, depth test not applied) and the overdraw beyond the first fragment.
    const Partition& part = plan.partitions.front();
    ExrChannel channels[2] = {{"fragments", {}}, {"overdraw", {}}};
    for (const uint32_t n : log.front().coverage) {
      channels[0].data.push_back(float(n));
      channels[1].data.push_back(float(n > 0 ? n - 1 : 0));
    }
    write_exr(*o.dump_overdraw, part.res_s, part.res_t, channels);
  }
  if (o.dump_tile_visits && !log.empty()) {
    // Per depth tile of the first partition (log side): (triangle, tile) visits, one pixel per
    // tile of depth.tile x depth.tile texels.
    const MapRun& run = log.front();
    ExrChannel channel{"visits", {}};
    channel.data.assign(run.tile_visits.begin(), run.tile_visits.end());
    write_exr(*o.dump_tile_visits, run.tiles_x, run.tiles_y, std::span(&channel, 1));
  }
}

// The JSON report (`hw --json`, --out): per partition and in total, linear and log.
Json hw_report(const HwOptions& o, const PlanRun& pr, const std::vector<MapRun>& linear,
               const std::vector<MapRun>& log, const Side& side_linear, const Side& side_log,
               const std::vector<std::string>& warnings) {
  const ShadowPlan& plan = pr.plan;
  Json doc;
  doc["format"] = format_json<Json>(kHwSchema);
  doc["scene"] = pr.rs.label;
  doc["algorithm"] = o.algorithm;
  doc["linear_comparison"] = "the same plan with the warp disabled";
  doc["config"] = Json::parse(hw::hw_config_json(o.config));
  doc["configuration"] = Json::parse(config::config_json(o.configuration));
  for (size_t k = 0; k < plan.partitions.size(); ++k) {
    const Partition& part = plan.partitions[k];
    doc["partitions"].push_back({{"label", part.label},
                                 {"width", part.res_s},
                                 {"height", part.res_t},
                                 {"linear", map_json(linear[k], o.config.timing)},
                                 {"log", map_json(log[k], o.config.timing)}});
  }
  for (const auto& [name, side] :
       {std::pair<const char*, const Side*>{"linear", &side_linear}, {"log", &side_log}}) {
    Json t;
    t["counters"] = counters_object(side->counters);
    for (const auto& r : side->compression) t["compression"].push_back(compression_object(r));
    t["depth_dram_bytes"] = side->traffic.total_bytes();
    t["depth_traffic"] = traffic_object(side->traffic);
    t["storage_raw_bytes"] = side->storage.raw_bytes;
    t["texture_cache"] = {{"fetches", side->texture.fetches},
                          {"hits", side->texture.hits},
                          {"misses", side->texture.misses},
                          {"dram_bytes", side->texture.dram_bytes}};
    t["raster_seconds"] = side->raster_seconds;
    t["timing"] = Json::parse(
        hw::timing_json(hw::frame_timing(side->map_timings, o.config.timing), o.config.timing));
    t["cost"] = Json::parse(hw::design_cost_json(side->cost));
    for (const hw::ExpSchedule schedule : {hw::ExpSchedule::per_map, hw::ExpSchedule::per_bin}) {
      hw::TimingConfig timing = o.config.timing;
      timing.exp_schedule = schedule;
      t["timing_by_exp_schedule"][hw::to_string(schedule)] =
          Json::parse(hw::timing_json(side_timing(*side, timing, schedule), timing));
    }
    doc["total"][name] = t;
  }
  doc["atlas"] = {{"width", plan.atlas_width},
                  {"height", plan.atlas_height},
                  {"bytes", plan.atlas_texels() * 4}};
  doc["texels_total"] = allocated_texels(plan);
  doc["texel_budget"] = plan.texels_total;
  doc["warnings"] = warnings;
  return doc;
}

// The text report.
void print_hw_report(const HwOptions& o, const PlanRun& pr, const std::vector<MapRun>& linear,
                     const std::vector<MapRun>& log, const Side& side_linear,
                     const Side& side_log) {
  const ShadowPlan& plan = pr.plan;
  std::printf("hw: %s, %s, %zu partition(s); linear = the same plan with the warp disabled\n",
              pr.rs.label.c_str(), o.algorithm.c_str(), plan.partitions.size());
  for (size_t k = 0; k < plan.partitions.size(); ++k) {
    const Partition& part = plan.partitions[k];
    char title[160];
    std::snprintf(title, sizeof title, "partition %zu (%s) %dx%d%s", k, part.label.c_str(),
                  part.res_s, part.res_t,
                  log[k].rasterized_log ? "" : " [log side rasterized linearly]");
    print_rows(title, &linear[k], &log[k], nullptr, nullptr, o.config.timing);
  }
  if (plan.partitions.size() > 1)
    print_rows("total", nullptr, nullptr, &side_linear, &side_log, o.config.timing);
  print_cost(side_linear, side_log, o.config.timing);
  if (o.lookup) {
    std::printf("lookup texture cache (%llu B, %d ways, %d B lines)\n",
                (unsigned long long)o.config.memory.texture_cache_bytes,
                o.config.memory.texture_cache_ways, o.config.memory.texture_line_bytes);
    for (const auto& [name, side] :
         {std::pair<const char*, const Side*>{"linear", &side_linear}, {"log", &side_log}}) {
      const hw::TextureCacheReport& t = side->texture;
      std::printf("  %-6s fetches %llu, hit rate %.3f, DRAM %llu bytes\n", name,
                  (unsigned long long)t.fetches,
                  t.fetches ? double(t.hits) / double(t.fetches) : 0.0,
                  (unsigned long long)t.dram_bytes);
    }
  }
  std::printf("atlas %dx%d: %llu bytes at 4 bytes per texel\n", plan.atlas_width, plan.atlas_height,
              (unsigned long long)(plan.atlas_texels() * 4));
}

}  // namespace

int run_hw(const HwOptions& o) {
  const PlanRun pr = prepare(o);
  const ShadowPlan& plan = pr.plan;
  std::vector<MapRun> linear, log;
  Side side_linear, side_log;
  for (size_t k = 0; k < plan.partitions.size(); ++k) {
    const Partition& part = plan.partitions[k];
    linear.push_back(run_map(o.config, pr.triangles[k], linear_target(part), true));
    log.push_back(run_map(o.config, pr.triangles[k], map_target(part), true));
    side_linear.add(linear.back());
    side_log.add(log.back());
  }
  if (o.lookup) model_texture_cache(o, pr, side_linear, side_log);
  write_dumps(o, plan, log);
  std::vector<std::string> warnings;
  for (const std::string& w : summarize_warnings(pr.rs.scene.warnings))
    warnings.push_back("scene " + pr.rs.label + ": " + w);
  for (std::string& w : plan_warnings(o.algorithm, plan)) warnings.push_back(std::move(w));
  const Json doc = hw_report(o, pr, linear, log, side_linear, side_log, warnings);
  for (const std::string& w : warnings) std::fprintf(stderr, "logpsm: warning: %s\n", w.c_str());
  if (o.out) write_text_atomically(*o.out, doc.dump(2) + "\n");
  if (o.json) {
    std::printf("%s\n", doc.dump(2).c_str());
    return 0;
  }
  print_hw_report(o, pr, linear, log, side_linear, side_log);
  return 0;
}

SweepParam parse_sweep_param(const std::string& text) {
  const size_t eq = text.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == text.size()) {
    throw InputError("--param \"" + text + "\": expected key=v1,v2,... e.g. exp.entries=16,32");
  }
  SweepParam p;
  p.key = text.substr(0, eq);
  std::stringstream values(text.substr(eq + 1));
  std::string v;
  while (std::getline(values, v, ',')) {
    if (v.empty()) throw InputError("--param " + p.key + ": empty value");
    p.values.push_back(v);
  }
  hw::HwConfig probe;
  hw::get_hw_config(probe, p.key);  // unknown keys fail here, before any work
  return p;
}

int run_hw_sweep(const HwSweepOptions& o) {
  if (o.params.empty()) throw InputError("hw sweep: give at least one --param key=v1,v2,...");
  // Every point is validated before the scene is loaded.
  size_t points = 1;
  for (const SweepParam& p : o.params) points *= p.values.size();
  std::vector<hw::HwConfig> configs;
  for (size_t n = 0; n < points; ++n) {
    hw::HwConfig c = o.base.config;
    size_t rest = n;
    for (size_t k = o.params.size(); k-- > 0;) {
      const SweepParam& p = o.params[k];
      hw::set_hw_config(c, p.key, p.values[rest % p.values.size()]);
      rest /= p.values.size();
    }
    hw::validate(c);
    configs.push_back(c);
  }
  const PlanRun pr = prepare(o.base);
  for (const std::string& w : summarize_warnings(pr.rs.scene.warnings))
    std::fprintf(stderr, "logpsm: warning: scene %s: %s\n", pr.rs.label.c_str(), w.c_str());
  for (const std::string& w : plan_warnings(o.base.algorithm, pr.plan))
    std::fprintf(stderr, "logpsm: warning: %s\n", w.c_str());
  std::ostringstream csv;
  csv << csv_schema_line(kHwSweepSchema) << "\n";
  for (const SweepParam& p : o.params) csv << p.key << ",";
  csv << "coverage_mismatches,covered_texels,mismatch_fraction,max_p_error_rows,"
         "max_depth_error_lsb,compression_ratio,dram_bytes,raster_ms\n";
  for (size_t n = 0; n < points; ++n) {
    const hw::HwConfig& c = configs[n];
    hw::HwConfig reference = c;  // the exact reference: the same model with an exact exp unit
    reference.raster.exp.mode = hw::ExpMode::exact;
    uint64_t mismatches = 0, covered = 0, max_depth_error = 0, raw_bits = 0, bits = 0, dram = 0;
    double max_p_rows = 0, seconds = 0;
    for (size_t k = 0; k < pr.plan.partitions.size(); ++k) {
      const Partition& part = pr.plan.partitions[k];
      const hw::MapTarget target = map_target(part);
      const MapRun run = run_map(c, pr.triangles[k], target, true);
      const MapRun ref = run_map(reference, pr.triangles[k], target, false);
      for (size_t t = 0; t < run.coverage.size(); ++t) {
        const bool a = run.coverage[t] > 0, b = ref.coverage[t] > 0;
        covered += b;
        mismatches += a != b;
        if (a && b) {
          const uint32_t x = run.depth.texels[t], y = ref.depth.texels[t];
          max_depth_error = std::max<uint64_t>(max_depth_error, x > y ? x - y : y - x);
        }
      }
      if (run.rasterized_log) {  // |W(p_j) - t_j| in rows (Eq. 75)
        for (size_t j = 0; j < run.row_p.size(); ++j) {
          const double t = (double(j) + 0.5) / double(target.height);
          const double w = target.warp.c0 * std::log1p(target.warp.c1 * run.row_p[j]);
          max_p_rows = std::max(max_p_rows, std::fabs(w - t) * double(target.height));
        }
      }
      for (const hw::CompressionReport& r : run.compression) {
        if (r.tile_size != c.compression.tile_size) continue;
        raw_bits += r.raw_bits;
        bits += r.find(hw::to_string(c.compression.compressor))->bits;
      }
      dram += run.traffic.total_bytes();
      seconds += run.raster_seconds;
    }
    for (size_t k = 0; k < o.params.size(); ++k)
      csv << hw::get_hw_config(c, o.params[k].key) << ",";
    char line[256];
    std::snprintf(line, sizeof line, "%llu,%llu,%.3e,%.4g,%llu,%.4f,%llu,%.3f\n",
                  (unsigned long long)mismatches, (unsigned long long)covered,
                  covered ? double(mismatches) / double(covered) : 0.0, max_p_rows,
                  (unsigned long long)max_depth_error, bits ? double(raw_bits) / double(bits) : 1.0,
                  (unsigned long long)dram, 1e3 * seconds);
    csv << line;
  }
  if (o.csv) {
    write_text_atomically(*o.csv, csv.str());
  } else {
    std::printf("%s", csv.str().c_str());
  }
  return 0;
}

}  // namespace logpsm::app
