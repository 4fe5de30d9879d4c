#include "logpsm/render/report.h"

#include "logpsm/core/schema.h"
#include "logpsm/io/atomic_file.h"
#include "logpsm/io/colour_map.h"
#include "logpsm/io/exr.h"
#include "logpsm/io/png.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <numbers>

namespace logpsm {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// Every number that reaches a report is finite (Standards: no NaN or Inf in an output).
double finite(double v) {
  return std::isfinite(v) ? v : (v > 0 ? 1e300 : (v < 0 ? -1e300 : 0.0));
}

json to_json(const hw::CounterGroup& g) {
  json j = json::object();
  for (const hw::Counter& c : g.counters)
    j[c.name] = {{"value", c.value}, {"unit", c.unit}, {"description", c.description}};
  for (const hw::CounterGroup& child : g.children) j[child.name] = to_json(child);
  return j;
}

json matrix_json(const Mat4& m) {
  json rows = json::array();
  for (int r = 0; r < 4; ++r)
    rows.push_back({finite(m[0][r]), finite(m[1][r]), finite(m[2][r]), finite(m[3][r])});
  return rows;
}

json vec_json(const Vec3& v) {
  return {finite(v.x), finite(v.y), finite(v.z)};
}

json stats_json(const ErrorStats& s) {
  return {{"max", finite(s.max)}, {"mean", finite(s.mean)}, {"p95", finite(s.p95)}};
}

float visibility_value(uint8_t v) {
  return v == kNoHit ? -1.f : float(v);
}

}  // namespace

std::vector<hw::TimingReport> partition_timing(const AlgorithmFrame& f,
                                               const hw::TimingConfig& config) {
  std::vector<hw::TimingReport> maps;
  for (size_t i = 0; i < f.partition_counters.size(); ++i) {
    hw::TimingInput in = hw::timing_input(f.partition_counters[i]);
    if (f.memory_modelled && i < f.partition_tile_accesses.size() &&
        i < f.partition_depth_dram_bytes.size()) {
      in.memory_modelled = true;
      in.tile_cache_accesses = f.partition_tile_accesses[i];
      in.dram_bytes = f.partition_depth_dram_bytes[i];
    }
    maps.push_back(hw::map_timing(in, config));
  }
  return maps;
}

hw::TimingReport algorithm_timing(const AlgorithmFrame& f, const hw::TimingConfig& config) {
  return hw::frame_timing(partition_timing(f, config), config);
}

std::vector<std::string> exr_channel_names() {
  return {"lit.sm",    "lit.truth", "mismatch",      "m_a",
          "m_d",       "persp.s",   "persp.t",       "projection",
          "partition", "depth.eye", "edge.distance", "mismatch.beyond_texel",
          "persp.d",   "n.l",       "pixel.class"};
}

void write_algorithm_images(const fs::path& dir, const EyeFrame& eye, const AlgorithmFrame& f,
                            int eye_radius) {
  const int w = eye.view.width, h = eye.view.height;
  const size_t n = size_t(w) * size_t(h);
  fs::create_directories(dir);
  std::vector<ExrChannel> ch;
  auto add = [&](const std::string& name, std::vector<float> data) {
    ch.push_back({name, std::move(data)});
  };
  std::vector<float> lit_sm(n), lit_truth(n), mismatch(n), depth(n);
  for (size_t i = 0; i < n; ++i) {
    lit_sm[i] = visibility_value(f.lit[i]);
    lit_truth[i] = visibility_value(eye.truth[i]);
    mismatch[i] = eye.truth[i] == kNoHit ? -1.f : float(int(f.mismatch_class[i]));
    depth[i] = eye.hits.hit[i] ? float(eye.hits.depth[i]) : 0.f;
  }
  add("lit.sm", lit_sm);
  add("lit.truth", lit_truth);
  add("mismatch", mismatch);
  add("m_a", f.m_a);
  add("m_d", f.m_d);
  add("persp.s", f.persp_s);
  add("persp.t", f.persp_t);
  add("projection", f.projection);
  add("partition", f.partition);
  add("depth.eye", depth);
  add("edge.distance", f.edge_distance);
  std::vector<float> beyond(n, 0.f);
  for (size_t i = 0; i < n; ++i)
    beyond[i] = (f.mismatch_class[i] != MismatchClass::none && !f.within_texel[i]) ? 1.f : 0.f;
  add("mismatch.beyond_texel", beyond);
  add("persp.d", f.persp_d);
  add("n.l", f.light_cosine);
  std::vector<float> classes(n);
  for (size_t i = 0; i < n; ++i) classes[i] = float(int(f.pixel_class[i]));
  add("pixel.class", classes);
  write_exr(dir / "frame.exr", w, h, ch);

  std::vector<uint8_t> md(n * 3), shadow(n * 3), mis(n * 3), truth(n * 3);
  auto put = [](std::vector<uint8_t>& img, size_t i, Rgb8 c) {
    img[3 * i] = c.r, img[3 * i + 1] = c.g, img[3 * i + 2] = c.b;
  };
  for (size_t i = 0; i < n; ++i) {
    // Only pixels whose m_d is defined get an error colour; the others the mask's shadowed
    // grey (facing away, edge-on, outside every map, undefined), never the sentinel's colour.
    put(md, i,
        f.lit[i] == kNoHit                        ? mask_colour(kMaskNoHit)
        : f.pixel_class[i] != PixelClass::defined ? mask_colour(kMaskShadowed)
                                                  : error_colour(f.m_d[i]));
    put(shadow, i, mask_colour(f.lit[i]));
    put(truth, i, mask_colour(eye.truth[i]));
    put(mis, i, mismatch_colour(eye.truth[i], f.lit[i], f.edge_distance[i] <= float(eye_radius)));
  }
  write_png_rgb(dir / "md.png", w, h, md);
  write_png_rgb(dir / "shadow.png", w, h, shadow);
  write_png_rgb(dir / "truth.png", w, h, truth);
  write_png_rgb(dir / "mismatch.png", w, h, mis);
}

uint64_t allocated_texels(const ShadowPlan& plan) {
  uint64_t texels = 0;
  for (const Partition& p : plan.partitions) texels += uint64_t(p.res_s) * uint64_t(p.res_t);
  return texels;
}

std::vector<std::string> plan_warnings(const std::string& algorithm, const ShadowPlan& plan) {
  std::vector<std::string> lines;
  for (const Partition& p : plan.partitions) {
    if (!p.res_s_capped && !p.res_t_capped) continue;
    const char* sides = p.res_s_capped && p.res_t_capped ? "r_s and r_t"
                        : p.res_s_capped                 ? "r_s"
                                                         : "r_t";
    lines.push_back(algorithm + ": partition " + p.label + " (" + std::to_string(p.res_s) + "x" +
                    std::to_string(p.res_t) + "): Eq. 81's " + sides +
                    " cut to the 16384-texels-per-side cap; " +
                    std::to_string(allocated_texels(plan)) + " of the " +
                    std::to_string(plan.texels_total) + "-texel budget allocated");
  }
  return lines;
}

namespace {

// report.json's "inputs": the scene, view, light and the settings of the run.
json inputs_json(const RunDescription& run, const View& v, const Light& light) {
  const double deg = 180.0 / std::numbers::pi;
  return {{"scene", run.scene},
          {"seed", run.seed},
          {"triangles", run.triangles},
          {"view",
           {{"eye", vec_json(v.eye)},
            {"forward", vec_json(v.forward)},
            {"up", vec_json(v.up)},
            {"fov_deg", finite(v.fov_y * deg)},
            {"near", finite(v.near)},
            {"far", finite(v.far)},
            {"fn", finite(v.far / v.near)},
            {"image", {v.width, v.height}}}},
          {"light",
           {{"kind", light.kind == LightKind::directional ? "directional" : "point"},
            {"direction", vec_json(light.direction)},
            {"position", vec_json(light.position)}}},
          {"texel_budget", run.settings.texels},
          {"alpha", run.settings.alpha},
          {"clip_to_scene", run.settings.clip_to_scene},
          {"pseudo_near", run.settings.pseudo_near},
          {"fit", to_string(run.settings.fit)},
          {"bias",
           {{"constant_lsb", run.settings.bias_constant},
            {"slope", run.settings.bias_slope},
            {"slope_max", run.settings.bias_slope_max}}},
          {"edge_radius_px", run.settings.edge_radius},
          {"raster",
           {{"tile_size", run.settings.raster.tile_size},
            {"subtexel_bits", run.settings.raster.subtexel_bits},
            {"depth_bits", run.settings.raster.depth_bits},
            {"exp_entries", run.settings.raster.exp.entries},
            {"exp_output_bits", run.settings.raster.exp.output_bits},
            {"exp_mode", run.settings.raster.exp.mode == hw::ExpMode::exact   ? "exact"
                         : run.settings.raster.exp.mode == hw::ExpMode::table ? "table"
                                                                              : "table_lerp"}}}};
}

// One partition of an algorithm's plan, with its rasterization's counters and cycles.
json partition_json(const AlgorithmFrame& f, size_t i, const hw::TimingReport& timing,
                    const RunDescription& run) {
  const Partition& p = f.plan.partitions[i];
  json part = {
      {"label", p.label},
      {"parameterization", to_string(p.kind)},
      {"matrix", matrix_json(p.light_matrix)},
      {"warp",
       {{"logarithmic", p.logarithmic()},
        {"k", finite(p.k)},
        {"c0", p.logarithmic() ? finite(p.warp.c0()) : 0.0},
        {"c1", finite(p.warp.c1())},
        {"eta", finite(p.eta)}}},
      {"rasterized_logarithmically", f.raster_logarithmic[i] != 0},
      {"resolution", {p.res_s, p.res_t}},
      {"resolution_capped", {p.res_s_capped, p.res_t_capped}},
      {"atlas_offset", {p.atlas_x, p.atlas_y}},
      {"R_s", finite(p.R_s)},
      {"R_t", finite(p.R_t)},
      {"S", finite(p.S)},
      {"eye_depth_range", {finite(p.eye_depth_near), finite(p.eye_depth_far)}},
      {"partition_culling",
       {{"triangles_culled", f.triangles_culled[i]},
        {"triangles_rasterized", f.triangles_sent[i]}}},
      {"counters", to_json(f.partition_counters[i])},
      {"timing", json::parse(hw::timing_json(timing, run.timing))},
  };
  if (i < f.partition_pages.size()) {
    const int page = run.settings.raster.page_size;
    hw::PageTable table = hw::PageTable::for_map(p.res_s, p.res_t, page);
    part["pages"] = {{"page_size", page},
                     {"total", f.partition_pages[i]},
                     {"marked", f.partition_pages_marked[i]},
                     {"table_bytes", table.table_bytes()}};
  }
  return part;
}

// The memory model's counts of a frame (include/logpsm/hw/memory_model.h).
json frame_memory_json(const AlgorithmFrame& f) {
  const hw::DepthTrafficReport& d = f.depth_traffic;
  return {{"replay", hw::to_string(d.order)},
          {"depth_dram_bytes", f.depth_dram_bytes},
          {"lookup_dram_bytes", f.lookup_dram_bytes},
          {"depth_read_bytes", d.read_bytes},
          {"depth_write_bytes", d.write_bytes},
          {"depth_clear_bytes", d.clear_bytes},
          {"tile_cache",
           {{"accesses", d.tile_accesses},
            {"hits", d.hits},
            {"misses", d.misses},
            {"write_backs", d.write_backs}}},
          {"overdraw",
           {{"covered_texels", d.covered_texels},
            {"texels_covered", d.texels_covered},
            {"per_texel", finite(d.overdraw())},
            {"depth_tests", d.depth_tests},
            {"depth_passes", d.depth_passes}}},
          {"hiz",
           {{"culled_accesses", d.hiz_culled_accesses},
            {"culled_tests", d.hiz_culled_tests},
            {"accepted_accesses", d.hiz_accepted_accesses},
            {"saved_bytes", d.hiz_saved_bytes}}}};
}

// One algorithm's entry: its plan, mismatch against truth, error statistics and counters.
json algorithm_json(const std::string& algorithm, const AlgorithmFrame& f,
                    const RunDescription& run) {
  const double deg = 180.0 / std::numbers::pi;
  const ShadowPlan& plan = f.plan;
  const std::vector<hw::TimingReport> timing = partition_timing(f, run.timing);
  json parts = json::array();
  for (size_t i = 0; i < plan.partitions.size(); ++i)
    parts.push_back(partition_json(f, i, timing[i], run));
  const MismatchStats& m = f.mismatch;
  const uint64_t allocated = allocated_texels(plan);
  json capped = json::array();
  for (const Partition& p : plan.partitions)
    if (p.res_s_capped || p.res_t_capped) capped.push_back(p.label);
  json entry = {
      {"algorithm", algorithm},
      {"texels_total", allocated},
      {"texels_selected", f.texels_selected},
      {"texel_budget", plan.texels_total},
      {"fit", to_string(plan.fit)},
      {"texel_cap", {{"side", 16384}, {"cut", !capped.empty()}, {"partitions", capped}}},
      {"storage_factor", finite(plan.storage_factor)},
      {"storage_factor_includes_cos_theta", plan.includes_cos_theta},
      {"gamma_deg", finite(plan.gamma * deg)},
      {"theta_deg", finite(plan.theta * deg)},
      {"body",
       {{"frustum_volume", finite(plan.frustum_volume)},
        {"body_volume", finite(plan.body_volume)},
        {"fraction_of_frustum",
         plan.frustum_volume > 0 ? finite(plan.body_volume / plan.frustum_volume) : 0.0}}},
      {"atlas",
       {{"width", plan.atlas_width},
        {"height", plan.atlas_height},
        {"texels", plan.atlas_texels()},
        {"storage_bytes", plan.atlas_texels() * uint64_t((run.settings.raster.depth_bits + 7) / 8)},
        {"utilization",
         plan.atlas_texels() ? double(allocated) / double(plan.atlas_texels()) : 0.0}}},
      {"partitions", parts},
      {"mismatch",
       {{"fraction", finite(m.fraction())},
        {"pixels", m.pixels},
        {"false_lit", m.false_lit},
        {"false_shadow", m.false_shadow},
        {"near_edge", m.near_edge},
        {"away_from_edge", m.away_from_edge},
        {"false_lit_away", m.false_lit_away},
        {"false_shadow_away", m.false_shadow_away},
        {"beyond_one_texel", m.beyond_one_texel},
        {"edge_refinement",
         {{"pixels", f.refined_pixels},
          {"rays", f.refinement_rays},
          {"complete", f.refinement_complete}}}}},
      {"weighted_mismatch",
       {{"fraction", finite(f.weighted.fraction)},
        {"terminator_band_cosine", kTerminatorBand},
        {"terminator_pixels", f.weighted.terminator_pixels},
        {"terminator_mismatches", f.weighted.terminator_mismatches}}},
      {"error",
       {{"m_a", stats_json(f.m_a_stats)},
        {"m_d", stats_json(f.m_d_stats)},
        {"m_d_perspective", stats_json(f.persp_d_stats)},
        {"projection", stats_json(f.projection_stats)},
        {"excluded_pixels",
         {{"edge_on", f.excluded.edge_on},
          {"facing_away", f.excluded.facing_away},
          {"outside_map", f.excluded.outside_map},
          {"undefined", f.excluded.undefined}}},
        {"degenerate_pixels", f.degenerate_pixels},
        {"outside_map_pixels", f.outside_map_pixels}}},
      {"timings_s",
       {{"plan", f.seconds.plan},
        {"transform", f.seconds.transform},
        {"raster", f.seconds.raster},
        {"lookup", f.seconds.lookup},
        {"metrics", f.seconds.metrics}}},
      {"counters", to_json(f.counters)},
      {"timing", json::parse(hw::timing_json(hw::frame_timing(timing, run.timing), run.timing))},
  };
  if (f.memory_modelled) entry["memory"] = frame_memory_json(f);
  return entry;
}

}  // namespace

std::string report_json(const RunDescription& run, const EyeFrame& eye,
                        const std::vector<std::string>& algorithms,
                        const std::vector<AlgorithmFrame>& frames) {
  json j;
  j["format"] = format_json<json>(kReportSchema);
  j["tool"] = "logpsm";
  j["inputs"] = inputs_json(run, eye.view, eye.light);
  if (!run.configuration_json.empty()) j["configuration"] = json::parse(run.configuration_json);
  j["eye"] = {{"visible_pixels", eye.visible_pixels},
              {"visible_depth", {finite(eye.visible_depth_min), finite(eye.visible_depth_max)}},
              {"timings_s", {{"eye", eye.seconds.eye}, {"truth", eye.seconds.truth}}}};
  json algos = json::array();
  for (size_t a = 0; a < frames.size(); ++a)
    algos.push_back(algorithm_json(algorithms[a], frames[a], run));
  j["algorithms"] = algos;
  j["warnings"] = run.warnings;
  return j.dump(2) + "\n";
}

}  // namespace logpsm
